"""The mouth interior layer, drawn beneath the face mesh's hole inside the inner-lip loop.

Where the photo shows no teeth (a closed mouth), the bundled interior: cavity, upper teeth
(fixed to the head), lower teeth (moving with the jaw) and, for /TH DH/, the tongue tip, as
textured quads sized by the face's mouth width and MNS0, their colours tinted from the
photo's own lips and skin (no grey teeth against warm lips). Texture:
assets/mouth_interior.png (scripts/make_mouth_texture.py), one horizontal band per quad.

Where the photo shows teeth, they are the interior: the region inside the photo's inner-lip
loop, split at the upper teeth's biting edge into an upper row fixed to the head and a lower
row moving with the jaw, drawn from the photo over the cavity (and the tongue).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from PIL import Image

from ..core.fap import Fap
from ..core.paths import asset_path
from ..face import lips
from ..face.derived import per_face
from ..face.model import Face, MOUTH_LOOP
from . import lip_curve

TEXTURE = "mouth_interior.png"
def strip_triangles(n: int) -> np.ndarray:
    """The triangles between two chains of n points across the mouth that share their ends
    (the corners): indices into the top chain (0 to n - 1) and the bottom one (n to 2n - 1),
    none of zero width."""
    tris = [[0, 1, n + 1]]
    for i in range(1, n - 2):
        tris += [[i, i + 1, n + i + 1], [i, n + i + 1, n + i]]
    return np.array(tris + [[n - 2, n - 1, 2 * n - 2]])


#: The photo's two rows of teeth are a strip each, between chains along the lips' curves
#: (lip_curve.py: the inner-lip chain's 5 points and the curve's between them).
CHAIN = (len(lip_curve.UPPER) - 1) * (lip_curve.K + 1) + 1
_STRIP = strip_triangles(CHAIN)
ROW_TRIANGLES = 2 * len(_STRIP)
TEXTURE_HEIGHT = 256
# Texture rows of each band, in draw order (later bands cover earlier ones).
BANDS = {"cavity": (0, 128), "lower_teeth": (176, 224), "tongue": (224, 256),
         "upper_teeth": (128, 176)}
#: A mouth barely parted shows the shadow behind the lips, not the teeth: the teeth (the
#: bundled ones or the photo's) and tongue come out of it (their opacity 0 to 1) as the inner
#: lips part from SHADOWED to LIT of the mouth's width at rest (the typical /IY/ opens 8-20%
#: of it, /AA/ 25-40%); before, a hair-thin opening drew them as light dashes along the lips.
SHADOWED, LIT = 0.02, 0.08


@dataclass(frozen=True)
class MouthQuads:
    """(n, 4, 2) corner positions in image pixels (top-left, top-right, bottom-right,
    bottom-left), (n, 4, 2) texture coordinates and the BANDS each is, in draw order; then the
    photo's own rows, drawn over them: (m, 3, 2) triangles in image pixels and where in the
    photo each corner is drawn from (m = 0 where the photo shows no teeth); and how far all
    but the cavity are out of the mouth's shadow (their opacity: SHADOWED, LIT)."""

    positions: np.ndarray
    uvs: np.ndarray
    bands: tuple[str, ...] = tuple(BANDS)
    rows: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 2)))
    row_texels: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 2)))
    lit: float = 1.0

    @property
    def opacity(self) -> np.ndarray:
        """Each quad's: the cavity whole, the rest `lit`."""
        return np.array([1.0 if band == "cavity" else self.lit for band in self.bands])

    def moved(self, move) -> MouthQuads:
        """The layer carried by `move` (points -> points: the head's motion)."""
        return replace(self, positions=move(self.positions), rows=move(self.rows))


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
    lit = float(np.clip((_parted(face, vertices) - SHADOWED) / (LIT - SHADOWED), 0.0, 1.0))
    rows = photo_rows(face)
    if rows is None:
        return MouthQuads(np.array([cavity, lower, tongue, upper], float), _UVS, lit=lit)
    top, split, bottom = rows
    # Where the frame's upper lip has risen above the photo's, the upper teeth reach up to
    # it (their gums, behind the lip) rather than leave the cavity showing above them.
    lay = lip_curve.layout(face)
    now, _ = lip_curve.chains(vertices[list(lay.upper)], vertices[list(lay.lower)])
    risen = top.copy()
    risen[1:-1, 1] = np.minimum(top[1:-1, 1], now[1:-1, 1])
    band = [list(BANDS).index(b) for b in ("cavity", "tongue")]
    return MouthQuads(np.array([cavity, tongue], float), _UVS[band], ("cavity", "tongue"),
                      np.concatenate([_strip(split + jaw, bottom + jaw), _strip(risen, split)]),
                      np.concatenate([_strip(split, bottom), _strip(top, split)]), lit)


def _parted(face: Face, vertices: np.ndarray) -> float:
    """How far the inner lips are apart (the widest pair's gap) of the mouth's rest width."""
    upper, lower = (vertices[[face.index[n] for n in chain[1:-1]]]
                    for chain in (lip_curve.UPPER, lip_curve.LOWER))
    width = np.linalg.norm(face.point("8.3") - face.point("8.4"))
    return float(np.max(lower[:, 1] - upper[:, 1], initial=0.0)) / max(width, 1e-9)


def _strip(top: np.ndarray, bottom: np.ndarray) -> np.ndarray:
    return np.concatenate([top, bottom])[_STRIP]


@per_face
def photo_rows(face: Face) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The photo's mouth as three chains across it, corner to corner, in photo pixels: its
    inner upper lip, the upper teeth's biting edge down each inner-lip pair, its inner lower
    lip (the upper row of teeth lies between the first two, the lower between the last),
    each along the lips' curve (CHAIN points); None where the photo shows no teeth."""
    if not lips.of_face(face).shows_teeth:
        return None
    photo, at = lips.pixels_of(face)
    right, left = at["2.5"], at["2.4"]
    upper = [at[u] for u in lip_curve.UPPER[1:-1]]
    lower = [at[lo] for lo in lip_curve.LOWER[1:-1]]
    value = lips.lips_value_of(face)
    edge = [lips.biting_edge(photo, u, lo, value) for u, lo in zip(upper, lower)]
    top, bottom = lip_curve.chains(np.array([right, *upper, left]),
                                   np.array([right, *lower, left]))
    return top, lip_curve.through(np.array([right, *edge, left])), bottom


@per_face
def interior_texture(face: Face) -> np.ndarray:
    """The bundled interior texture (RGBA) in the face's colours: the cavity and tongue
    from its lips, darkened; the teeth a warm white from its skin, in the mouth's shade."""
    tex = np.asarray(Image.open(asset_path(TEXTURE)).convert("RGBA")).astype(float)
    skin, lip = lips.colours(face)
    targets = {"cavity": lip * 0.25, "tongue": lip * 0.75,
               "upper_teeth": (0.55 * 255 + 0.45 * skin) * 0.72,
               "lower_teeth": (0.55 * 255 + 0.45 * skin) * 0.6}
    for name, (top, bottom) in BANDS.items():
        band = tex[top:bottom]
        seen = band[..., 3] > 200
        mean = band[seen][:, :3].mean(0)
        band[..., :3] *= np.clip(targets[name] / np.maximum(mean, 1), 0.3, 3.0)
    return np.clip(np.rint(tex), 0, 255).astype(np.uint8)
