"""Sampling a texture the way the GPU does, for the CPU renderers: bilinear (GL_LINEAR),
a mipmap pyramid (glGenerateMipmap) and trilinear between its levels
(GL_LINEAR_MIPMAP_LINEAR)."""

from __future__ import annotations

import numpy as np


def bilinear(texture: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Sample an (h, w, c) float texture at texel coordinates (pixel centres at i + 0.5),
    clamped to the edge, as GL_LINEAR does."""
    h, w = texture.shape[:2]
    fx, fy = np.clip(x - 0.5, 0, w - 1), np.clip(y - 0.5, 0, h - 1)
    x0, y0 = np.floor(fx).astype(int), np.floor(fy).astype(int)
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    ax, ay = (fx - x0)[:, None], (fy - y0)[:, None]
    top = texture[y0, x0] * (1 - ax) + texture[y0, x1] * ax
    bottom = texture[y1, x0] * (1 - ax) + texture[y1, x1] * ax
    return top * (1 - ay) + bottom * ay


def trilinear(pyramid: tuple[list[np.ndarray], float], x: np.ndarray, y: np.ndarray
              ) -> np.ndarray:
    """Sample a mipmap pyramid at texel coordinates of its level 0 and a level of detail
    (levels, lod): bilinear in the two levels either side, mixed (GL_LINEAR_MIPMAP_LINEAR)."""
    levels, lod = pyramid
    k = int(lod)
    out = bilinear(levels[k], x / 2 ** k, y / 2 ** k)
    if lod > k:
        out += (lod - k) * (bilinear(levels[k + 1], x / 2 ** (k + 1), y / 2 ** (k + 1)) - out)
    return out


def mip_levels(rgba: np.ndarray) -> list[np.ndarray]:
    """An 8-bit picture's mipmap pyramid down to 1x1 as llvmpipe's glGenerateMipmap builds
    it where every side is a power of two (each texel the rounded mean of its pair across,
    then of the two pairs down); a side left odd loses its last row or column first."""
    levels = [np.asarray(rgba, np.uint8)]
    while max(levels[-1].shape[:2]) > 1:
        q = levels[-1].astype(np.uint16)
        q = q[:q.shape[0] // 2 * 2 or 1, :q.shape[1] // 2 * 2 or 1]
        q = q if q.shape[1] == 1 else (q[:, 0::2] + q[:, 1::2] + 1) // 2
        q = q if q.shape[0] == 1 else (q[0::2] + q[1::2] + 1) // 2
        levels.append(q.astype(np.uint8))
    return levels
