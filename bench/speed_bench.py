"""Speed at the sizes people use (issue 40), in one run, each size's:

* whole `snhc-gl say` to MP4 (a process, the best of ROUNDS), as real-time factor;
* the render alone: the same performance's frames drawn by the GL renderer in this process
  (geometry and draw and read back; no speech, no encoder);
* the encode alone: those frames, kept as raw RGBA, encoded by ffmpeg with the same x264
  settings (--quality normal): the limit on this machine;
* the ratio whole `say` / encode alone (goals: at most 1.6 at 512x600, 1.25 at 1920x1080).

    python bench/speed_bench.py
"""

from __future__ import annotations

import compileall
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import imageio_ffmpeg
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl.animation import animate  # noqa: E402
from snhc_gl.engine import Voice, prepare  # noqa: E402
from snhc_gl.face.model import default_face  # noqa: E402
from snhc_gl.outputs.video import QUALITY  # noqa: E402
from snhc_gl.render import FrameGeometry  # noqa: E402
from snhc_gl.render.registry import RENDERERS  # noqa: E402

TEXT = " ".join((ROOT / "tests" / "fixtures" / "lighthouse.txt").read_text().split()[:30])
SIZES = ((512, 600), (1920, 1080))
ROUNDS = 2
FFMPEG = imageio_ffmpeg.get_ffmpeg_exe()


def whole_say(size, out: Path) -> float:
    best = 1e9
    for _ in range(ROUNDS):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "snhc_gl.app.cli", "say", TEXT, "-o", str(out),
                        "--voice", "espeak", "--size", f"{size[0]}x{size[1]}"], check=True,
                       capture_output=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
        best = min(best, time.perf_counter() - t)
    return best


def render_alone(size, raw: Path) -> tuple[float, int]:
    face = default_face()
    perf = prepare(TEXT, voice=Voice(name="espeak"))
    frames = animate.animate(perf.timeline, perf.duration, 30, perf.gestures)
    renderer = RENDERERS["gl"](face, size)
    seconds = 0.0
    with open(raw, "wb") as f:  # (the writing, for the encode alone, is not timed)
        for fr in frames:
            t = time.perf_counter()
            image = renderer.render_frame(FrameGeometry.of(face, fr.faps, fr.shape))
            seconds += time.perf_counter() - t
            f.write(np.ascontiguousarray(image).tobytes())
    renderer.close()
    return seconds, len(frames)


def encode_alone(size, raw: Path, out: Path) -> float:
    best = 1e9
    for _ in range(ROUNDS):
        t = time.perf_counter()
        subprocess.run([FFMPEG, "-v", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgba",
                        "-s", f"{size[0]}x{size[1]}", "-r", "30", "-i", str(raw), "-c:v",
                        "libx264", *QUALITY["normal"], "-pix_fmt", "yuv420p", str(out)],
                       check=True)
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    # `say` runs from this tree, as an installed package runs: its modules compiled once
    # (where PYTHONDONTWRITEBYTECODE is set, each run would compile them again: 0.3 s)
    compileall.compile_dir(ROOT / "snhc_gl", quiet=1)
    print(f"{'size':10s} {'say s':>6s} {'say RTF':>8s} {'render s':>9s} {'encode s':>9s} "
          f"{'say / encode':>12s}")
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for size in SIZES:
            render, n = render_alone(size, d / "frames.rgba")
            speech = n / 30
            encode = encode_alone(size, d / "frames.rgba", d / "alone.mp4")
            say = whole_say(size, d / "say.mp4")
            print(f"{size[0]}x{size[1]:<5d} {say:6.2f} {speech / say:7.1f}x {render:9.2f} "
                  f"{encode:9.2f} {say / encode:11.2f}x")


if __name__ == "__main__":
    main()
