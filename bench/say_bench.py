"""End-to-end speed of `say` as "x real time" (seconds of speech per second of wall time),
against the same run's cheaper configurations.

    python bench/say_bench.py [--repeat 6]

Stages measured in one process on one passage: front end + speech + tweens only;
the same plus rendering (no video); the whole `say` to MP4. The whole run includes
creating the EGL context, encoding H.264 and muxing AAC. Target on 2 cores with llvmpipe
at 512x600: whole `say` >= 8x real time.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from snhc_gl import pipeline, ttp
from snhc_gl.animation import animate
from snhc_gl.engine import SayOptions
from snhc_gl.engine.request import Targets
from snhc_gl.speech import synth  # noqa: E402

PASSAGE = ("The quick brown fox jumps over the lazy dog, and five wizards box quickly. "
           "Bob put my map on the car, so who knew the old blue boat would float? ")
TARGET = 8.0
MOUTH_COST = 1.10  # the anti-aliased mouth within 10% of say without it


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=6, help="passage repeats (default 6)")
    a = ap.parse_args()
    text = PASSAGE * a.repeat
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        spoken = synth.synthesize(ttp.transcribe(text))
        frames = animate.animate(spoken.phonemes, spoken.duration, 30)
        front = time.perf_counter() - t
        audio = spoken.duration

        t = time.perf_counter()
        pipeline.say(text, SayOptions(targets=Targets(trace=Path(d) / "t.json")))
        no_video = time.perf_counter() - t

        t = time.perf_counter()
        pipeline.say(text, SayOptions(targets=Targets(output=Path(d) / "o.mp4")))
        whole = time.perf_counter() - t

        with one_sample_a_pixel():
            t = time.perf_counter()
            pipeline.say(text, SayOptions(targets=Targets(output=Path(d) / "p.mp4")))
            sharp = time.perf_counter() - t
    print(f"{os.cpu_count()} cores; {audio:.1f} s of speech, {len(frames)} frames at 30 fps, "
          "512x600")
    print(f"front end + speech + tweens: {audio / front:8.1f}x real time")
    print(f"  + render (no video):       {audio / no_video:8.1f}x real time")
    print(f"whole say to MP4:            {audio / whole:8.1f}x real time")
    print(f"ratio whole / render only:   {no_video / whole:8.2f}")
    print(f"ratio whole / target {TARGET:g}x:     {audio / whole / TARGET:8.2f}")
    print(f"the anti-aliased mouth costs {100 * (whole / sharp - 1):.0f}% of the whole say "
          f"(goal at most {100 * (MOUTH_COST - 1):.0f}%)")


@contextlib.contextmanager
def one_sample_a_pixel():
    """`say` as it drew before the open mouth was anti-aliased (for comparison)."""
    from snhc_gl.render import registry
    from snhc_gl.render.gl import GlRenderer
    saved = registry.RENDERERS["gl"]
    registry.RENDERERS["gl"] = lambda face, size: GlRenderer(face, size, antialias=False)
    try:
        yield
    finally:
        registry.RENDERERS["gl"] = saved


if __name__ == "__main__":
    main()
