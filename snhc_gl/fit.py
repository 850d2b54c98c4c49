"""Facial adaptation: the 85 model vertices of a face from its 68 landmarks (iBUG/dlib layout).

Feature points come straight from the landmarks (the EOS ibug -> MPEG-4 table,
reference/mpeg4_fba.md §3) or from simple combinations of them (eyelid middles, pupils, chin
boss, cheeks); the outer ring is a convex super-ellipse around the face that stays still, so
the head-and-shoulders background does not move. Needs numpy only: the landmark detector
itself runs at build time (scripts/build_face_model.py).
"""

from __future__ import annotations

import numpy as np

from .face import LIP_PAIRS

#: Vertices taken directly from one landmark (0-based iBUG-68 index).
FROM_LANDMARK: dict[str, int] = {
    # jaw contour (subject's right = image left first)
    "jaw.00": 0, "jaw.02": 2, "jaw.04": 4, "jaw.06": 6, "jaw.07": 7, "2.1": 8, "jaw.09": 9,
    "jaw.10": 10, "jaw.12": 12, "jaw.14": 14, "jaw.16": 16,
    # brows
    "4.6": 17, "brow.r.2": 18, "4.4": 19, "brow.r.4": 20, "4.2": 21,
    "4.1": 22, "brow.l.2": 23, "4.3": 24, "brow.l.4": 25, "4.5": 26,
    # eye corners and the upper-lid points beside the middle
    "3.12": 36, "lid.r.uo": 37, "lid.r.ui": 38, "3.8": 39,
    "3.11": 42, "lid.l.ui": 43, "lid.l.uo": 44, "3.7": 45,
    # nose
    "nose.root": 27, "9.3": 30, "9.2": 31, "9.15": 33, "9.1": 35,
    # outer lip, right corner first, clockwise in the image
    "8.4": 48, "lip.ou.r": 49, "8.6": 50, "8.1": 51, "8.5": 52, "lip.ou.l": 53, "8.3": 54,
    "lip.ol.l": 55, "8.7": 56, "8.2": 57, "8.8": 58, "lip.ol.r": 59,
    # inner lip
    "2.5": 60, "2.7": 61, "2.2": 62, "2.6": 63, "2.4": 64, "2.8": 65, "2.3": 66, "2.9": 67,
}

#: Vertices placed as weighted sums of landmarks: name -> {landmark: weight}.
FROM_COMBINATION: dict[str, dict[int, float]] = {
    "3.2": {37: 0.5, 38: 0.5}, "3.4": {40: 0.5, 41: 0.5},
    "3.6": {36: 1 / 6, 37: 1 / 6, 38: 1 / 6, 39: 1 / 6, 40: 1 / 6, 41: 1 / 6},
    "3.1": {43: 0.5, 44: 0.5}, "3.3": {46: 0.5, 47: 0.5},
    "3.5": {42: 1 / 6, 43: 1 / 6, 44: 1 / 6, 45: 1 / 6, 46: 1 / 6, 47: 1 / 6},
    "2.10": {57: 0.45, 8: 0.55},
    "5.1": {54: 0.55, 12: 0.45}, "5.2": {48: 0.55, 4: 0.45},  # cheeks (puff)
    "5.3": {46: 0.45, 35: 0.2, 14: 0.35}, "5.4": {41: 0.45, 31: 0.2, 2: 0.35},  # cheekbones
    "fold.l": {35: 0.45, 54: 0.45, 13: 0.10}, "fold.r": {31: 0.45, 48: 0.45, 3: 0.10},
}

RING_SIZE = 18


def ring_names() -> list[str]:
    return [f"ring.{i:02d}" for i in range(RING_SIZE)]


def vertex_names() -> list[str]:
    """All 85 vertex names, in the model's order."""
    return ring_names() + list(FROM_LANDMARK) + list(FROM_COMBINATION)


def outer_ring(landmarks: np.ndarray) -> np.ndarray:
    """RING_SIZE points on a super-ellipse (|x|^4 + |y|^4 = 1) around the face: from a bit
    above the brows to below the chin, wider than the jaw."""
    lm = np.asarray(landmarks, float)
    width = lm[16, 0] - lm[0, 0]
    brow_y = lm[17:27, 1].min()
    chin_y = lm[8, 1]
    height = chin_y - brow_y
    top, bottom = brow_y - 0.2 * height, chin_y + 0.28 * height
    cx, cy = (lm[0, 0] + lm[16, 0]) / 2, (top + bottom) / 2
    rx, ry = 0.66 * width, (bottom - top) / 2
    t = np.linspace(0, 2 * np.pi, RING_SIZE, endpoint=False) + np.pi / RING_SIZE
    c, s = np.cos(t), np.sin(t)
    x = np.sign(c) * np.abs(c) ** 0.5
    y = np.sign(s) * np.abs(s) ** 0.5
    return np.stack([cx + rx * x, cy + ry * y], axis=1)


def vertices_from_landmarks(landmarks: np.ndarray) -> dict[str, np.ndarray]:
    """Name -> (x, y) for all 85 vertices of a neutral face; the mouth is closed exactly."""
    lm = np.asarray(landmarks, float)
    if lm.shape != (68, 2):
        raise ValueError(f"expected 68 landmarks, got an array of shape {lm.shape}")
    out = {n: p for n, p in zip(ring_names(), outer_ring(lm))}
    out.update({n: lm[i].copy() for n, i in FROM_LANDMARK.items()})
    out.update({n: sum(w * lm[i] for i, w in mix.items()) for n, mix in FROM_COMBINATION.items()})
    for upper, lower in LIP_PAIRS:  # neutral face: mouth closed, lips touching
        mid = (out[upper] + out[lower]) / 2
        out[upper], out[lower] = mid.copy(), mid.copy()
    return out
