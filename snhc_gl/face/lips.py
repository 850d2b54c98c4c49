"""What a photo's mouth shows, read from its pixels: where its inner-lip edge is (dlib's
inner-lip points, moved off the teeth where they fall on them), how far the lips are parted,
whether teeth show, and the colours of its lips and skin.

Teeth are told by their enamel: light and unsaturated pixels ((max - min) / max below
ENAMEL_SATURATION, at least ENAMEL_LIGHT of the lips' median brightness), where lips and skin
are redder (saturation 0.24-0.30 on the fixtures' faces, teeth 0.14).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .affine import polygon_mask
from .derived import per_face
from .model import Face, LIP_PAIRS, MOUTH_LOOP, OUTER_LOOP, signed_areas
from .pictures import load_photo

ENAMEL_SATURATION = 0.2
ENAMEL_LIGHT = 0.6
PARTED = 0.02  # lips parted by more than this share of the eye distance
WIDE_OPEN = 0.2  # parted this much (about 13 mm): someone speaking; closed, with a warning
TEETH = 0.2  # teeth shown: enamel over this share of the opening
#: Each paired inner-lip point and the outer-lip point above or below it: the way off the
#: teeth toward the lip.
OUTWARD = {"2.7": "8.6", "2.2": "8.1", "2.6": "8.5", "2.9": "8.8", "2.3": "8.2", "2.8": "8.7"}
REFINE_REACH = 2 / 3  # an inner-lip point moves at most this part of the way to the outer lip
EDGE_MARGIN = 1.5  # photo pixels past the last enamel one: filtering blends in its neighbour


def enamel(rgb: np.ndarray, lips_value: float) -> np.ndarray:
    """Which of the (..., 3) pixels look like teeth."""
    rgb = np.asarray(rgb, float)
    top, low = rgb.max(-1), rgb.min(-1)
    saturation = (top - low) / np.maximum(top, 1)
    return (saturation < ENAMEL_SATURATION) & (top >= ENAMEL_LIGHT * lips_value)


def _lips(photo: np.ndarray, points) -> np.ndarray:
    """Which pixels are the lips: inside the outer lip, outside the inner loop."""
    shape = photo.shape[:2]
    return (polygon_mask(np.array([points[n] for n in OUTER_LOOP]), shape)
            & ~polygon_mask(np.array([points[n] for n in MOUTH_LOOP]), shape))


def _lips_value(photo: np.ndarray, points) -> float:
    """The median brightness (max channel) of the lips."""
    mask = _lips(photo, points)
    return float(np.median(photo[mask].max(-1))) if mask.any() else 255.0


def inner_lip(photo: np.ndarray, known: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The paired inner-lip points on the photo's own lip edge: each of dlib's that stands
    on enamel moved toward its outer-lip point, a pixel at a time, until it is off it (and
    EDGE_MARGIN further, within REFINE_REACH of the way)."""
    value = _lips_value(photo, known)
    h, w = photo.shape[:2]
    out = {}
    for name, outer in OUTWARD.items():
        p, q = np.asarray(known[name], float), np.asarray(known[outer], float)
        steps = max(1, int(np.ceil(np.linalg.norm(q - p) * REFINE_REACH)))
        way = (q - p) / max(np.linalg.norm(q - p), 1e-9)
        for k in range(steps + 1):
            at = p + (q - p) * REFINE_REACH * k / steps
            x, y = int(np.clip(at[0], 0, w - 1)), int(np.clip(at[1], 0, h - 1))
            if not enamel(photo[y, x], value):
                break
        out[name] = at + way * min(EDGE_MARGIN, np.linalg.norm(q - at) / 2)
    return out


def biting_edge(photo: np.ndarray, upper: np.ndarray, lower: np.ndarray,
                lips_value: float) -> np.ndarray:
    """Where, down from the inner upper lip to the inner lower lip, the upper teeth end:
    the end of the first run of enamel (the lower lip itself if it runs all the way, the
    midpoint if there is none)."""
    n = max(2, int(np.ceil(np.linalg.norm(lower - upper))) + 1)
    t = np.linspace(0, 1, n)
    at = upper + (lower - upper) * t[:, None]
    h, w = photo.shape[:2]
    xy = np.clip(at.astype(int), 0, [w - 1, h - 1])
    teeth = enamel(photo[xy[:, 1], xy[:, 0]], lips_value)
    if not teeth.any():
        return (upper + lower) / 2
    first = int(np.argmax(teeth))
    after = ~teeth[first:]
    end = first + int(np.argmax(after)) if after.any() else n - 1
    return at[end]


@dataclass(frozen=True)
class MouthShown:
    gap: float  # the widest gap between paired inner-lip points, in eye distances
    teeth: float  # the part of the opening that is enamel

    @property
    def parted(self) -> bool:
        return self.gap > PARTED

    @property
    def shows_teeth(self) -> bool:
        return self.parted and self.teeth > TEETH

    def summary(self) -> str:
        if not self.parted:
            return "mouth closed"
        return (f"mouth parted {100 * self.gap:.0f}% of the eye distance"
                + (", teeth shown" if self.shows_teeth else ""))


def knows_mouth(points) -> bool:
    """Whether `points` name every point what the mouth shows is read from."""
    return all(n in points for n in (*MOUTH_LOOP, *OUTER_LOOP, "3.5", "3.6"))


def _eye_distance(points) -> float:
    return float(np.linalg.norm(np.asarray(points["3.5"]) - np.asarray(points["3.6"])))


def shown(photo: np.ndarray, points: dict[str, np.ndarray]) -> MouthShown:
    """What the mouth shows whose feature points in `photo` are `points`."""
    gap = max(np.linalg.norm(np.asarray(points[u]) - points[lo]) for u, lo in LIP_PAIRS)
    loop = np.array([points[n] for n in MOUTH_LOOP])
    opening = polygon_mask(loop, photo.shape[:2])
    teeth = 0.0
    if opening.any():
        teeth = float(enamel(photo[opening], _lips_value(photo, points)).mean())
    return MouthShown(float(gap) / _eye_distance(points), teeth)


def texture_of(photo: np.ndarray, names: list[str], vertices: np.ndarray,
               triangles: np.ndarray, known: dict[str, np.ndarray]) -> np.ndarray | None:
    """Where a fitted face's vertices are drawn from: its neutral `vertices`, but on a photo
    with parted lips the inner lip where the photo shows it (so a closed frame stretches the
    lips over the teeth). None where that is the neutral face itself (a closed mouth), or
    where the photo's inner lip would fold the mesh."""
    if not knows_mouth(known):
        return None  # feature points given by hand without the lips
    edge = {**known, **inner_lip(photo, known)}
    if not shown(photo, edge).parted:
        return None
    texture = np.array(vertices, float)
    for name in OUTWARD:
        texture[names.index(name)] = edge[name]
    area = signed_areas(texture, triangles)
    return texture if np.all(area > 1e-3) or np.all(area < -1e-3) else None


@per_face
def pixels_of(face: Face) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The face's photo (RGB) and its points where the photo shows them (its texture)."""
    return (np.asarray(load_photo(face.photo)),
            {n: face.texture[i] for i, n in enumerate(face.names)})


@per_face
def of_face(face: Face) -> MouthShown:
    """What the face's photo shows of its mouth, from where its vertices are drawn from."""
    return shown(*pixels_of(face))


@per_face
def lips_value_of(face: Face) -> float:
    return _lips_value(*pixels_of(face))


@per_face
def colours(face: Face) -> tuple[np.ndarray, np.ndarray]:
    """(skin, lips): the median RGB of the cheeks beside the mouth and of the lips."""
    photo, pts = pixels_of(face)
    lips = _lips(photo, pts)
    cheeks = polygon_mask(np.array([pts[n] for n in ("5.4", "9.2", "fold.r", "5.2")]),
                          photo.shape[:2]) | polygon_mask(
        np.array([pts[n] for n in ("5.3", "9.1", "fold.l", "5.1")]), photo.shape[:2])
    grey = np.array([170.0, 150.0, 140.0])
    skin = np.median(photo[cheeks], 0) if cheeks.any() else grey
    lip = np.median(photo[lips], 0) if lips.any() else grey
    return skin.astype(float), lip.astype(float)
