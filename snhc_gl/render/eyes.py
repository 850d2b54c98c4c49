"""The eye layer, drawn beneath the face mesh's holes inside the lids (as the mouth layer is
beneath the lips'): each eye whose photo shows an opening (face/eyes.py) is its sclera (the
photo with the iris taken out, drawn over the opening and around it, fixed in the head) and
its own iris, turned by FAPs 23-26 (eyeball yaw and pitch). The lids, drawn over it by the
face mesh, cover all but the opening, so they still close over the eye when it blinks.

An eyeball of radius EYEBALL x the eye's width turns the iris by that radius x sin(angle);
the iris's centre is kept inside the opening (at least 0.7 of its radius from either corner,
and within the middle half of the lids' gap), so it never leaves it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..core.fap import Fap
from ..face import eyes as photo_eyes
from ..face.model import Face, load_photo

EYEBALL = 0.45  # its radius / the eye's width
PLATE = 1.6  # how far past the opening (from its centre) the sclera is drawn
_YAW = (Fap.YAW_R_EYEBALL, Fap.YAW_L_EYEBALL)  # in EYE_LOOPS' order: right, left
_PITCH = (Fap.PITCH_R_EYEBALL, Fap.PITCH_L_EYEBALL)


@dataclass(frozen=True)
class EyeLayer:
    """A frame's eye layer in image pixels: the sclera's triangles (m, 3, 2) and where in
    the photo they are drawn from; each iris's corners (e, 4, 2) (top-left, top-right,
    bottom-right, bottom-left) and where in the iris atlas (iris_atlas) they are drawn from;
    each iris's centre (e, 2) and its pupil vertex."""

    plates: np.ndarray
    plate_texels: np.ndarray
    irises: np.ndarray
    iris_texels: np.ndarray
    centres: np.ndarray
    pupils: tuple[int, ...]


def _disc(eye: photo_eyes.PhotoEye) -> float:
    """The radius of the disc drawn as the iris: all that was taken out behind it (so the
    eye at rest is the photo, pixel for pixel) and half a pixel more."""
    return photo_eyes.BEHIND * eye.radius + 0.5


def _patch(eye: photo_eyes.PhotoEye) -> tuple[int, int, int]:
    """(x0, y0, side): the photo's whole pixels holding the iris disc and its soft edge."""
    half = _disc(eye) + 1.5
    x0, y0 = (int(np.floor(c - half)) for c in eye.iris)
    return x0, y0, int(np.ceil(2 * half)) + 1


@functools.cache
def layered_eyes(face: Face) -> tuple[tuple[int, photo_eyes.PhotoEye], ...]:
    """(index in EYE_LOOPS, eye) of the face's eyes that have a layer."""
    return tuple((k, e) for k, e in enumerate(photo_eyes.of_face(face)) if e is not None)


@functools.cache
def hidden(face: Face) -> np.ndarray:
    """Which of the face's triangles lie inside an eye layer's opening: not drawn."""
    out = np.zeros(len(face.triangles), bool)
    for _, eye in layered_eyes(face):
        inside = set(eye.loop) | {eye.pupil}
        out |= np.array([set(t) <= inside for t in face.triangles.tolist()])
    return out


@functools.cache
def iris_atlas(face: Face) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """The photo's irises side by side as RGBA (alpha: the disc, its edge a pixel soft), and
    each one's corners in it (atlas pixels). The disc carries a rim of the white around
    the iris, taken out of the photo with it."""
    photo = np.asarray(load_photo(face.photo))
    h, w = photo.shape[:2]
    patches, boxes, at = [], [], 0
    for _, eye in layered_eyes(face):
        x0, y0, side = _patch(eye)
        ys, xs = np.mgrid[y0:y0 + side, x0:x0 + side]
        rgb = photo[np.clip(ys, 0, h - 1), np.clip(xs, 0, w - 1)].astype(float)
        d = np.hypot(xs + 0.5 - eye.iris[0], ys + 0.5 - eye.iris[1])
        patches.append(np.dstack([rgb, np.clip(_disc(eye) + 1.0 - d, 0.0, 1.0) * 255]))
        boxes.append(np.array([[at, 0], [at + side, 0], [at + side, side], [at, side]], float))
        at += side + 1
    if not patches:
        return np.zeros((1, 1, 4), np.uint8), ()
    atlas = np.zeros((max(p.shape[0] for p in patches), at, 4))
    for p, box in zip(patches, boxes):
        x = int(box[0, 0])
        atlas[:p.shape[0], x:x + p.shape[1]] = p
    return np.rint(atlas).astype(np.uint8), tuple(boxes)


def _fan(polygon: np.ndarray, scale: float) -> np.ndarray:
    c = polygon.mean(0)
    ring = c + (polygon - c) * scale
    return np.array([[c, ring[i], ring[(i + 1) % len(ring)]] for i in range(len(ring))])


def eye_layer(face: Face, local: np.ndarray, faps: np.ndarray, move=None) -> EyeLayer:
    """The eye layer of a frame whose vertices, before the head's motion, are `local`;
    `move` carries points with the head."""
    plates, texels, irises, iris_texels, centres, pupils = [], [], [], [], [], []
    boxes = iris_atlas(face)[1]
    for (k, eye), box in zip(layered_eyes(face), boxes):
        rest = face.neutral[list(eye.loop)]
        plate = _fan(rest, PLATE)
        plates.append(plate)
        texels.append(_fan(face.texture[list(eye.loop)], PLATE))
        width = float(np.linalg.norm(rest[len(rest) // 2 + 1] - rest[0]))
        ball = EYEBALL * width
        q = eye.iris + ball * np.array([np.sin(faps[_YAW[k]] * 1e-5),
                                        np.sin(faps[_PITCH[k]] * 1e-5)])
        now = local[list(eye.loop)]
        lo, hi = now[:, 0].min() + 0.7 * eye.radius, now[:, 0].max() - 0.7 * eye.radius
        q[0] = np.clip(q[0], min(lo, hi), max(lo, hi))
        top, bottom = now[2, 1], now[-1, 1]
        gap = max(bottom - top, 0.0)
        q[1] = np.clip(q[1], top + 0.25 * gap, bottom - 0.25 * gap)
        x0, y0, side = _patch(eye)
        corners = np.array([[x0, y0], [x0 + side, y0], [x0 + side, y0 + side], [x0, y0 + side]],
                           float)
        irises.append(corners + (q - eye.iris))
        iris_texels.append(box)
        centres.append(q)
        pupils.append(eye.pupil)
    if not plates:
        empty = np.zeros((0, 3, 2))
        return EyeLayer(empty, empty, np.zeros((0, 4, 2)), np.zeros((0, 4, 2)),
                        np.zeros((0, 2)), ())
    layer = EyeLayer(np.concatenate(plates), np.concatenate(texels), np.array(irises),
                     np.array(iris_texels), np.array(centres), tuple(pupils))
    if move is None:
        return layer
    return EyeLayer(move(layer.plates), layer.plate_texels, move(layer.irises),
                    layer.iris_texels, move(layer.centres), layer.pupils)
