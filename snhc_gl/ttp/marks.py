"""Inline tags: `[joy 12]` (or `[joy]`, `[neutral]`) changes the expression, `[head STYLE]`
the head's motion (none, calm, lively) and `[gaze STYLE]` the eyes' (viewer, natural), each
from the next word on. An SSML `<mark name="..."/>` is one of these when its name is (`joy:10`,
`head:lively`), else a mark that only names a moment (speech marks, the trace)."""

from __future__ import annotations

from ..core import expression
from ..core.errors import SnhcError
from ..core.gestures import HEAD_STYLES
from ..core.tokens import Mark

#: What a [gaze ...] tag may switch to mid-text (--gaze none holds for a whole text).
GAZE_TAGS = ("viewer", "natural")


def mark_of(tag: str) -> Mark:
    """The Mark of a tag's inside; SnhcError naming what is wrong."""
    name = tag.strip()
    kind, _, value = name.replace(":", " ", 1).partition(" ")
    value = value.strip().lower()
    if kind.lower() == "head":
        if value not in HEAD_STYLES:
            raise SnhcError(f"the tag [{tag}]: a head style is one of {', '.join(HEAD_STYLES)}")
        return Mark(head=value, name=name)
    if kind.lower() == "gaze":
        if value not in GAZE_TAGS:
            raise SnhcError(f"the tag [{tag}]: a gaze style is one of {', '.join(GAZE_TAGS)}")
        return Mark(gaze=value, name=name)
    return Mark(expression.parse(tag), name=name)


def named(name: str) -> Mark:
    """The Mark of an SSML mark's name: a tag's when its first word names an expression,
    `head` or `gaze` (SnhcError if the rest is wrong), else a mark with only the name."""
    first = name.replace(":", " ").split()[:1]
    if first and first[0].lower() in expression.names() + ("head", "gaze"):
        return mark_of(name)
    return Mark(name=name.strip())
