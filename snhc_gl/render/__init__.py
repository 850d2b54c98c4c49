"""Renderers: one small interface, `render_frame(geometry) -> image`.

    renderer = RENDERERS["gl"](face, face.size)   # render.registry
    image = renderer.render_frame(FrameGeometry.of(face, frame.faps))   # RGBA pixels

The pipeline builds a `FrameGeometry` per frame (the 85 face vertices, the opening's curve
between the inner-lip ones (`lip_curve.py`) and the mouth interior quads, in photo
pixels) and hands it to whichever renderer it was given.
`mouth.py` is the mouth interior layer drawn beneath the lips, `sprites.py` a drawn
character's mouth over them; `texels.py` samples textures for the CPU renderers as the GPU
does; `registry.py` lists the renderers and makes every renderer a caller gets.

May import: core, face.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..core.fap import EYELID_FAPS
from .eyes import EyeLayer, eye_layer, shut
from .lip_curve import extras
from .mouth import MouthQuads, mouth_quads
from .sprites import SpriteMesh, sprite_mesh, without_mouth


LIDS = [lid for pair in EYELID_FAPS for lid in pair]


@dataclass(frozen=True)
class FrameGeometry:
    vertices: np.ndarray  # (85, 2) photo pixels
    mouth: MouthQuads
    scene: np.ndarray  # (n, 2) photo pixels: the scene layer's vertices (face/scene.py)
    eyes: EyeLayer
    sprite: SpriteMesh | None = None  # a drawn character's mouth, drawn over the face
    lips: np.ndarray | None = None  # (lip_curve.EXTRA, 2): the opening's curve between them

    @classmethod
    def of(cls, face, faps: np.ndarray, shape: str = "X") -> FrameGeometry:
        """The geometry a frame's FAPs give the face: its vertices (each pupil's at the
        centre of its iris, where an eye has a layer), its mouth and eye layers (made in the
        head's own frame, then carried with the head) and the scene layer; for a character
        with drawn mouths, `shape`'s drawing, and the picture without the mouth's FAPs; on
        a drawing, lids that open no wider than drawn."""
        sprite = None
        if face.drawn:  # a drawing shows nothing beyond its lids: they open no wider
            faps = faps.copy()
            faps[LIDS] = np.maximum(faps[LIDS], 0)
        if face.mouths is not None:
            sprite, faps = sprite_mesh(face, faps, shape), without_mouth(faps)
        local = face.deform(faps, head=False)
        mouth = mouth_quads(face, local, faps)
        motion = face.head_pose(faps)
        if motion is None:
            vertices, scene, move = local.copy(), face.scene.vertices, None
        else:
            vertices, scene = motion.apply(local, face.depth), face.scene_at(motion)
            mouth, move = mouth.moved(motion.apply), motion.apply
            sprite = sprite and sprite.moved(motion.apply)
        eyes = eye_layer(face, local, faps, move)
        vertices[list(eyes.pupils)] = eyes.centres
        vertices = shut(face, vertices)
        return cls(vertices, mouth, scene, eyes, sprite, extras(face, vertices))


@dataclass(frozen=True)
class Placement:
    """Where the photo lands in the output: out = photo * scale + offset (letterboxed so
    the face keeps its aspect ratio)."""

    out_size: tuple[int, int]
    scale: float
    offset: tuple[float, float]

    @classmethod
    def fit(cls, photo_size: tuple[int, int], out_size: tuple[int, int]) -> Placement:
        pw, ph = photo_size
        ow, oh = out_size
        s = min(ow / pw, oh / ph)
        return cls(out_size, s, ((ow - pw * s) / 2, (oh - ph * s) / 2))

    def apply(self, points: np.ndarray) -> np.ndarray:
        return points * self.scale + np.asarray(self.offset)


class Renderer(Protocol):
    placement: Placement

    def render_frame(self, geometry: FrameGeometry) -> np.ndarray:
        """(h, w, 4) uint8 RGBA, alpha 255; the array may be reused by the next call."""

    def submit(self, geometry: FrameGeometry) -> None:
        """render_frame in two halves: start drawing a frame (the GL renderer draws while
        its caller makes the next frame's geometry) ..."""

    def collect(self) -> np.ndarray:
        """... and the picture submit() started, as render_frame returns it."""

    def close(self) -> None: ...

