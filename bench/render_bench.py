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

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl.core import expression as E  # noqa: E402
from snhc_gl.core.fap import constrain, viseme_faps  # noqa: E402
from snhc_gl.face.model import default_face  # noqa: E402
from snhc_gl.render import FrameGeometry  # noqa: E402
from snhc_gl.render.cpu import CpuRenderer  # noqa: E402
from snhc_gl.render.gl import GlRenderer  # noqa: E402

TARGET_FPS = 400
MOUTH_COST = 1.15  # gl with the anti-aliased mouth within 15% of its speed without it
LAYERS_COST = 1.20  # gl with the scene and eye layers within 20% of the face mesh alone
FIT_COST = 1.0  # seconds the scene and the eyes add to fitting a photo, at most
ROUNDS = 5  # compared paths take turns this many times; each keeps its best (shared machine)


def interleaved(paths: dict, frames) -> dict:
    """frames/s of each path, the best of ROUNDS taken in turns."""
    best = dict.fromkeys(paths, 0.0)
    for _ in range(ROUNDS):
        for name, render in paths.items():
            best[name] = max(best[name], fps(render, frames))
    return best


def smiling(n: int) -> None:
    """The same comparison on a smiling photo (the astronaut, fitted; its own teeth drawn
    as the interior), where the opening shows on most frames."""
    try:
        from snhc_gl.face.fit import fit_photo
        face = fit_photo(ROOT / "tests" / "fixtures" / "astronaut.jpg").face
    except Exception as exc:  # noqa: BLE001 - no fit extra: say so and go on
        print(f"smiling photo: skipped ({exc})")
        return
    frames = geometries(face, frame_faps(n))
    new, old = GlRenderer(face, face.size), GlRenderer(face, face.size, antialias=False)
    alone = GlRenderer(face, face.size, layers=False)
    got = interleaved({"new": new.render_frame, "old": old.render_frame,
                       "alone": alone.render_frame}, frames)
    a, b, c = got["new"], got["old"], got["alone"]
    print(f"smiling photo: gl {a:.0f} frames/s, not anti-aliased {b:.0f}: the anti-aliased "
          f"mouth costs {100 * (b / a - 1):.0f}%; the face mesh alone {c:.0f}: the scene and "
          f"eye layers cost {100 * (c / a - 1):.0f}%")
    from snhc_gl.face import eyes, scene
    from snhc_gl.face.model import Face
    started = time.perf_counter()
    again = Face(face.photo, face.names, face.neutral, face.triangles, face.size,
                 texture=face.texture)  # its scene built anew
    eyes.without_irises(again, np.asarray(Image.open(face.photo).convert("RGB")))
    spent = time.perf_counter() - started
    print(f"the scene layer and the eyes add {spent:.2f} s to fitting the photo (goal at most "
          f"{FIT_COST:g} s): {'met' if spent <= FIT_COST else 'MISSED'}; {len(again.scene.vertices)} "
          f"scene vertices ({scene.N_RAYS} rays)")


def frame_faps(n):
    """The visemes in turn, then joy and surprise at 15."""
    table = [viseme_faps()[v] for v in range(19)]
    table += [E.faps_of(E.Expression(1, 15)), E.faps_of(E.Expression(6, 15))]
    return [constrain(table[i % len(table)]) for i in range(n)]


def head_faps(n):
    """The head turning and nodding, the eyes looking around: FAPs 23-26 and 48-50."""
    t = np.arange(n) / 30
    out = np.zeros((n, 69))
    out[:, 48], out[:, 49], out[:, 50] = (a * 1745 * np.sin(t / p) for a, p in
                                          ((3, 0.7), (4, 1.1), (3, 0.9)))
    out[:, 23] = out[:, 24] = 8 * 1745 * np.sin(t / 0.5)
    return out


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
    sharp = GlRenderer(face, face.size, antialias=False)
    alone = GlRenderer(face, face.size, layers=False)
    both = interleaved({"gl": gl.render_frame, "gl, mouth not anti-aliased": sharp.render_frame,
                        "gl, face mesh alone": alone.render_frame}, frames)
    results = {"gl": both["gl"], "gl naive": fps(gl_naive(gl), frames),
               "gl, mouth not anti-aliased": both["gl, mouth not anti-aliased"],
               "gl, face mesh alone": both["gl, face mesh alone"]}
    moving = geometries(face, [f + head for f, head in zip(faps_list, head_faps(len(faps_list)))])
    results["gl, the head and eyes moving"] = fps(gl.render_frame, moving)
    sharp.close()
    alone.close()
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
    cost = results["gl, mouth not anti-aliased"] / base
    print(f"the anti-aliased mouth costs {100 * (cost - 1):.0f}% of gl's time (goal at most "
          f"{100 * (MOUTH_COST - 1):.0f}%): {'met' if cost <= MOUTH_COST else 'MISSED'}")
    cost = results["gl, face mesh alone"] / base
    print(f"the scene and eye layers cost {100 * (cost - 1):.0f}% of gl's time (goal at most "
          f"{100 * (LAYERS_COST - 1):.0f}%): {'met' if cost <= LAYERS_COST else 'MISSED'}")
    smiling(a.frames)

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
