"""GPU-path render throughput, readback included, against a naive GL loop in the same run.

    python bench/render_bench.py [--size 512x600] [--frames 600]

The frames cycle through all 19 visemes. "snhc-gl" is GlRenderer.render_frame as the
pipeline calls it (background kept in the framebuffer, RGBA readback into one preallocated
array). The baseline is the straightforward loop: clear and redraw the background every
frame, read back RGB into a new array each time. Target on 2 cores with llvmpipe at
512x600: >= 400 frames/s.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import moderngl
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from snhc_gl.face import default_face  # noqa: E402
from snhc_gl.fap import viseme_faps  # noqa: E402
from snhc_gl.mouth import mouth_quads  # noqa: E402
from snhc_gl.render import FrameGeometry  # noqa: E402
from snhc_gl.render.gl import GlRenderer  # noqa: E402

TARGET_FPS = 400


def geometries(face, n):
    table = viseme_faps()
    out = []
    for i in range(n):
        faps = table[i % 19]
        v = face.deform(faps)
        out.append(FrameGeometry(v, mouth_quads(face, v, faps)))
    return out


def run(render, frames) -> float:
    for g in frames[:20]:
        render(g)
    t = time.perf_counter()
    for g in frames:
        render(g)
    return len(frames) / (time.perf_counter() - t)


def naive(r: GlRenderer):
    w, h = r.placement.out_size

    def render(g):
        r._background_drawn = False  # redraw everything every frame
        r.render_frame(g)
        return np.frombuffer(r._fbo.read(components=3), np.uint8).reshape(h, w, 3).copy()
    return render


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="512x600")
    ap.add_argument("--frames", type=int, default=600)
    a = ap.parse_args()
    size = tuple(int(v) for v in a.size.split("x"))
    face = default_face()
    frames = geometries(face, a.frames)
    r = GlRenderer(face, size)
    print(f"GL_RENDERER {r.ctx.info['GL_RENDERER']}; {os.cpu_count()} cores; "
          f"{size[0]}x{size[1]}; {a.frames} frames; moderngl {moderngl.__version__}")
    base = run(naive(r), frames)
    ours = run(r.render_frame, frames)
    r.close()
    print(f"baseline (redraw all, RGB read, new array): {base:8.1f} frames/s")
    print(f"snhc-gl render_frame:                       {ours:8.1f} frames/s")
    print(f"ratio snhc-gl / baseline:                   {ours / base:8.2f}x")
    print(f"ratio snhc-gl / target {TARGET_FPS} frames/s:          {ours / TARGET_FPS:8.2f}x")


if __name__ == "__main__":
    main()
