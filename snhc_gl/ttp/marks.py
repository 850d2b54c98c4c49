"""Inline tags: `[joy 12]` (or `[joy]`, `[neutral]`) changes the expression, `[head STYLE]`
the head's motion (none, calm, lively) and `[gaze STYLE]` the eyes' (viewer, natural), each
from the next word on."""

from __future__ import annotations

from ..core import expression
from ..core.errors import SnhcError
from ..core.gestures import HEAD_STYLES
from ..core.tokens import Mark

#: What a [gaze ...] tag may switch to mid-text (--gaze none holds for a whole text).
GAZE_TAGS = ("viewer", "natural")


def mark_of(tag: str) -> Mark:
    """The Mark of a tag's inside; SnhcError naming what is wrong."""
    kind, _, value = tag.strip().partition(" ")
    value = value.strip().lower()
    if kind.lower() == "head":
        if value not in HEAD_STYLES:
            raise SnhcError(f"the tag [{tag}]: a head style is one of {', '.join(HEAD_STYLES)}")
        return Mark(head=value)
    if kind.lower() == "gaze":
        if value not in GAZE_TAGS:
            raise SnhcError(f"the tag [{tag}]: a gaze style is one of {', '.join(GAZE_TAGS)}")
        return Mark(gaze=value)
    return Mark(expression.parse(tag))
