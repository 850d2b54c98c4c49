"""Recorded speech: alignment and phone-loop accuracy against ground truth no one here tuned:
a second synthesizer (Debian's flite, four voices unlike espeak-ng's) reports its own
segment times (`-psdur`); snhc-gl aligns its audio with and without the transcript.

    python bench/align_bench.py [--voices kal,awb,rms,slt] [--no-long]

Short: six sentences in each voice, one recording each. Long: the story of
tests/fixtures/lighthouse.txt told by each voice in turn (about 8 minutes in one recording,
aligned span by span between pauses), also rendered by `say --audio` to an MP4.

Scores: the share of reference phoneme onsets within 20 and 40 ms (with the transcript: the
same phoneme, matched in order; without: the same viseme), every /p b m/ of the reference
closed in a frame inside it, and speed as x real time. Floors: with a transcript >= 80%
within 20 ms and >= 92% within 40 ms, all bilabials closed; without >= 60% of visemes within
40 ms; alignment >= 5x real time. Published anchors on human speech (TIMIT): pocketsphinx
72% within 20 ms, Montreal Forced Aligner 3.4 85%.
"""

from __future__ import annotations

import argparse
import difflib
import re
import shutil
import subprocess
import sys
import tempfile
import time
import wave
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from snhc_gl import ttp  # noqa: E402
from snhc_gl.animation import animate
from snhc_gl.core.phonetics import SILENCE, split_diphthong, viseme_of  # noqa: E402
from snhc_gl.engine.performances import Recording, prepare  # noqa: E402
from snhc_gl.recorded import alignment, recognise

SENTENCES = [
    "Bob put my map on the car.",
    "The quick brown fox jumps over the lazy dog.",
    "She sells sea shells by the sea shore.",
    "Five wizards box quickly in the warm night.",
    "Please pass me the blue bowl of plums.",
    "We were away a year ago, when the river rose.",
]
VOICES = ("kal", "awb", "rms", "slt")
STORY = Path(__file__).resolve().parents[1] / "tests" / "fixtures" / "lighthouse.txt"
#: flite's phones -> Table 1 (axr, its r-coloured schwa, is ER).
FLITE = {p: p.upper() for p in ("ih eh ae ow ah uh ax iy ey ay oy uw aw er aa ao ch jh th dh "
                                "sh zh hh").split()} | {"ng": "nx", "axr": "ER"}


def flite(text: str, voice: str, wav: Path) -> list[tuple[str, float]]:
    """Synthesise `text`; its phonemes (Table 1) with their onsets, pauses dropped."""
    out = subprocess.run(["flite", "-voice", voice, "-t", text, "-o", str(wav), "-psdur"],
                         capture_output=True, text=True, check=True).stdout
    onsets, start = [], 0.0
    for item in out.split():
        name, _, end = item.rpartition(":")
        if name != "pau":
            onsets.append((FLITE.get(name, name), start))
        start = float(end)
    return onsets


def flite_sentences(items: list[tuple[str, str]], wav: Path) -> list[tuple[str, float]]:
    """Synthesise each (voice, sentence) at 16 kHz and write them one after another to
    `wav`: a long recording whose reference onsets are each sentence's own, offset by the
    audio before it (flite's -psdur times restart at every utterance of a longer text)."""
    pcm, onsets = [], []
    with tempfile.TemporaryDirectory() as d:
        for voice, text in items:
            one = Path(d) / "one.wav"
            got = flite(text, voice, one)
            samples = recognise.read_audio(one)[2]
            onsets += [(s, t + sum(map(len, pcm)) / recognise.RATE) for s, t in got]
            pcm.append(samples)
    with wave.open(str(wav), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(recognise.RATE)
        w.writeframes(b"".join(p.tobytes() for p in pcm))
    return onsets


def sentences_of(text: str) -> list[str]:
    return [s for s in re.split(r"(?<=[.!?])\s+", text.strip()) if s]


def _base(symbol: str) -> str:
    return {"AX": "AH"}.get(symbol, symbol)  # a schwa and AH are one sound to score


def score(reference: list[tuple[str, float]], got: list[tuple[str, float]],
          key=_base) -> tuple[int, int, int]:
    """(reference onsets matched in order with the same key, of them within 20 ms, 40 ms)."""
    m = difflib.SequenceMatcher(None, [key(s) for s, _ in reference], [key(s) for s, _ in got],
                                autojunk=False)
    matched = w20 = w40 = 0
    for a, b, n in m.get_matching_blocks():
        for k in range(n):
            err = abs(reference[a + k][1] - got[b + k][1])
            matched += 1
            w20 += err <= 0.020
            w40 += err <= 0.040
    return matched, w20, w40


def onsets(perf) -> list[tuple[str, float]]:
    """The performance's phonemes with onsets, diphthongs whole (as flite reports them)."""
    return [(p.symbol, p.start) for p in perf.timeline if p.symbol != SILENCE]


def viseme_key(symbol: str) -> int:
    return viseme_of(split_diphthong(symbol, 0.0, 1.0)[0][0])


def bilabials_closed(reference: list[tuple[str, float]], perf, fps: float = 30.0) -> tuple[int, int]:
    """(reference /p b m/ whose span holds a frame drawn closed, all of them)."""
    frames = animate.animate(perf.timeline, perf.duration, fps, perf.gestures)
    closed = total = 0
    ends = [t for _, t in reference[1:]] + [perf.duration]
    for (symbol, start), end in zip(reference, ends):
        if symbol in ("p", "b", "m"):
            total += 1
            inside = [f for f in frames if start - 0.5 / fps <= f.time <= end + 0.5 / fps]
            closed += any(f.viseme.viseme_select1 == 1 and f.viseme.viseme_blend == 63
                          for f in inside)
    return closed, total


def aligned_alone(wav: Path, text: str) -> float:
    """Seconds the alignment alone takes (the audio read and the text transcribed first)."""
    audio16k = recognise.read_audio(wav)[2]
    words = list(ttp.words_of(ttp.transcribe(text)))
    t = time.perf_counter()
    alignment.aligned_phones(words, recognise.Heard(audio16k))
    return time.perf_counter() - t


def _add(totals: dict, name: str, ref, got, key) -> None:
    m, a, b = score(ref, got, key)
    totals[name] = [x + y for x, y in zip(totals.get(name, (0, 0, 0, 0)), (len(ref), m, a, b))]


def run(voices=VOICES, sentences=SENTENCES) -> dict:
    """Each sentence in each voice: aligned to its text, and heard without it."""
    totals = {"closed": [0, 0], "audio": 0.0, "align_s": 0.0, "loop_s": 0.0}
    with tempfile.TemporaryDirectory() as d:
        for voice in voices:
            for i, text in enumerate(sentences):
                wav = Path(d) / f"{voice}{i}.wav"
                ref = flite(text, voice, wav)
                aligned = prepare(Recording(wav, text))
                assert aligned.timing == "alignment", (voice, text)
                totals["align_s"] += aligned_alone(wav, text)
                t = time.perf_counter()
                heard = prepare(Recording(wav))
                totals["loop_s"] += time.perf_counter() - t
                totals["audio"] += aligned.duration
                _add(totals, "aligned", ref, onsets(aligned), _base)
                _add(totals, "recognised", ref, onsets(heard), viseme_key)
                c, n = bilabials_closed(ref, aligned)
                totals["closed"] = [totals["closed"][0] + c, totals["closed"][1] + n]
    return totals


def run_long(voices=VOICES) -> dict:
    """The story STORY told by each voice in turn, one recording: aligned span by span."""
    sentences = sentences_of(STORY.read_text())
    with tempfile.TemporaryDirectory() as d:
        wav = Path(d) / "long.wav"
        ref = flite_sentences([(v, s) for v in voices for s in sentences], wav)
        text = " ".join(sentences * len(voices))
        totals = {"align_s": aligned_alone(wav, text)}
        perf = prepare(Recording(wav, text))
        totals["audio"] = perf.duration
        totals["timing"] = perf.timing
        _add(totals, "aligned", ref, onsets(perf), _base)
        (Path(d) / "text.txt").write_text(text)
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "snhc_gl.app.cli", "say", "--audio", str(wav), "-f",
                        str(Path(d) / "text.txt"), "-o", str(Path(d) / "long.mp4")],
                       check=True, capture_output=True)
        totals["say_s"] = time.perf_counter() - t
    return totals


def _print_scores(label: str, totals: dict, what: str) -> None:
    n, m, w20, w40 = totals
    print(f"{label:10s}: {m}/{n} reference onsets matched ({what}); within 20 ms "
          f"{w20 / n:.1%}, within 40 ms {w40 / n:.1%}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--voices", default=",".join(VOICES))
    ap.add_argument("--long", action=argparse.BooleanOptionalAction, default=True,
                    help="also the long recording (about 8 minutes with four voices)")
    a = ap.parse_args()
    if shutil.which("flite") is None:
        sys.exit("flite is not installed (apt install flite)")
    recognise.read_audio  # noqa: B018 - fails early without the audio extra
    voices = a.voices.split(",")
    t = run(voices)
    _print_scores("aligned", t["aligned"], "phonemes")
    _print_scores("recognised", t["recognised"], "visemes")
    c, n = t["closed"]
    print(f"bilabials closed in a frame: {c}/{n}")
    print(f"speed: alignment alone {t['audio'] / t['align_s']:.1f}x real time, phone loop "
          f"(prepare) {t['audio'] / t['loop_s']:.1f}x ({t['audio']:.1f} s of speech)")
    if a.long:
        t = run_long(voices)
        print(f"long recording ({t['audio'] / 60:.1f} min, {STORY.name} by {len(voices)} "
              f"voices in turn; timing {t['timing']}):")
        _print_scores("  aligned", t["aligned"], "phonemes")
        print(f"  speed: alignment alone {t['audio'] / t['align_s']:.1f}x real time, whole "
              f"`say --audio` to MP4 {t['audio'] / t['say_s']:.1f}x")

if __name__ == "__main__":
    main()
