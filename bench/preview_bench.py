"""The preview window's speed on this machine's display (Xvfb is started when there is none),
as ratios to baselines measured in the same run.

    python bench/preview_bench.py [--repeat 5]

* first frame: from `speak` of a ten-word sentence to its first frame drawn (front end,
  speech, tweens, one draw), against the same for a one-word sentence; target < 200 ms.
* window frame rate: frames drawn per second while idle in the window (blinks, idle motion,
  swap included), against GlRenderer.render_frame headless at the same size; target >= 30.
"""

from __future__ import annotations

import argparse
import io
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from snhc_gl.animation.animate import REST  # noqa: E402
from snhc_gl.face.model import default_face  # noqa: E402
from snhc_gl.render import FrameGeometry  # noqa: E402
from snhc_gl.render.gl import GlRenderer  # noqa: E402

SENTENCE = "Every good boy deserves fudge and every cat likes milk."
FIRST_FRAME_TARGET = 0.2
FPS_TARGET = 30


def display() -> subprocess.Popen | None:
    """A virtual screen when there is no display; None when one is there already."""
    if os.environ.get("DISPLAY"):
        return None
    n = next(n for n in range(90, 110) if not Path(f"/tmp/.X11-unix/X{n}").exists())
    proc = subprocess.Popen([shutil.which("Xvfb") or "Xvfb", f":{n}", "-screen", "0",
                             "1280x1024x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    while not Path(f"/tmp/.X11-unix/X{n}").exists():
        time.sleep(0.05)
    os.environ["DISPLAY"] = f":{n}"
    return proc


def first_frame(app, text: str) -> float:
    app.step()
    t = time.perf_counter()
    app.speak(text)
    app.step()
    took = time.perf_counter() - t
    assert app.last_time is not None
    return took


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5, help="measurements per figure (default 5)")
    a = ap.parse_args()
    screen = display()
    try:
        from snhc_gl.app.preview import Preview
        face = default_face()
        app = Preview(face, seed=1, out=io.StringIO())
        try:
            first_frame(app, "Hello.")  # warm: espeak, shaders
            long = statistics.median(first_frame(app, SENTENCE) for _ in range(a.repeat))
            short = statistics.median(first_frame(app, "Hello.") for _ in range(a.repeat))
            print(f"first frame: ten words {long * 1000:.0f} ms, one word {short * 1000:.0f} ms "
                  f"({long / short:.2f}x); target < {FIRST_FRAME_TARGET * 1000:.0f} ms: "
                  f"{'met' if long < FIRST_FRAME_TARGET else 'NOT met'}")
            n = 60 * a.repeat
            for _ in range(5):
                app.step()
            t = time.perf_counter()
            for _ in range(n):
                app.step()
            window = n / (time.perf_counter() - t)
        finally:
            app.close()
        gl = GlRenderer(face, face.size)
        geometry = FrameGeometry.of(face, REST.faps)
        for _ in range(5):
            gl.render_frame(geometry)
        t = time.perf_counter()
        for _ in range(n):
            gl.render_frame(geometry)
        headless = n / (time.perf_counter() - t)
        print(f"window: {window:.0f} frames/s, headless render {headless:.0f} frames/s "
              f"({window / headless:.2f}x); target >= {FPS_TARGET}: "
              f"{'met' if window >= FPS_TARGET else 'NOT met'}")
    finally:
        if screen is not None:
            screen.terminate()
            screen.wait()


if __name__ == "__main__":
    main()
