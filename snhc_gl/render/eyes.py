"""The eye layer, drawn beneath the face mesh's holes inside the lids (as the mouth layer is
beneath the lips'): each eye whose photo shows an opening (face/eyes.py) is its sclera (the
photo with the iris taken out, drawn over the opening and around it, fixed in the head) and
its own iris, turned by FAPs 23-26 (eyeball yaw and pitch). The lids, drawn over it by the
face mesh, cover all but the opening, so they still close over the eye when it blinks.

An eyeball of radius EYEBALL x the eye's width turns the iris by that radius x sin(angle);
the iris's centre is kept inside the opening (at least 0.7 of its radius from either corner,
and within the middle half of the lids' gap, or as near a corner or a lid as the photo has
it), so it never leaves it, and the eye at rest is the photo's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..core.fap import Fap
from ..face import eyes as photo_eyes
from ..face.derived import per_face
from ..face.lips import pixels_of
from ..face.model import Face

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


@per_face
def layered_eyes(face: Face) -> tuple[tuple[int, photo_eyes.PhotoEye], ...]:
    """(index in EYE_LOOPS, eye) of the face's eyes that have a layer."""
    return tuple((k, e) for k, e in enumerate(photo_eyes.of_face(face)) if e is not None)


@per_face
def hidden(face: Face) -> np.ndarray:
    """Which of the face's triangles lie inside an eye layer's opening: not drawn."""
    out = np.zeros(len(face.triangles), bool)
    for _, eye in layered_eyes(face):
        inside = set(eye.loop) | {eye.pupil}
        out |= np.array([set(t) <= inside for t in face.triangles.tolist()])
    return out


@per_face
def iris_atlas(face: Face) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """The photo's irises side by side as RGBA (alpha: the disc, its edge a pixel soft), and
    each one's corners in it (atlas pixels). The disc carries a rim of the white around
    the iris, taken out of the photo with it."""
    photo, _ = pixels_of(face)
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


@per_face
def _at_rest(face: Face) -> tuple[EyeLayer, tuple[tuple[int, photo_eyes.PhotoEye, float], ...]]:
    """The face's eye layer at rest, and each layered eye's (index in EYE_LOOPS, the eye,
    its eyeball's radius): what every frame's layer starts from."""
    plates, texels, irises, boxes, balls = [], [], [], iris_atlas(face)[1], []
    for k, eye in layered_eyes(face):
        rest = face.neutral[list(eye.loop)]
        plates.append(_fan(rest, PLATE))
        texels.append(_fan(face.texture[list(eye.loop)], PLATE))
        x0, y0, side = _patch(eye)
        irises.append(np.array([[x0, y0], [x0 + side, y0], [x0 + side, y0 + side],
                                [x0, y0 + side]], float))
        balls.append((k, eye, EYEBALL * float(np.linalg.norm(rest[len(rest) // 2 + 1] - rest[0]))))
    if not plates:
        empty = np.zeros((0, 3, 2))
        return EyeLayer(empty, empty, np.zeros((0, 4, 2)), np.zeros((0, 4, 2)),
                        np.zeros((0, 2)), ()), ()
    layer = EyeLayer(np.concatenate(plates), np.concatenate(texels), np.array(irises),
                     np.array(boxes), np.array([e.iris for _, e, _ in balls]),
                     tuple(e.pupil for _, e, _ in balls))
    return layer, tuple(balls)


def _iris_at(eye: photo_eyes.PhotoEye, k: int, ball: float, was: np.ndarray,
             local: np.ndarray, faps: np.ndarray) -> np.ndarray:
    """Where the iris's centre is, turned by the eyeball FAPs and kept inside the opening
    whose lids are at `local` (`was`: the opening's vertices at rest)."""
    q = eye.iris + ball * np.array([np.sin(faps[_YAW[k]] * 1e-5),
                                    np.sin(faps[_PITCH[k]] * 1e-5)])
    now = local[list(eye.loop)]
    # Inside the opening: 0.7 of its radius from either corner and within the middle half
    # of the lids' gap, or, where the photo has it nearer a corner or a lid (high under the
    # lid, say), as near as the photo has it: so the eye at rest is the photo's (moving
    # the iris would bare the white where it was taken out) and it never leaves the lids.
    corner = 0.7 * eye.radius
    lo = now[:, 0].min() + min(corner, eye.iris[0] - was[:, 0].min())
    hi = now[:, 0].max() - min(corner, was[:, 0].max() - eye.iris[0])
    q[0] = np.clip(q[0], min(lo, hi), max(lo, hi))
    place = (eye.iris[1] - was[2, 1]) / max(was[-1, 1] - was[2, 1], 1e-9)
    top, bottom = now[2, 1], now[-1, 1]
    gap = max(bottom - top, 0.0)
    q[1] = np.clip(q[1], top + min(0.25, place) * gap, bottom - min(0.25, 1 - place) * gap)
    return q


def eye_layer(face: Face, local: np.ndarray, faps: np.ndarray, move=None) -> EyeLayer:
    """The eye layer of a frame whose vertices, before the head's motion, are `local`;
    `move` carries points with the head."""
    rest, eyes = _at_rest(face)
    if not eyes:
        return rest
    centres = np.array([_iris_at(eye, k, ball, face.neutral[list(eye.loop)], local, faps)
                        for k, eye, ball in eyes])
    irises = rest.irises + (centres - rest.centres)[:, None, :]
    if move is None:
        return replace(rest, irises=irises, centres=centres)
    return replace(rest, plates=move(rest.plates), irises=move(irises), centres=move(centres))


SHUT = 0.5  # photo pixels: lids this close all along have met
OVERLAP = 0.6  # photo pixels: how far a shut upper lid is drawn past the lower lid's edge


def shut(face: Face, vertices: np.ndarray) -> np.ndarray:
    """The frame's vertices with each layered eye whose lids have met (the upper lid within
    SHUT of the lower all along) closed along its whole length: the upper lid's points a
    little past the lower lid's edge, so that neither a sliver of the eyeball beneath nor
    a crack where an upper-lid vertex meets a lower-lid edge (a T-junction) shows through
    a shut lid as white and iris-coloured dots. Only the drawn frame: the triangles inside
    an eye with a layer are not drawn, and the model's own points (face.deform) stay."""
    out = vertices
    for _, eye in layered_eyes(face):
        loop = list(eye.loop)
        half = len(loop) // 2 + 1  # the other corner's place in the loop (as _at_rest)
        upper, lower = loop[1:half], [loop[half], *loop[half + 1:], loop[0]]
        line = vertices[lower]
        order = np.argsort(line[:, 0])
        below = np.interp(vertices[upper, 0], line[order, 0], line[order, 1])
        if (below - vertices[upper, 1] < SHUT).all():
            if out is vertices:
                out = vertices.copy()
            out[upper, 1] = np.maximum(vertices[upper, 1], below + OVERLAP)
    return out
