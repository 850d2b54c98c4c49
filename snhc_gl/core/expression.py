"""FAP 2: the expressions, their intensity and how they change over time.

The expressions are data (expression_library.py: assets/expressions.json, MPEG-4's six and the
seed's added three, excited, tense, sarcastic, and a user's own), each a set of low-level FAPs
at intensity 15, numbered as FAP 2's expression_select (at most 16, 0 neutral). An intensity
i in 0-15 (the paper's 4 bits) scales it by i/15, so 0 is the neutral face exactly.
A change of expression never jumps: from one expression to another the two cross-fade over
RAMP (FAP 2's two-expression blend, both drawn), in whole intensity steps, so the traced
(select, intensity) pairs are exactly what drew the frame.
"""

from __future__ import annotations

import bisect

from dataclasses import dataclass

import numpy as np

from .errors import SnhcError
from .expression_library import current

MAX_INTENSITY = 15
RAMP = 0.4  # seconds for a whole change: the old one eases out, the new one in
DEFAULT_INTENSITY = 10  # a tag without a number, e.g. [joy]


@dataclass(frozen=True)
class Expression:
    select: int  # 0 neutral, 1 joy ... 6 surprise, 7 excited ... (FAP 2 expression_select)
    intensity: int  # 0-15

    @property
    def name(self) -> str:
        return names()[self.select]


NEUTRAL = Expression(0, 0)


def parse(text: str) -> Expression:
    """'joy:12', 'joy 12', 'joy' or 'neutral' -> Expression; SnhcError if unknown or out of range."""
    parts = text.replace(":", " ").split()
    if not parts or parts[0].lower() not in names() or len(parts) > 2:
        raise SnhcError(f"unknown expression {text!r}; use one of {', '.join(names())}, "
                        "optionally with an intensity 0-15 (joy:12)")
    select = names().index(parts[0].lower())
    if len(parts) == 1:
        return Expression(select, DEFAULT_INTENSITY if select else 0)
    try:
        intensity = int(parts[1])
    except ValueError:
        raise SnhcError(f"expression intensity {parts[1]!r} is not a whole number 0-15") \
            from None
    if not 0 <= intensity <= MAX_INTENSITY:
        raise SnhcError(f"expression intensity {intensity} is out of range; give 0-15")
    return Expression(select, intensity if select else 0)


def expression_faps() -> dict[int, np.ndarray]:
    """Expression number -> its low-level FAP vector at intensity 15 (0: none), in the
    library in force (expression_library.py)."""
    return current().vectors


def names() -> tuple[str, ...]:
    """The expressions' names by number in the library in force: built in, neutral, joy,
    sadness, anger, fear, disgust, surprise (MPEG-4's), excited, tense, sarcastic."""
    return current().names


def faps_of(expr: Expression) -> np.ndarray:
    return expression_faps()[expr.select] * (expr.intensity / MAX_INTENSITY)


@dataclass(frozen=True)
class Change:
    """A change of expression at `time` (s), eased over `ramp` seconds in all."""

    time: float
    expression: Expression
    ramp: float = RAMP


def at(t: float, start: Expression, changes: list[Change]) -> Expression:
    """The expression shown at time t (`changes` in time order): the stronger of the two
    `blend_at` draws."""
    return blend_at(t, start, changes)[0]


def blend_at(t: float, start: Expression,
             changes: list[Change]) -> tuple[Expression, Expression]:
    """The two expressions drawn at time t, as FAP 2's expression_select1/intensity1 and
    select2/intensity2 (the stronger first; the second NEUTRAL but during a cross-fade).

    A change at T to another expression cross-fades over [T - ramp/2, T + ramp/2]: the old
    one eases out as the new one eases in, the new one at intensity 1 at least from T (the
    tagged word's first frame) on. A change to neutral eases the old one out over
    [T, T + ramp/2]; from neutral, or of the same expression's intensity, the new level
    ramps straight from the old one over [T, T + ramp/2]."""
    # Every change at or before t is passed, and the first after it ends the walk; only the
    # last change passed draws, so the walk starts there (bisected: a stream may hold
    # thousands of changes, and this runs every frame).
    first = max(bisect.bisect_right(changes, t, key=lambda c: c.time) - 1, 0)
    prev = changes[first - 1].expression if first else start
    shown = (prev, NEUTRAL)
    for change in changes[first:]:
        when, new, half = change.time, change.expression, change.ramp / 2
        cross = prev.intensity and new.intensity and prev.select != new.select and half > 0
        if t < (when - half if cross else when):
            return shown
        if cross and t < when + half:
            a = (t - (when - half)) / (2 * half)
            old = _level(prev.select, round(prev.intensity * (1 - a)))
            rising = _level(new.select, max(1 if t >= when else 0, round(new.intensity * a)))
            return (rising, old) if rising.intensity >= old.intensity else (old, rising)
        a = min((t - when) / half, 1.0) if half > 0 else 1.0
        if new.intensity == 0:  # to neutral: the old one eases out
            shown = (_level(prev.select, round(prev.intensity * (1 - a))), NEUTRAL)
        elif not cross:
            base = prev.intensity if prev.select == new.select else 0
            shown = (Expression(new.select, max(1, round(base + (new.intensity - base) * a))),
                     NEUTRAL)
        else:
            shown = (new, NEUTRAL)
        prev = new
    return shown


def _level(select: int, intensity: int) -> Expression:
    return Expression(select, intensity) if intensity else NEUTRAL
