"""The one registry of renderers, by name, and the composer that draws the head into a
scene."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..core.errors import SnhcError
from ..face.matte import matte_of
from ..face.scene import ring_of
from . import Placement, Renderer
from .framing import framing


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


def composer(face, scene: np.ndarray, place, light_match: bool = True) -> Renderer:
    """A GL renderer that draws the person (face/matte.py; where there is no matte, the
    head) into `scene`, placed by a preset's name or the user's (x, y, scale) (framing.py;
    None: centre): the photo scaled by the scale, the head's centre (the outer ring's
    centroid) at x, y."""
    from .gl import GlRenderer
    h, w = scene.shape[:2]
    ring = ring_of(face)
    centre = ring.mean(axis=0)
    x, y, scale = framing(face, (w, h), "centre" if place is None else place)
    placement = Placement((w, h), scale, (x - centre[0] * scale, y - centre[1] * scale))
    lo, hi = placement.apply(ring).min(axis=0), placement.apply(ring).max(axis=0)
    if not (lo[0] < w and lo[1] < h and hi[0] > 0 and hi[1] > 0):
        raise SnhcError(f"the head placed at {x:g},{y:g} (scale {scale:g}) is wholly outside "
                        f"the {w}x{h} scene; give X,Y inside it")
    return GlRenderer(face, (w, h), scene=scene, placement=placement, matte=matte_of(face),
                      light_match=light_match)


def matted(face, size: tuple[int, int]) -> Renderer:
    """A GL renderer that draws the person alone, placed as in the photo, onto nothing: the
    scene is transparent, so each frame's alpha is the person's matte (face/matte.py; where
    there is none, the head's, fading out toward the outer ring) and its colours are
    premultiplied by it."""
    from .gl import GlRenderer
    w, h = size
    return GlRenderer(face, size, scene=np.zeros((h, w, 4), np.uint8), matte=matte_of(face),
                      light_match=False)  # (nothing to be lit like)
