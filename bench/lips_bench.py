"""The mouth, coarticulated against the paper's linear tweens, in one run:

* flicker: mouth-opening reversals closer than 2 frames, and viseme runs (FAP 1's select1)
  shorter than 70 ms (but /p b m/, /f v/ and a shape between two of them, which must
  show), per second of speech, on the held-out story (tests/fixtures/
  lighthouse.txt) at neutral and at joy 15;
* closures: the share of /p b m/ with a frame whose lips are shut (inner-lip gap under half a
  pixel), on that text and on the two LibriVox recordings aligned to their transcripts;
* loudness: the correlation of the mouth's opening with the speech's loudness envelope (RMS
  per frame) on the recordings, and the lag (frames) at which it peaks;
* cost: the animation's time and whole `say` to MP4's, coarticulated / linear.

    python bench/lips_bench.py
"""

from __future__ import annotations

import itertools
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl import pipeline  # noqa: E402
from snhc_gl.animation import animate  # noqa: E402
from snhc_gl.core.expression import Expression  # noqa: E402
from snhc_gl.engine import GestureOptions, Recording, SayOptions, Targets, prepare  # noqa: E402
from snhc_gl.face.model import default_face  # noqa: E402

FIX = ROOT / "tests" / "fixtures"
FPS = 30
FACE = default_face()
TOP, LOW = FACE.index["2.2"], FACE.index["2.3"]


def opening(frames) -> np.ndarray:
    return np.array([FACE.deform(f.faps)[LOW, 1] - FACE.deform(f.faps)[TOP, 1] for f in frames])


def flicker(perf, frames) -> tuple[float, float]:
    gap = opening(frames)
    step = np.sign(np.round(np.diff(gap), 3))
    turns = [k for k in range(1, len(step)) if step[k] and step[k - 1] and step[k] != step[k - 1]]
    close = sum(1 for a, b in zip(turns, turns[1:]) if b - a < 2)
    runs = [(v, len(list(g))) for v, g in itertools.groupby(f.viseme.viseme_select1
                                                               for f in frames)]
    contact = (1, 2)  # /p b m/ and /f v/ must show, however short; a shape between two may too
    short = sum(1 for k, (v, r) in enumerate(runs) if r / FPS < 0.07 and v not in contact and
                not (0 < k < len(runs) - 1 and runs[k - 1][0] in contact and
                     runs[k + 1][0] in contact))
    speech = sum(s.end - s.start for s in perf.timeline if s.symbol != "_")
    return close / speech, short / speech


def closures(perf, frames) -> tuple[int, int]:
    gap = opening(frames)
    hit = total = 0
    for s in perf.timeline:
        if s.symbol in ("p", "b", "m") or s.symbol in ("/p/", "/b/", "/m/"):
            total += 1
            ks = [k for k in range(len(frames)) if s.start - 0.5 / FPS <= k / FPS <= s.end + 0.5 / FPS]
            hit += any(gap[k] < 0.5 for k in ks)
    return hit, total


def loudness_match(perf, frames) -> tuple[float, int]:
    per = perf.sample_rate // FPS
    audio = perf.audio.astype(float)
    n = min(len(frames), len(audio) // per)
    env = np.sqrt((audio[:n * per].reshape(n, per) ** 2).mean(1))
    gap = opening(frames)[:n]
    best = max(range(-3, 4), key=lambda lag: np.corrcoef(np.roll(gap, -lag), env)[0, 1])
    return float(np.corrcoef(gap, env)[0, 1]), best


def frames_of(perf):
    return animate.animate(perf.timeline, perf.duration, FPS, perf.gestures)


def main() -> None:
    text = (FIX / "lighthouse.txt").read_text()
    print(f"{'':34s} {'linear':>10s} {'coarticulated':>14s}")
    for label, ex in (("neutral", Expression(0, 0)), ("joy 15", Expression(1, 15))):
        got = {}
        for tween in ("linear", "coarticulated"):
            p = prepare(text, 1, gestures=GestureOptions(ex, tween=tween))
            fr = frames_of(p)
            got[tween] = (flicker(p, fr), closures(p, fr))
        for k, name in ((0, "close reversals /s"), (1, "runs under 70 ms /s")):
            print(f"{label + ': ' + name:34s} {got['linear'][0][k]:10.2f} "
                  f"{got['coarticulated'][0][k]:14.2f}")
        h = {t: got[t][1] for t in got}
        print(f"{label + ': p b m shut on a frame':34s} {h['linear'][0]:>4d}/{h['linear'][1]:<5d} "
              f"{h['coarticulated'][0]:>8d}/{h['coarticulated'][1]}")
    for clip in ("sense_and_sensibility_0880", "sense_and_sensibility_0930"):
        rec = Recording(FIX / f"{clip}.wav", (FIX / f"{clip}.txt").read_text())
        row = {}
        for tween in ("linear", "coarticulated"):
            p = prepare(rec, 1, gestures=GestureOptions(tween=tween))
            fr = frames_of(p)
            row[tween] = (loudness_match(p, fr), closures(p, fr))
        (rl, ll), (hl, tl) = row["linear"]
        (rc, lc), (hc, tc) = row["coarticulated"]
        print(f"{clip[-4:] + ': loudness r (lag, frames)':34s} {rl:6.2f} ({ll:+d}) {rc:10.2f} ({lc:+d})")
        print(f"{clip[-4:] + ': p b m shut on a frame':34s} {hl:>4d}/{tl:<5d} {hc:>8d}/{tc}")
    anim, whole = {}, {}
    for tween in ("linear", "coarticulated", "linear", "coarticulated"):
        p = prepare(text, 1, gestures=GestureOptions(tween=tween))
        t = time.perf_counter()
        frames_of(p)
        anim[tween] = min(anim.get(tween, 1e9), time.perf_counter() - t)
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            pipeline.say(text, SayOptions(seed=1, gestures=GestureOptions(tween=tween),
                                          targets=Targets(output=Path(d) / "a.mp4")))
            whole[tween] = min(whole.get(tween, 1e9), time.perf_counter() - t)
    print(f"animation {anim['coarticulated'] / anim['linear']:.2f}x linear's time; whole say "
          f"{whole['coarticulated'] / whole['linear']:.3f}x (goal at most 1.05x)")


if __name__ == "__main__":
    main()
