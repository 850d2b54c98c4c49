"""Recorded speech: alignment and phone-loop accuracy against ground truth no one here tuned:
a second synthesizer (Debian's flite, four voices unlike espeak-ng's) reports its own
segment times (`-psdur`); snhc-gl aligns its audio with and without the transcript.

    python bench/align_bench.py [--voices kal,awb,rms,slt]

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
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from snhc_gl import animate, recognise  # noqa: E402
from snhc_gl.phonetics import SILENCE, split_diphthong, viseme_of  # noqa: E402
from snhc_gl.prepare import Recording, prepare  # noqa: E402

SENTENCES = [
    "Bob put my map on the car.",
    "The quick brown fox jumps over the lazy dog.",
    "She sells sea shells by the sea shore.",
    "Five wizards box quickly in the warm night.",
    "Please pass me the blue bowl of plums.",
    "We were away a year ago, when the river rose.",
]
VOICES = ("kal", "awb", "rms", "slt")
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


def run(voices=VOICES, sentences=SENTENCES) -> dict:
    totals = {"aligned": [0, 0, 0, 0], "recognised": [0, 0, 0, 0], "closed": [0, 0],
              "audio": 0.0, "align_s": 0.0, "loop_s": 0.0}
    with tempfile.TemporaryDirectory() as d:
        for voice in voices:
            for i, text in enumerate(sentences):
                wav = Path(d) / f"{voice}{i}.wav"
                ref = flite(text, voice, wav)
                t = time.perf_counter()
                aligned = prepare(Recording(wav, text))
                totals["align_s"] += time.perf_counter() - t
                t = time.perf_counter()
                heard = prepare(Recording(wav))
                totals["loop_s"] += time.perf_counter() - t
                totals["audio"] += aligned.duration
                assert aligned.timing == "alignment", (voice, text)
                for name, got, key in (("aligned", onsets(aligned), _base),
                                       ("recognised", onsets(heard), viseme_key)):
                    m, a, b = score(ref, got, key)
                    totals[name] = [x + y for x, y in zip(totals[name], (len(ref), m, a, b))]
                c, n = bilabials_closed(ref, aligned)
                totals["closed"] = [totals["closed"][0] + c, totals["closed"][1] + n]
    return totals


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--voices", default=",".join(VOICES))
    a = ap.parse_args()
    if shutil.which("flite") is None:
        sys.exit("flite is not installed (apt install flite)")
    recognise.read_audio  # noqa: B018 - fails early without the audio extra
    t = run(a.voices.split(","))
    for name in ("aligned", "recognised"):
        n, m, w20, w40 = t[name]
        what = "phonemes" if name == "aligned" else "visemes"
        print(f"{name:10s}: {m}/{n} reference onsets matched ({what}); within 20 ms "
              f"{w20 / n:.1%}, within 40 ms {w40 / n:.1%}")
    c, n = t["closed"]
    print(f"bilabials closed in a frame: {c}/{n}")
    print(f"speed: alignment {t['audio'] / t['align_s']:.1f}x real time, phone loop "
          f"{t['audio'] / t['loop_s']:.1f}x ({t['audio']:.1f} s of speech)")


if __name__ == "__main__":
    main()
