"""Drawn mouths: the Preston Blair / Rhubarb shape (A-H, X) a drawn character shows at any
instant, from the paper's 18 visemes by one many-to-one table (core/phonetics
PAPER_TO_RHUBARB), timed with Rhubarb Lip Sync's habits:

* a pause shorter than SHORT_PAUSE keeps the shape before it (the mouth does not snap shut
  between two words said together);
* no shape is held less than MIN_SHAPE (Rhubarb's 7 cs: "too short, and we get
  flickering"): a short one takes the time it needs from the one after and then the one
  before, as far as they stay MIN_SHAPE long; where they cannot spare it, the one before
  holds on through it; a closure (A) is never dropped (/p b m/ must be seen shut): it
  takes its time from the one after;
* the mouth pops open and closes slowly: going from a shape to one two or more steps more
  closed (OPENNESS), the last TWEEN of the open shape is the in-between one (D, then C;
  C, E or H, then B); opening is never eased.

A shape switches on the first frame drawn at or after its start. The Rhubarb exports
(outputs/exporters.py) write the same track.
"""

from __future__ import annotations

import bisect
import functools
from collections.abc import Iterable
from dataclasses import dataclass

from ..core.phonetics import (PAPER_TO_RHUBARB, SILENCE, split_diphthong,
                              viseme_of)

#: How open each shape is, 0 (shut) to 3 (wide): the closing in-betweens follow it.
OPENNESS = {"X": 0, "A": 0, "B": 1, "F": 1, "G": 1, "C": 2, "E": 2, "H": 2, "D": 3}
IN_BETWEEN = {3: "C", 2: "B"}  # the shape a closing mouth passes, by the openness it leaves
MIN_SHAPE = 0.07
SHORT_PAUSE = 0.12
TWEEN = 0.06


def shape_of_viseme(viseme: int) -> str:
    return PAPER_TO_RHUBARB[int(viseme)]


def runs(phonemes: Iterable[tuple[str, float, float]]) -> list[tuple[float, float, str]]:
    """(start, end, shape) of each (phoneme, start, end) as the table gives it (a
    diphthong's two parts each), consecutive equal shapes merged: the track untimed."""
    out: list[tuple[float, float, str]] = []
    for sym, start, end in phonemes:
        parts = [(SILENCE, start, end)] if sym == SILENCE else \
            split_diphthong(sym, start, end)
        for part, s, e in parts:
            shape = shape_of_viseme(viseme_of(part))
            if out and out[-1][2] == shape:
                out[-1] = (out[-1][0], e, shape)
            elif e > s:
                out.append((s, e, shape))
    return out


def _merged(items: list[list]) -> list[list]:
    out: list[list] = []
    for item in items:
        if out and out[-1][2] == item[2]:
            out[-1][1] = item[1]
        elif item[1] > item[0] + 1e-9:
            out.append(item)
    return out


def _held_pauses(items: list[list]) -> list[list]:
    for i in range(1, len(items) - 1):
        s, e, shape = items[i]
        if shape == "X" and e - s < SHORT_PAUSE:
            items[i][2] = items[i - 1][2]
    return _merged(items)


def _no_flicker(items: list[list]) -> list[list]:
    i = 0
    while i < len(items) - 1:
        s, e, shape = items[i]
        need = MIN_SHAPE - (e - s)
        if need <= 1e-9:
            i += 1
            continue
        nxt, prev = items[i + 1], items[i - 1] if i else None
        spare_next = max(0.0, nxt[1] - nxt[0] - MIN_SHAPE)
        spare_prev = max(0.0, prev[1] - prev[0] - MIN_SHAPE) if prev else 0.0
        if shape == "A" or prev is None or spare_next + spare_prev >= need - 1e-9:
            later = need if shape == "A" or prev is None else min(need, spare_next)
            items[i][1] = nxt[0] = min(e + later, nxt[1])  # from the next first
            if prev is not None:  # the rest from the one before
                items[i][0] = prev[1] = s - (need - later)
            if nxt[1] - nxt[0] < 1e-9:  # all of it taken: the next one after is asked
                del items[i + 1]
            elif items[i][1] - items[i][0] >= MIN_SHAPE - 1e-9:
                i += 1
        else:  # too short to keep: the one before holds on through it
            prev[1] = e
            del items[i]
            i -= 1
        items[:] = _merged(items)
    return items


def _eased(items: list[list]) -> list[list]:
    out: list[list] = []
    for i, (s, e, shape) in enumerate(items):
        nxt = items[i + 1][2] if i + 1 < len(items) else "X"
        step = OPENNESS[shape]
        between = IN_BETWEEN.get(step)
        if between and step - OPENNESS[nxt] >= 2 and between != nxt and \
                e - s - TWEEN >= MIN_SHAPE:
            out += [[s, e - TWEEN, shape], [e - TWEEN, e, between]]
        else:
            out.append([s, e, shape])
    return out


@dataclass(frozen=True)
class ShapeTrack:
    """The shape at any instant: (start, shape) switches in time order, X before the
    first."""

    switches: tuple[tuple[float, str], ...]

    @classmethod
    def of(cls, phonemes: Iterable[tuple[str, float, float]]) -> ShapeTrack:
        """The track of (phoneme, start, end)s (a performance's timeline, a cue list's)."""
        items = [list(r) for r in runs(phonemes)]
        items = _eased(_no_flicker(_held_pauses(items)))
        return cls(tuple((round(s, 6), shape) for s, _, shape in items))

    def spans(self, end: float) -> list[tuple[float, float, str]]:
        """(start, end, shape) of each switch, the last one's lasting until `end`."""
        ends = [s for s, _ in self.switches[1:]] + [max(end, self.switches[-1][0])]
        return [(s, e, shape) for (s, shape), e in zip(self.switches, ends)]

    @functools.cached_property
    def _starts(self) -> list[float]:
        return [s for s, _ in self.switches]

    def at(self, t: float) -> str:
        i = bisect.bisect_right(self._starts, t + 1e-9) - 1
        return self.switches[i][1] if i >= 0 else "X"
