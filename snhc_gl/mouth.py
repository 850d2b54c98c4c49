"""The mouth interior layer: cavity, upper teeth, lower teeth and tongue tip as textured quads.

The face mesh has a hole inside the inner-lip loop; this layer is drawn beneath it, so
parted lips show a dark cavity, the upper teeth (fixed to the head), the lower teeth (moving
with the jaw) and, for /TH DH/, the tongue tip between them. Sizes are fractions of the
face's mouth width and MNS0, so any face gets teeth that fit. Texture: assets/mouth_interior.png
(scripts/make_mouth_texture.py), one horizontal band per quad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .face import MOUTH_LOOP, Face
from .fap import Fap

TEXTURE = "mouth_interior.png"
TEXTURE_HEIGHT = 256
# Texture rows of each band, in draw order (later bands cover earlier ones).
BANDS = {"cavity": (0, 128), "lower_teeth": (176, 224), "tongue": (224, 256),
         "upper_teeth": (128, 176)}


@dataclass(frozen=True)
class MouthQuads:
    """(n, 4, 2) corner positions in image pixels (top-left, top-right, bottom-right,
    bottom-left) and (n, 4, 2) texture coordinates, in draw order."""

    positions: np.ndarray
    uvs: np.ndarray


def _band_uvs() -> np.ndarray:
    uvs = []
    for top, bottom in BANDS.values():
        v0, v1 = top / TEXTURE_HEIGHT, bottom / TEXTURE_HEIGHT
        uvs.append([[0, v0], [1, v0], [1, v1], [0, v1]])
    return np.array(uvs, float)


_UVS = _band_uvs()


def _rect(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def mouth_quads(face: Face, vertices: np.ndarray, faps: np.ndarray) -> MouthQuads:
    """The interior quads of a frame with these vertices and FAPs."""
    mns = face.fapu.MNS0
    unit = face.fapu.unit_px("MNS")
    right, left = face.point("2.5"), face.point("2.4")  # neutral inner corners
    cx, lip_y = (right[0] + left[0]) / 2, face.point("2.2")[1]
    half_w = (left[0] - right[0]) / 2
    chin = face.index["2.1"]
    jaw = face.displacement_basis[Fap.OPEN_JAW, chin] * faps[Fap.OPEN_JAW] \
        + face.displacement_basis[Fap.SHIFT_JAW, chin] * faps[Fap.SHIFT_JAW]
    loop = vertices[[face.index[n] for n in MOUTH_LOOP]]
    pad = 0.2 * mns
    (x0, y0), (x1, y1) = loop.min(axis=0) - pad, loop.max(axis=0) + pad
    cavity = _rect(x0, min(y0, lip_y - 0.5 * mns), x1, y1)
    upper = _rect(cx - 0.9 * half_w, lip_y - 0.5 * mns, cx + 0.9 * half_w, lip_y + 0.07 * mns)
    lw = 0.85 * half_w
    lower = np.array(_rect(cx - lw, lip_y + 0.01 * mns, cx + lw, lip_y + 0.5 * mns)) + jaw
    raise_tongue = faps[Fap.RAISE_TONGUE_TIP] * unit
    tw = 0.55 * half_w
    tongue = np.array(_rect(cx - tw, lip_y + 0.45 * mns, cx + tw, lip_y + 1.05 * mns)) \
        + jaw - [0, raise_tongue]
    positions = np.array([cavity, lower, tongue, upper], float)
    return MouthQuads(positions, _UVS)
