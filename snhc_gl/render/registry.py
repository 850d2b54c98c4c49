"""The one registry of renderers, by name, and the composer that draws the head into a
scene."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..core.errors import SnhcError
from ..face.matte import matte_of
from . import Placement, Renderer


def _gl(face, size: tuple[int, int]) -> Renderer:
    from .gl import GlRenderer
    return GlRenderer(face, size)


def _cpu(mapping: str):
    def make(face, size: tuple[int, int]) -> Renderer:
        from .cpu import CpuRenderer
        return CpuRenderer(face, size, mapping)
    return make


def in_context(face, size: tuple[int, int], ctx) -> Renderer:
    """The GL renderer drawing into an existing moderngl context (a preview window's)."""
    from .gl import GlRenderer
    return GlRenderer(face, size, ctx=ctx)


#: The one registry of renderers: gl, moderngl (the default); cpu, the paper's forward
#: mapping + NSAT; cpu-inverse, inverse mapping with bilinear sampling.
RENDERERS: dict[str, Callable] = {"gl": _gl, "cpu": _cpu("forward"),
                                  "cpu-inverse": _cpu("inverse")}


def composer(face, scene: np.ndarray, place: tuple[float, float, float] | None) -> Renderer:
    """A GL renderer that draws the person (face/matte.py; where there is no matte, the
    head) into `scene`: the photo scaled by SCALE with the head's centre (the outer ring's
    centroid) at X, Y (default: centred, fitting the scene)."""
    from .gl import GlRenderer
    h, w = scene.shape[:2]
    ring = np.array([face.point(n) for n in face.names if n.startswith("ring.")])
    centre = ring.mean(axis=0)
    if place is None:
        extent = ring.max(axis=0) - ring.min(axis=0)
        scale = 0.8 * min(w / extent[0], h / extent[1])
        x, y = w / 2, h / 2
    else:
        x, y, scale = place
    placement = Placement((w, h), scale, (x - centre[0] * scale, y - centre[1] * scale))
    lo, hi = placement.apply(ring).min(axis=0), placement.apply(ring).max(axis=0)
    if not (lo[0] < w and lo[1] < h and hi[0] > 0 and hi[1] > 0):
        raise SnhcError(f"the head placed at {x:g},{y:g} (scale {scale:g}) is wholly outside "
                        f"the {w}x{h} scene; give X,Y inside it")
    return GlRenderer(face, (w, h), scene=scene, placement=placement, matte=matte_of(face))


def matted(face, size: tuple[int, int]) -> Renderer:
    """A GL renderer that draws the person alone, placed as in the photo, onto nothing: the
    scene is transparent, so each frame's alpha is the person's matte (face/matte.py; where
    there is none, the head's, fading out toward the outer ring) and its colours are
    premultiplied by it."""
    from .gl import GlRenderer
    w, h = size
    return GlRenderer(face, size, scene=np.zeros((h, w, 4), np.uint8), matte=matte_of(face))
