"""Renderers: one small interface, `render_frame(geometry) -> image`.

The pipeline builds a `FrameGeometry` per frame (the 85 face vertices and the mouth
interior quads, in photo pixels) and hands it to whichever renderer it was given.
`mouth.py` is the mouth interior layer drawn beneath the lips; `registry.py` lists the
renderers and makes every renderer a caller gets.

May import: core, face.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .mouth import MouthQuads, mouth_quads


@dataclass(frozen=True)
class FrameGeometry:
    vertices: np.ndarray  # (85, 2) photo pixels
    mouth: MouthQuads

    @classmethod
    def of(cls, face, faps: np.ndarray) -> FrameGeometry:
        """The geometry a frame's FAPs give the face: its vertices and mouth layer."""
        vertices = face.deform(faps)
        return cls(vertices, mouth_quads(face, vertices, faps))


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

    def close(self) -> None: ...

