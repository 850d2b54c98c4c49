"""How far animation may deform the face mesh's triangles: never folded or flattened below
UNFOLD_FLOOR of their neutral area (`first_drop` finds how much of a move keeps that), never
stretched past MAX_STRETCH (`stretch` measures it). model.Face.deform applies both
(`unstretch`, then `unfold`)."""

from __future__ import annotations

import numpy as np

from .meshfit import orientation

#: The least part of its neutral area that animation leaves any triangle (`unfold`).
UNFOLD_FLOOR = 0.005
UNFOLD_ROUNDS = 20
#: The most any triangle outside the lips is drawn stretched, in any direction, against its
#: neutral shape (`unstretch`): beyond it the photo smears into streaks (a thin cheek
#: triangle beside a smiling photo's mouth corner under /UW/ reached 7.9x; the bundled
#: face's worst viseme 2.6x). The lips themselves stretch as they open and close.
MAX_STRETCH = 3.0


def stretch(corners: np.ndarray, moved: np.ndarray) -> np.ndarray:
    """For triangles (n, 3, 2) moved to `moved`: the largest factor by which each is
    stretched in some direction (the larger singular value of its affine map), in closed
    form for 2x2 maps (a linear solver's per-matrix overhead was 6x the rest of a frame's
    deformation)."""
    p = corners[:, 1:] - corners[:, :1]  # rows: the two edges from the first corner
    q = moved[:, 1:] - moved[:, :1]
    det = p[:, 0, 0] * p[:, 1, 1] - p[:, 0, 1] * p[:, 1, 0]
    with np.errstate(all="ignore"):  # M = p^-1 q, by the adjugate
        a = (p[:, 1, 1] * q[:, 0, 0] - p[:, 0, 1] * q[:, 1, 0]) / det
        b = (p[:, 1, 1] * q[:, 0, 1] - p[:, 0, 1] * q[:, 1, 1]) / det
        c = (p[:, 0, 0] * q[:, 1, 0] - p[:, 1, 0] * q[:, 0, 0]) / det
        d = (p[:, 0, 0] * q[:, 1, 1] - p[:, 1, 0] * q[:, 0, 1]) / det
        frob, area = a * a + b * b + c * c + d * d, a * d - b * c
        top = np.sqrt((frob + np.sqrt(np.maximum(frob * frob - 4 * area * area, 0))) / 2)
    return np.nan_to_num(top, nan=np.inf)


def first_drop(corners: np.ndarray, move: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """For triangles with neutral `corners` (n, 3, 2) moving by `move` (n, 3, 2): the
    largest s in [0, 1] such that each keeps area >= floor all the way along s x move
    (its area is a quadratic in s; the answer is just short of its first root)."""
    p1, p2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    e1, e2 = move[:, 1] - move[:, 0], move[:, 2] - move[:, 0]

    def cross(a, b):
        return 0.5 * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    # area(s) = c0 + c1 s + c2 s^2, in the sign of the neutral area (made positive here)
    sign = np.sign(cross(p1, p2))
    c0 = sign * cross(p1, p2) - sign * floor
    c1 = sign * (cross(p1, e2) + cross(e1, p2))
    c2 = sign * cross(e1, e2)
    # Smallest root in (0, 1]: c2 ~ 0 is the linear case; c0 > 0, so a root with
    # c2 != 0 needs a real discriminant.
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(c1 * c1 - 4 * c2 * c0, 0.0))
        quad = np.abs(c2) > 1e-12
        r1 = np.where(quad, (-c1 - disc) / (2 * c2), -c0 / c1)
        r2 = np.where(quad, (-c1 + disc) / (2 * c2), np.inf)
        real = ~quad | (c1 * c1 - 4 * c2 * c0 >= 0)
    roots = np.stack([r1, r2], 1)
    roots = np.where(real[:, None] & (roots > 0) & (roots <= 1), roots, np.inf)
    first = roots.min(1)
    return np.where(np.isfinite(first), first * (1 - 1e-6), 1.0)


def unstretch(neutral: np.ndarray, tri: np.ndarray, tri_neutral: np.ndarray,
              v: np.ndarray) -> np.ndarray:
    """The frame `v` with none of the triangles `tri` stretched beyond MAX_STRETCH: the
    displacements of an offending triangle's vertices are scaled back (by bisection, to the
    largest part that keeps it within the bound), repeated while that stretches a
    neighbour. `tri_neutral`: neutral[tri]."""
    n = neutral
    bad = np.flatnonzero(stretch(tri_neutral, v[tri]) > MAX_STRETCH)
    if not len(bad):
        return v
    move = v - n
    for _ in range(UNFOLD_ROUNDS):
        if not len(bad):
            break
        lo, hi = np.zeros(len(bad)), np.ones(len(bad))
        for _ in range(12):
            mid = (lo + hi) / 2
            ok = stretch(n[tri[bad]], n[tri[bad]] + mid[:, None, None] * move[tri[bad]]) \
                <= MAX_STRETCH
            lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
        scale = np.ones(len(v))
        np.minimum.at(scale, tri[bad].ravel(), np.repeat(lo, 3))
        move = move * scale[:, None]
        bad = np.flatnonzero(stretch(n[tri], (n + move)[tri]) > MAX_STRETCH)
    return n + move


def unfold(neutral: np.ndarray, tri: np.ndarray, a0: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The frame `v` with every triangle keeping at least UNFOLD_FLOOR of its neutral area
    `a0`: where FAPs would fold or flatten a triangle (a lip corner under an extreme .fap
    value, the lids of a shut eye), its three vertices' displacements are scaled back just
    enough, repeated while that squeezes a neighbour; a last resort scales the whole
    frame's displacement. Frames that fold nothing are returned as they are."""
    def ratio(points):
        return 0.5 * orientation(points, tri) / a0
    bad = np.flatnonzero(ratio(v) < UNFOLD_FLOOR)
    if not len(bad):
        return v
    floor = UNFOLD_FLOOR * a0
    move = v - neutral
    for _ in range(UNFOLD_ROUNDS):
        if not len(bad):
            return neutral + move
        keep = first_drop(neutral[tri[bad]], move[tri[bad]], floor[bad])
        scale = np.ones(len(v))
        np.minimum.at(scale, tri[bad].ravel(), np.repeat(keep, 3))
        move = move * scale[:, None]
        bad = np.flatnonzero(ratio(neutral + move) < UNFOLD_FLOOR)
    keep = first_drop(neutral[tri], move[tri], floor).min()
    return neutral + keep * move
