"""Render throughput at 512x600 (readback included) for every path, as ratios to the GPU path,
with two warping baselines run in the same process.

    python bench/render_bench.py [--frames 300]

* gl: GlRenderer.render_frame as the pipeline calls it (moderngl on EGL; llvmpipe here).
* gl naive: the same draws, but the background redrawn every frame and read back as RGB into
  a new array (what the GPU path does without its two optimisations).
* cpu forward: the paper's forward mapping + NSAT (bilinear splat), cpu inverse: inverse
  mapping with bilinear sampling (render/cpu.py).
* scikit-image: PiecewiseAffineTransform estimated on the frame's vertices + warp, the usual
  Python recipe; OpenCV: the face-morph loop, one warpAffine per triangle with a mask
  (both bench-only: pip install '.[bench]').

Also the share of pixels the paper's rounding forward mapping leaves null before NSAT, per
frame. Targets on 2 cores: gl >= 100x scikit-image and >= 5x OpenCV; cpu forward >= 10 fps.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import moderngl
import numpy as np
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from snhc_gl import expression as E  # noqa: E402
from snhc_gl.face import default_face  # noqa: E402
from snhc_gl.fap import constrain  # noqa: E402
from snhc_gl.fap import viseme_faps  # noqa: E402
from snhc_gl.render import FrameGeometry  # noqa: E402
from snhc_gl.render.cpu import CpuRenderer  # noqa: E402
from snhc_gl.render.gl import GlRenderer  # noqa: E402

TARGET_FPS = 400


def frame_faps(n):
    """The visemes in turn, then joy and surprise at 15."""
    table = [viseme_faps()[v] for v in range(19)]
    table += [E.faps_of(E.Expression(1, 15)), E.faps_of(E.Expression(6, 15))]
    return [constrain(table[i % len(table)]) for i in range(n)]


def geometries(face, faps_list):
    return [FrameGeometry.of(face, faps) for faps in faps_list]


def fps(render, frames, warm=5) -> float:
    for g in frames[:warm]:
        render(g)
    t = time.perf_counter()
    for g in frames:
        render(g)
    return len(frames) / (time.perf_counter() - t)


def gl_naive(r: GlRenderer):
    w, h = r.placement.out_size

    def render(g):
        r._background_drawn = False  # redraw everything every frame
        r.render_frame(g)
        return np.frombuffer(r._fbo.read(components=3), np.uint8).reshape(h, w, 3).copy()
    return render


def skimage_warp(face, photo):
    from skimage.transform import PiecewiseAffineTransform, warp
    src = face.neutral

    def render(g):
        t = PiecewiseAffineTransform.from_estimate(g.vertices, src)  # output -> input
        return warp(photo, t, output_shape=photo.shape[:2], preserve_range=True)
    return render


def opencv_loop(face, photo):
    import cv2
    src_tris = face.neutral[face.triangles].astype(np.float32)

    def render(g):
        out = photo.copy()
        for s, d in zip(src_tris, g.vertices[face.triangles].astype(np.float32)):
            x, y, w, h = cv2.boundingRect(d)
            if w == 0 or h == 0:
                continue
            sx, sy, sw, sh = cv2.boundingRect(s)
            m = cv2.getAffineTransform(np.float32(s - [sx, sy]), np.float32(d - [x, y]))
            patch = cv2.warpAffine(photo[sy:sy + sh, sx:sx + sw], m, (w, h),
                                   flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT_101)
            mask = np.zeros((h, w, 3), np.float32)
            cv2.fillConvexPoly(mask, np.int32(d - [x, y]), (1, 1, 1), 16, 0)
            region = out[y:y + h, x:x + w]
            region[:] = region * (1 - mask[:region.shape[0], :region.shape[1]]) + \
                patch[:region.shape[0], :region.shape[1]] * mask[:region.shape[0], :region.shape[1]]
        return out
    return render


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=300)
    a = ap.parse_args()
    face = default_face()
    photo = np.asarray(Image.open(face.photo).convert("RGB"))
    faps_list = frame_faps(a.frames)
    frames = geometries(face, faps_list)
    gl = GlRenderer(face, face.size)
    print(f"{gl.ctx.info['GL_RENDERER']}; {os.cpu_count()} cores; {face.size[0]}x{face.size[1]}; "
          f"moderngl {moderngl.__version__}")
    results = {"gl": fps(gl.render_frame, frames), "gl naive": fps(gl_naive(gl), frames)}
    few = frames[:max(21, a.frames // 10)]
    results["cpu forward+NSAT"] = fps(CpuRenderer(face, face.size).render_frame, few, 2)
    results["cpu inverse"] = fps(CpuRenderer(face, face.size, "inverse").render_frame, few, 2)
    for name, make in (("scikit-image PWA+warp", skimage_warp), ("OpenCV per-triangle", opencv_loop)):
        try:
            results[name] = fps(make(face, photo.astype(np.float64 if "scikit" in name
                                                          else np.float32)),
                                frames[:21] if "scikit" in name else few, 1)
        except ImportError:
            print(f"{name}: not installed (pip install '.[bench]'), skipped")
    gl.close()
    base = results["gl"]
    print(f"{'path':24s} {'frames/s':>10s} {'gl / path':>10s}")
    for name, value in results.items():
        print(f"{name:24s} {value:10.1f} {base / value:10.1f}x")
    print(f"gl vs target {TARGET_FPS} frames/s: {base / TARGET_FPS:.2f}x")

    paper = CpuRenderer(face, face.size, splat="nearest")
    splat = CpuRenderer(face, face.size)
    names = [f"viseme {v}" for v in range(19)] + ["joy 15", "surprise 15"]
    print("\nnull pixels before NSAT (share of the face), paper's rounding / bilinear splat:")
    for name, g in zip(names, frames[:21]):
        paper.render_frame(g)
        splat.render_frame(g)
        print(f"  {name:12s} {paper.last_null_fraction:7.2%} {splat.last_null_fraction:7.2%}")


if __name__ == "__main__":
    main()
