"""Voices, kind by kind, in one run (numbers for the README):

* speed: `snhc-gl say` to MP4 (a process each, the whole command; the best of three rounds
  taken in turn), x real time, and its peak memory (max RSS), against espeak-ng's default
  voice in the same run;
* lip sync against the engine's own clock: the drawn phonemes' onsets (the trace) against
  the engine's segment times from a run of its own (flite -psdur; Piper's alignments; for
  espeak-ng its events, which the face is timed by), and every /p b m/ shut on a frame;
* for US English, which phonemes flite's face should show: how often RB-TTP's phonemes
  (what snhc-gl's front end says) differ in viseme from the ones flite actually speaks.

    python bench/voice_bench.py
"""

from __future__ import annotations

import difflib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lips_bench import closures, frames_of  # noqa: E402
from snhc_gl import ttp  # noqa: E402
from snhc_gl.core.phonetics import split_diphthong, viseme_of  # noqa: E402
from snhc_gl.engine import prepare  # noqa: E402
from snhc_gl.engine import Voice  # noqa: E402
from snhc_gl.speech import flite  # noqa: E402

ROUNDS = 3  # the best of each kind's runs is reported
TEXT = " ".join((ROOT / "tests" / "fixtures" / "lighthouse.txt").read_text().split()[:120])


def piper_voice() -> str | None:
    """The natural default voice, where it is installed."""
    from snhc_gl.speech import voices
    from snhc_gl.speech.languages import US_ENGLISH
    os.environ.pop(voices.DEFAULT_ENV, None)
    natural = voices.resolve(None, US_ENGLISH)
    return natural or None


def run_say(voice: str, folder: Path) -> tuple[float, float, dict]:
    """(seconds, peak MB, trace) of one `snhc-gl say` in a process of its own (its peak
    read by a small parent that runs nothing else)."""
    trace = folder / "t.json"
    say = [sys.executable, "-m", "snhc_gl.app.cli", "say", TEXT, "-o", str(folder / "o.mp4"),
           "--trace", str(trace)] + (["--voice", voice] if voice else [])
    watch = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, "
             "stderr=subprocess.DEVNULL); "
             "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", watch, *say], check=True, capture_output=True,
                       text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    return time.perf_counter() - t, int(r.stdout) / 1024, json.loads(trace.read_text())


def onset_error(trace: dict, truth: list[float]) -> float:
    """Mean |drawn onset - the engine's| in ms over the phonemes and silences (a
    diphthong's second part is not an onset of its own)."""
    entries = trace["phonemes"]
    drawn = [p["start"] for k, p in enumerate(entries)
             if not (k and "part" in p and entries[k - 1].get("end") == p["start"]
                     and entries[k - 1]["symbol"] == p["symbol"])]
    n = min(len(drawn), len(truth))
    return 1000 * sum(abs(a - b) for a, b in zip(drawn[:n], truth[:n])) / max(n, 1)


def flite_truth(text: str) -> list[float]:
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run(["flite", "-voice", "slt", "-psdur", "-t", text, "-o",
                            f"{d}/a.wav"], capture_output=True, text=True, check=True)
    ends = [float(x.rpartition(":")[2]) for x in r.stdout.split()]
    return [0.0] + ends[:-1]


def main() -> None:
    kinds = ["espeak", "espeak:f3"] + (["flite:slt", "flite:kal"] if shutil.which("flite")
                                       else [])
    joe = piper_voice()
    if joe:
        kinds.append(joe)
    print(f"{'voice':22s} {'x real time':>11s} {'vs espeak':>9s} {'peak MB':>8s} "
          f"{'onsets vs engine':>16s} {'p b m shut':>10s}")
    with tempfile.TemporaryDirectory() as d:
        best: dict[str, tuple[float, float, dict]] = {}
        for _ in range(ROUNDS):  # the kinds in turn, each round: the machine drifts
            for voice in kinds:
                seconds, peak, trace = run_say(voice, Path(d))
                if voice not in best or seconds < best[voice][0]:
                    best[voice] = (seconds, peak, trace)
        base = None
        for voice in kinds:
            seconds, peak, trace = best[voice]
            speed = trace["audio_seconds"] / seconds
            base = base or speed
            perf = prepare(TEXT, 0, Voice(name=voice))
            hit, total = closures(perf, frames_of(perf))
            truth = [s.start for s in perf.timeline]
            if voice.startswith("flite:slt"):
                truth = flite_truth(flite.text_of(perf.tokens))
            name = voice + (" (default)" if voice == joe else "")
            print(f"{name:22s} {speed:10.1f}x {speed / base:8.2f}x "
                  f"{peak:8.0f} {onset_error(trace, truth):13.1f} ms {hit:>5d}/{total}")
    if shutil.which("flite"):
        own = [s.symbol for w in ttp.words_of(ttp.transcribe(TEXT)) for s in w.sounds]
        heard = [s.symbol for s in prepare(TEXT, 0, Voice(name="flite:slt")).timeline
                 if s.word_index >= 0]
        def visemes(symbols):
            return [viseme_of(p) for s in symbols for p, _, _ in split_diphthong(s, 0, 1)]
        sm = difflib.SequenceMatcher(None, visemes(own), visemes(heard), autojunk=False)
        same = sum(b.size for b in sm.get_matching_blocks())
        n = len(visemes(heard))
        print(f"flite vs RB-TTP ({n} visemes heard): {1 - same / n:.1%} of "
              "what flite says would be drawn with another viseme (or none) if the face "
              "showed RB-TTP's phonemes")


if __name__ == "__main__":
    main()
