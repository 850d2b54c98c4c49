"""What a photo's eyes show, read from its pixels: each eye's opening between the lids,
the iris inside it, and the photo with the irises taken out (the sclera behind them), so
that the eye layer (render/eyes.py) can turn the photo's own iris inside the opening.

The iris is where the fit's dense landmarks saw it (face/dense.py: its centre and radius),
where the face model has them and the centre lies in the opening; else it is found as the
darkest disc in the opening: a disc of radius 0.21 of the eye's
width (a human iris is about 12 mm across an eye about 28 mm wide) slid along the opening
at the pupil point's height, half a pixel at a time; the centre whose disc (its part inside
the opening) has the lowest mean brightness wins. An opening less than MIN_OPENING pixels
tall (an eye shut, or narrowed past reading, in the photo) gets no eye layer: that eye is
drawn from the photo as it is and does not look around. Behind the iris, each row of the
opening is filled across the iris by a straight blend of the sclera just left and right of
it on that row (the median of its three nearest light pixels each side: the opening's
brightest 60-95%, the white of the eye without its glints; that white's median colour
where a row has none) (the other side's colour alone where the iris touches a corner).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .affine import polygon_mask
from .derived import per_face
from .lips import pixels_of
from .model import EYE_LOOPS, PUPILS, Face

IRIS_SHARE = 0.21  # iris radius / eye width
MIN_OPENING = 3.0  # photo pixels between the lids
BEHIND = 1.15  # the part of the iris radius filled in behind it
LUMA = np.array([0.299, 0.587, 0.114])  # a pixel's brightness from its RGB (Rec. 601)


@dataclass(frozen=True)
class PhotoEye:
    """One eye as the photo shows it (photo pixels): its opening's vertices (ids, in
    order), its pupil vertex, the iris's centre and radius."""

    loop: tuple[int, ...]
    pupil: int
    iris: np.ndarray
    radius: float


def _darkest_disc(photo: np.ndarray, opening: np.ndarray, xs: np.ndarray, y: float,
                  r: float) -> float:
    """The x (among xs) whose disc of radius r at height y is darkest inside the opening."""
    ys, xx = np.nonzero(opening)
    px, py, value = xx + 0.5, ys + 0.5, photo[ys, xx, :3].astype(float) @ LUMA
    best, best_x = np.inf, float(xs[len(xs) // 2])
    for x in xs:
        inside = (px - x) ** 2 + (py - y) ** 2 <= r * r
        if inside.sum() >= 3:
            mean = float(value[inside].mean())
            if mean < best:
                best, best_x = mean, float(x)
    return best_x


def find(photo: np.ndarray, points: np.ndarray, loop: tuple[int, ...], pupil: int,
         seen: tuple[np.ndarray, float] | None = None) -> PhotoEye | None:
    """The eye whose opening is the polygon points[loop] (None if it is too narrow); its
    iris where the landmarks `seen` it (centre, radius), if that lies in the opening, else
    the darkest disc."""
    polygon = points[list(loop)]
    corners = polygon[[0, len(loop) // 2 + 1]]
    width = float(np.linalg.norm(corners[1] - corners[0]))
    top, bottom = polygon[2], polygon[-1]  # the upper and lower lids' middles
    if bottom[1] - top[1] < MIN_OPENING or width < 4 * MIN_OPENING:
        return None
    opening = polygon_mask(polygon, photo.shape[:2])
    if opening.sum() < 8:
        return None
    if seen is not None:
        (x, y), r = seen
        if 0 <= int(y) < opening.shape[0] and 0 <= int(x) < opening.shape[1] and \
                opening[int(y), int(x)] and r > 0.5:
            return PhotoEye(tuple(loop), pupil, np.array([x, y], float), float(r))
    r = IRIS_SHARE * width
    lo, hi = sorted((corners[0][0], corners[1][0]))
    xs = np.arange(lo + 0.6 * r, hi - 0.6 * r + 1e-9, 0.5)
    if not len(xs):
        xs = np.array([(lo + hi) / 2])
    y = float(points[pupil][1])
    return PhotoEye(tuple(loop), pupil, np.array([_darkest_disc(photo, opening, xs, y, r), y]),
                    r)


def _fill_behind(photo: np.ndarray, eye: PhotoEye, polygon: np.ndarray) -> None:
    """The iris taken out of `photo` (in place): each row of the opening blended across."""
    opening = polygon_mask(polygon, photo.shape[:2])
    ys, xs = np.nonzero(opening)
    if not len(ys):
        return
    cx, cy = eye.iris
    reach = BEHIND * eye.radius
    colours = photo[ys, xs].astype(float)
    bright = colours @ LUMA
    lo, hi = np.quantile(bright, [0.6, 0.95])
    sclera = (bright >= lo) & (bright <= hi)  # the white of the eye, not its glints
    fallback = np.median(colours[sclera], 0) if sclera.any() else np.median(colours, 0)
    light = np.zeros(photo.shape[:2], bool)
    light[ys[sclera], xs[sclera]] = True
    for row in np.unique(ys):
        on_row = xs[ys == row]
        dy = row + 0.5 - cy
        if abs(dy) >= reach:
            continue
        half = np.sqrt(reach * reach - dy * dy)
        covered = on_row[np.abs(on_row + 0.5 - cx) <= half]
        if not len(covered):
            continue
        left = [x for x in on_row[on_row < covered.min()] if light[row, x]][-3:]
        right = [x for x in on_row[on_row > covered.max()] if light[row, x]][:3]
        a = np.median(photo[row, left].astype(float), 0) if left else None
        b = np.median(photo[row, right].astype(float), 0) if right else None
        if a is None and b is None:
            a = b = fallback
        a = b if a is None else a
        b = a if b is None else b
        u = (covered - covered.min() + 1) / (len(covered) + 1)
        photo[row, covered] = np.rint(a + (b - a) * u[:, None]).astype(photo.dtype)


@per_face
def of_face(face: Face) -> tuple[PhotoEye | None, PhotoEye | None]:
    """The face's two eyes (right, left) as its photo shows them; None for one without an
    eye layer."""
    photo, _ = pixels_of(face)
    return tuple(find(photo, face.texture, tuple(face.index[n] for n in loop),
                      face.index[pupil], face.iris(k))
                 for k, (loop, pupil) in enumerate(zip(EYE_LOOPS, PUPILS)))


def without_irises(face: Face, photo: np.ndarray) -> np.ndarray:
    """The photo with each eye layer's iris taken out (a copy; `photo` itself if none)."""
    eyes = [e for e in of_face(face) if e is not None]
    if not eyes:
        return photo
    out = np.array(photo, copy=True)
    for eye in eyes:
        _fill_behind(out, eye, face.texture[list(eye.loop)])
    return out
