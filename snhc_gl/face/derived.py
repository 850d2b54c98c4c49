"""What is worked out from a face once (its lips' colours, the matte, the eye layer at rest,
the mouth's interior...) and kept with that face, so that it goes when the face does: a
server or a batch worker loads a face for every clip, and a process-wide cache of these,
some of them the size of the photo, grew by each.

    @per_face
    def colours(face): ...          # made once a face, then read back
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")


def per_face(work: Callable[..., T]) -> Callable[..., T]:
    """`work(face)`, kept in the face itself (its __dict__) once made."""
    key = f"_derived:{work.__module__}.{work.__qualname__}"

    @functools.wraps(work)
    def kept(face) -> T:
        try:
            return face.__dict__[key]
        except KeyError:
            made = face.__dict__[key] = work(face)
            return made
    return kept
