"""Facial adaptation: the 85 model vertices of a face from its 68 landmarks (iBUG/dlib
layout) or from feature points given by hand.

Feature points come straight from the landmarks (the EOS ibug -> MPEG-4 table,
reference/mpeg4_fba.md §3) or from simple combinations of them (eyelid middles, pupils).
Every other vertex (the chin boss, cheeks, folds and the static outer ring) is placed by the
generic model (assets/generic_face.json) under the least-squares global affine that best
maps the generic model's known points onto the face's (the paper's Eq. 5-6), plus a smooth
local correction: the known points' residuals, interpolated by inverse squared distance.
Needs numpy only; the landmark detector is in landmarks.py.
"""

from __future__ import annotations

from pathlib import Path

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
}

#: How the generic model's other vertices were first placed (scripts/build_face_model.py,
#: on the default face); fitting places them by the generic model instead.
CONSTRUCTION: dict[str, dict[int, float]] = {
    "2.10": {57: 0.45, 8: 0.55},
    "5.1": {54: 0.55, 12: 0.45}, "5.2": {48: 0.55, 4: 0.45},  # cheeks (puff)
    "5.3": {46: 0.45, 35: 0.2, 14: 0.35}, "5.4": {41: 0.45, 31: 0.2, 2: 0.35},  # cheekbones
    "fold.l": {35: 0.45, 54: 0.45, 13: 0.10}, "fold.r": {31: 0.45, 48: 0.45, 3: 0.10},
}

#: iBUG-68 index of each landmark's mirror image (the face seen in a mirror).
LANDMARK_MIRROR = ([16 - i for i in range(17)] + [26 - (i - 17) for i in range(17, 27)]
                   + [27, 28, 29, 30, 35, 34, 33, 32, 31]
                   + [45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40]
                   + [54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55]
                   + [64, 63, 62, 61, 60, 67, 66, 65])

RING_SIZE = 18


def ring_names() -> list[str]:
    return [f"ring.{i:02d}" for i in range(RING_SIZE)]


def vertex_names() -> list[str]:
    """All 85 vertex names, in the model's order."""
    return ring_names() + list(FROM_LANDMARK) + list(FROM_COMBINATION) + list(CONSTRUCTION)


def mirror_name(name: str) -> str:
    """The vertex that `name` becomes in a mirror image of the face ("3.5" <-> "3.6")."""
    if name.startswith("ring."):
        return f"ring.{(RING_SIZE // 2 - 1 - int(name[5:])) % RING_SIZE:02d}"
    for table in (FROM_LANDMARK, FROM_COMBINATION, CONSTRUCTION):
        if name in table:
            break
    if table is FROM_LANDMARK:
        flipped = LANDMARK_MIRROR[FROM_LANDMARK[name]]
        return next(n for n, i in FROM_LANDMARK.items() if i == flipped)
    mix = {LANDMARK_MIRROR[i]: w for i, w in table[name].items()}
    return next(n for n, m in table.items()
                if set(m) == set(mix) and all(abs(m[i] - mix[i]) < 1e-9 for i in m))


def known_from_landmarks(landmarks: np.ndarray) -> dict[str, np.ndarray]:
    """The feature points that come from the landmarks (directly or as their means)."""
    lm = np.asarray(landmarks, float)
    if lm.shape != (68, 2):
        raise ValueError(f"expected 68 landmarks, got an array of shape {lm.shape}")
    out = {n: lm[i].copy() for n, i in FROM_LANDMARK.items()}
    out.update({n: sum(w * lm[i] for i, w in mix.items()) for n, mix in FROM_COMBINATION.items()})
    return out


def _close_mouth(out: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A neutral face has its mouth closed: each inner-lip pair meets halfway."""
    for upper, lower in LIP_PAIRS:
        mid = (out[upper] + out[lower]) / 2
        out[upper], out[lower] = mid.copy(), mid.copy()
    return out


def fit_vertices(known: dict[str, np.ndarray], generic: dict[str, np.ndarray],
                 names: list[str]) -> dict[str, np.ndarray]:
    """All vertices of a face from some known ones: known vertices as given, the rest by the
    generic model under the global affine of the known ones (Eq. 5-6) plus the known ones'
    residuals interpolated by inverse squared distance (in the generic model's frame)."""
    from .affine import apply, global_transform
    have = [n for n in names if n in known]
    if len(have) < 6:
        raise ValueError(f"at least 6 known feature points are needed, got {len(have)}")
    g_known = np.array([generic[n] for n in have])
    f_known = np.array([known[n] for n in have], float)
    T = global_transform(g_known, f_known)
    residual = f_known - apply(T, g_known)
    out = {n: np.asarray(known[n], float) for n in have}
    for n in names:
        if n in out:
            continue
        d2 = np.sum((g_known - generic[n]) ** 2, axis=1)
        w = 1.0 / (d2 + 1e-3)
        out[n] = apply(T, np.asarray(generic[n])) + (w[:, None] * residual).sum(0) / w.sum()
    return _close_mouth(out)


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


def construct_from_landmarks(landmarks: np.ndarray) -> dict[str, np.ndarray]:
    """How the generic model was first made (on the default face): every vertex by rule
    from the landmarks, the ring a super-ellipse around them; the mouth closed exactly."""
    lm = np.asarray(landmarks, float)
    if lm.shape != (68, 2):
        raise ValueError(f"expected 68 landmarks, got an array of shape {lm.shape}")
    out = {n: p for n, p in zip(ring_names(), outer_ring(lm))}
    out.update(known_from_landmarks(lm))
    out.update({n: sum(w * lm[i] for i, w in mix.items()) for n, mix in CONSTRUCTION.items()})
    return _close_mouth(out)


# ---- fitting a photo ----------------------------------------------------------------------

def generic_model() -> tuple[list[str], dict[str, np.ndarray], np.ndarray]:
    """(names, normalised positions, triangles) of the generic model."""
    import json

    from .paths import asset_path
    data = json.loads(asset_path("generic_face.json").read_text(encoding="utf-8"))
    pos = {n: np.array(p, float) for n, p in data["positions"].items()}
    return data["names"], pos, np.array(data["triangles"], np.int32)


def keep_inside(vertices: dict[str, np.ndarray], size: tuple[int, int]) -> None:
    """Pull ring vertices that fall outside the photo back onto its border."""
    w, h = size
    for n in ring_names():
        vertices[n] = np.clip(vertices[n], [0.0, 0.0], [float(w), float(h)])


def fit_photo(photo, known: dict[str, np.ndarray] | None = None, face_index: int = 0,
              warn=None):
    """The face model of a photo: landmarks found with dlib (or `known` feature points
    given by hand), the rest of the 85 vertices placed by the generic model."""
    from .errors import SnhcError
    from .face import Face, load_photo
    image = load_photo(photo)
    if known is None:
        from .landmarks import find_faces
        faces = find_faces(image)
        if not faces:
            raise SnhcError(f"no face found in {photo}; give a frontal photo of one face, or "
                            "its feature points with --points")
        if len(faces) > 1 and warn is not None:
            warn(f"found {len(faces)} faces in {photo}; using face {face_index} "
                 f"(0 is the largest; --face-index picks another)")
        if not 0 <= face_index < len(faces):
            raise SnhcError(f"--face-index {face_index} is out of range: {len(faces)} "
                            f"face{'s' if len(faces) > 1 else ''} found")
        landmarks = faces[face_index]
        known = known_from_landmarks(landmarks)
    else:
        landmarks = None
        unknown = sorted(set(known) - set(vertex_names()))
        if unknown:
            raise SnhcError(f"--points names {', '.join(unknown[:5])}, which the model does "
                            "not have; use MPEG-4 feature point names such as 2.1 or 3.5")
    names, generic, triangles = generic_model()
    try:
        vertices = fit_vertices(known, generic, names)
    except ValueError as exc:
        raise SnhcError(f"cannot fit the face: {exc}") from None
    keep_inside(vertices, image.size)
    return Face.from_parts(Path(photo), names, np.array([vertices[n] for n in names]),
                           triangles, about=f"Fitted by snhc-gl from {Path(photo).name}",
                           landmarks=landmarks)
