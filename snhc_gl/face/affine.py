"""The paper's affine transforms (Eq. 2-6), vectorised over triangles.

Points are row vectors, as in the paper: (x', y') = (x, y, 1) T with the 3x2 matrix
T = [[a, c], [b, d], [e, f]] (Eq. 3 without its constant third column).

* Local (Eq. 2-4): for each triangle, T = (Delta^S)^-1 Delta^D, where Delta^S is the 3x3
  matrix of the source vertices as rows (x, y, 1) and Delta^D the 3x2 matrix of the
  destination vertices.
* Global (Eq. 5-6): one T for any number of point pairs, by least squares.

Also `polygon_mask`, the pixels inside any polygon, as the renderers and lips.py count them.
"""

from __future__ import annotations

import numpy as np

#: |det Delta^S| below this (twice the area in square pixels) is a degenerate triangle.
DEGENERATE = 1e-9


def homogeneous(points: np.ndarray) -> np.ndarray:
    """(..., 2) -> (..., 3) with a trailing 1."""
    points = np.asarray(points, float)
    return np.concatenate([points, np.ones(points.shape[:-1] + (1,))], axis=-1)


def local_transforms(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 4 for every triangle: src and dst are (n, 3, 2) vertex arrays.

    Returns (T, ok): T is (n, 3, 2); ok is False for degenerate source triangles (zero
    area: no unique transform), whose T is set to carry the triangle's centroid to the
    destination centroid (a translation), never NaN."""
    s = homogeneous(src)  # (n, 3, 3): Delta^S
    det = np.linalg.det(s)
    ok = np.abs(det) > DEGENERATE
    T = np.zeros((len(src), 3, 2))
    if ok.any():
        T[ok] = np.linalg.solve(s[ok], np.asarray(dst, float)[ok])
    if (~ok).any():
        shift = np.asarray(dst, float)[~ok].mean(axis=1) - np.asarray(src, float)[~ok].mean(axis=1)
        T[~ok, 0, 0] = T[~ok, 1, 1] = 1.0
        T[~ok, 2] = shift
    return T, ok


def global_transform(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Eq. 5-6: the least-squares affine T (3x2) taking src points (n, 2) to dst (n, 2),
    n >= 3 and not all collinear."""
    src, dst = np.asarray(src, float), np.asarray(dst, float)
    if len(src) < 3 or len(src) != len(dst):
        raise ValueError("a global affine needs at least three point pairs")
    # Eq. 6 stacks two rows per point: [x y 0 0 1 0] and [0 0 x y 0 1] against (x', y').
    n = len(src)
    a = np.zeros((2 * n, 6))
    a[0::2, 0], a[0::2, 1], a[0::2, 4] = src[:, 0], src[:, 1], 1.0
    a[1::2, 2], a[1::2, 3], a[1::2, 5] = src[:, 0], src[:, 1], 1.0
    params, _, rank, _ = np.linalg.lstsq(a, dst.reshape(-1), rcond=None)
    if rank < 6:
        raise ValueError("the points are collinear: no unique affine transform")
    pa, pb, pc, pd, pe, pf = params  # x' = a x + b y + e, y' = c x + d y + f
    return np.array([[pa, pc], [pb, pd], [pe, pf]])


def apply(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (..., 2) through one T (3, 2)."""
    return homogeneous(points) @ T


def polygon_mask(polygon: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Pixels (h, w) whose centres lie inside `polygon` (even-odd rule); only its bounding
    box is searched."""
    h, w = shape
    inside = np.zeros(shape, bool)
    polygon = np.asarray(polygon, float)
    (x0, y0), (x1, y1) = np.floor(polygon.min(0)).astype(int), np.ceil(polygon.max(0)).astype(int)
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1 + 1, w), min(y1 + 1, h)
    if x0 >= x1 or y0 >= y1:
        return inside
    y, x = np.mgrid[y0:y1, x0:x1] + 0.5
    box = np.zeros(x.shape, bool)
    for (ax, ay), (bx, by) in zip(polygon, np.roll(polygon, -1, axis=0)):
        if ay == by:
            continue
        cross = (ay <= y) != (by <= y)
        at = ax + (y - ay) * (bx - ax) / (by - ay)
        box ^= cross & (x < at)
    inside[y0:y1, x0:x1] = box
    return inside
