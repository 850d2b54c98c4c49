"""The head's and the eyes' gestures planned on the phoneme timeline, as blinks are:
seeded, deterministic functions of the timeline, the seed and a style, so that a receiver
of the parameter stream plans exactly what the sender did from the style alone.

* nods on stressed syllables (a vowel with primary stress; where the timeline has no stress
  marks, as a recording's, the loudest 40% of its vowels by RMS, or without audio the
  longest 40%), at most one per `gap`, and always on the first such syllable of a phrase; a
  small turn and tilt at each phrase end (a pause of PHRASE_PAUSE or more);
* saccades (gaze "natural"): held 0.3-4 s; while speaking the eyes are on the viewer 3 times
  in 4, between phrases away half the time; away is 4-12 degrees to a side and -2..6
  degrees down; a shift of more than 8 degrees turns the head a fifth of the way with it;
* the sway: its amplitude, drawn at the performance's seed (animation/head.py draws it).

An utterance ends as it begins, so that a text spoken in parts shows no seam: every gesture
is over by its end (`within`), the eyes are back on the viewer LAST_LOOK before it, and the
sway fades in and out at its edges (head.py).

Angles are in tenths of a degree and times on the millisecond grid, as the stream carries
them.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, replace

import numpy as np

from .performance import Nod, Saccade, Sway, Timed, on_ms_grid
from .phonetics import SILENCE, is_vowel

PHRASE_PAUSE = 0.25  # a pause at least this long ends a phrase
MIN_NOD = 0.2  # s: a gesture cut by the utterance's end to less than this is dropped
LAST_LOOK = 0.6  # s before the end: the eyes are back on the viewer by then


@dataclass(frozen=True)
class HeadStyle:
    sway: float  # degrees
    nod: tuple[float, float]  # pitch of a nod, degrees
    turn: tuple[float, float]  # yaw of a phrase-end turn, degrees
    tilt: tuple[float, float]  # roll of a phrase-end turn, degrees
    gap: float  # seconds between nods at least
    chance: float  # of a nod on a candidate syllable


HEAD_STYLES: dict[str, HeadStyle | None] = {
    "none": None,
    "calm": HeadStyle(sway=0.8, nod=(1.2, 2.2), turn=(0.6, 1.4), tilt=(0.4, 1.0), gap=1.6,
                      chance=0.55),
    "lively": HeadStyle(sway=1.5, nod=(2.0, 3.5), turn=(1.2, 2.5), tilt=(0.8, 1.8), gap=0.9,
                        chance=0.85),
}
GAZE_STYLES = ("none", "viewer", "natural")


def carries_loudness(symbol: str) -> bool:
    """Whether a timeline segment has a loudness of its own: a vowel (the jaw's syllable)."""
    return symbol != SILENCE and is_vowel(symbol)


def speech_pauses(timeline: tuple[Timed, ...]) -> list[tuple[float, float]]:
    return [(s.start, s.end) for s in timeline
            if s.symbol == SILENCE and s.end - s.start >= PHRASE_PAUSE]


def _prominence(samples: np.ndarray | None, rate: int, seg: Timed) -> float:
    """How loud a vowel is (its RMS), or without audio how long."""
    if samples is None or not len(samples):
        return seg.end - seg.start
    a, b = int(seg.start * rate), max(int(seg.end * rate), int(seg.start * rate) + 1)
    part = samples[a:b].astype(np.float64)
    return float(np.sqrt(np.mean(part * part))) if len(part) else 0.0


def _styles(start: str, changes, which: int):
    """The style (of the head, which=1, or the eyes, which=2) at any time t: `start`, then
    each change (time, head or None, gaze or None) that names one."""
    times = [c[0] for c in changes if c[which] is not None]
    values = [start] + [c[which] for c in changes if c[which] is not None]
    return lambda t: values[bisect.bisect_right(times, t)]


def loudness_of(timeline: tuple[Timed, ...], samples: np.ndarray, rate: int) -> tuple[int, ...]:
    """Each segment's loudness in whole dB from the median vowel's (its RMS); 0 for a
    consonant or a pause (the jaw follows the syllables, which the vowels carry)."""
    vowel = [carries_loudness(s.symbol) for s in timeline]
    rms = np.array([_prominence(samples, rate, s) if v else 0.0 for s, v in zip(timeline, vowel)])
    if not any(vowel) or samples is None or not len(samples):
        return tuple(0 for _ in timeline)
    ref = max(float(np.median(rms[np.array(vowel)])), 1e-9)
    return tuple(int(np.clip(round(20 * np.log10(max(r, 1e-9) / ref)), -40, 40)) if v else 0
                 for r, v in zip(rms, vowel))


def plan_nods(seed: int, timeline: tuple[Timed, ...], style_at,
              samples: np.ndarray | None = None, rate: int = 22050) -> list[Nod]:
    """Nods on stressed syllables and a turn at each phrase end (see the module), in the
    head style `style_at(t)` names; `samples` (a recording's audio) tells the loud ones
    where the timeline has no stress marks."""
    if not timeline:
        return []
    rng = np.random.default_rng([seed, 3])
    vowels = [s for s in timeline if s.symbol != SILENCE and is_vowel(s.symbol)]
    marked = any(s.stress is not None for s in vowels)
    candidates = [s for s in vowels if not marked or s.stress == 1]
    if candidates and not marked:
        loud = np.array([_prominence(samples, rate, s) for s in candidates])
        candidates = [s for s, v in zip(candidates, loud) if v >= np.quantile(loud, 0.6)]
    pauses = speech_pauses(timeline)
    phrase_starts = [0.0] + [end for _, end in pauses]
    out: list[Nod] = []
    nodded: set[int] = set()  # phrases with a nod
    last = -math.inf
    for seg in candidates:
        style = HEAD_STYLES[style_at(seg.start)]
        if style is None:
            continue
        phrase = bisect.bisect_right(phrase_starts, seg.start) - 1
        if seg.start - last < style.gap:
            continue
        if phrase in nodded and rng.uniform() >= style.chance:
            continue
        pitch = float(rng.uniform(*style.nod))
        out.append(Nod(on_ms_grid(max(0.0, seg.start - 0.12)),
                       on_ms_grid(float(rng.uniform(0.35, 0.55))), round(pitch, 1),
                       round(float(rng.uniform(-0.3, 0.3)) * pitch, 1),
                       round(float(rng.uniform(-0.3, 0.3)) * pitch, 1)))
        nodded.add(phrase)
        last = seg.start
    for start, _ in pauses:
        style = HEAD_STYLES[style_at(start)]
        if start < 0.3 or style is None:  # a leading silence ends no phrase
            continue
        side = 1 if rng.uniform() < 0.5 else -1
        out.append(Nod(on_ms_grid(start - 0.3), on_ms_grid(float(rng.uniform(0.8, 1.4))),
                       round(float(rng.uniform(-0.5, 0.5)), 1),
                       round(side * float(rng.uniform(*style.turn)), 1),
                       round(side * float(rng.uniform(*style.tilt)), 1)))
    return out  # (plan sorts them with the rest)


def plan_saccades(seed: int, timeline: tuple[Timed, ...], duration: float, gaze_at,
                  seamless: bool = True) -> tuple[list[Saccade], list[Nod]]:
    """The saccades while the gaze `gaze_at(t)` is "natural" (back to the viewer, and none,
    while it is not), and the small head turns that follow the large ones."""
    if duration <= 0:
        return [], []
    rng = np.random.default_rng([seed, 4])
    pauses = speech_pauses(timeline)

    def in_pause(t: float) -> bool:
        return any(a - 0.2 <= t <= b for a, b in pauses)

    out: list[Saccade] = []
    follow: list[Nod] = []
    yaw = pitch = 0.0
    t = float(rng.uniform(0.4, 1.5))
    while t < duration - (LAST_LOOK if seamless else 0.2):
        if gaze_at(t) != "natural":  # on the viewer until a tag says otherwise
            if yaw or pitch:
                out.append(Saccade(on_ms_grid(t), 0.0, 0.0))
                yaw = pitch = 0.0
            t += 0.5
            continue
        away = rng.uniform() < (0.5 if in_pause(t) else 0.25)
        if away:
            side = 1 if rng.uniform() < 0.5 else -1
            to = (side * float(rng.uniform(4, 12)), float(rng.uniform(-2, 6)))
            hold = float(rng.uniform(0.3, 1.5))
        else:  # on the viewer, a little off the last fixation
            to = (float(rng.uniform(-0.8, 0.8)), float(rng.uniform(-0.5, 0.5)))
            hold = float(rng.uniform(0.8, 4.0))
        to = (round(to[0], 1), round(to[1], 1))
        shift = math.hypot(to[0] - yaw, to[1] - pitch)
        if shift >= 0.5:
            out.append(Saccade(on_ms_grid(t), *to))
            if shift > 8:
                follow.append(Nod(on_ms_grid(t), on_ms_grid(float(rng.uniform(1.0, 1.6))),
                                  round(0.2 * (to[1] - pitch), 1), round(0.2 * (to[0] - yaw), 1),
                                  0.0))
            yaw, pitch = to
        t += min(max(hold, 0.3), 4.0)
    if seamless and (yaw or pitch):  # it ends looking at the viewer, as the next begins
        last = out[-1].time if out else 0.0
        back = on_ms_grid(max(last + 0.3, duration - LAST_LOOK))
        if back < duration:
            out.append(Saccade(back, 0.0, 0.0))
    return out, follow


def plan(seed: int, timeline: tuple[Timed, ...], duration: float, head: str, gaze: str,
         samples: np.ndarray | None = None, rate: int = 22050, changes: tuple = (),
         seamless: bool = True) -> tuple[tuple[Nod, ...], tuple[Saccade, ...], Sway | None]:
    """The head's gestures, the saccades and the sway of an utterance whose head and gaze
    styles start as `head` and `gaze` and change at each of `changes` ((time, head or None,
    gaze or None): inline tags). The sway keeps the starting style's amplitude."""
    head_at, gaze_at = _styles(head, changes, 1), _styles(gaze, changes, 2)
    nods = plan_nods(seed, timeline, head_at, samples, rate)
    saccades, follow = plan_saccades(seed, timeline, duration, gaze_at, seamless) \
        if gaze != "none" else ([], [])
    follow = [n for n in follow if HEAD_STYLES[head_at(n.start)] is not None]
    style = HEAD_STYLES[head]
    sway = Sway(style.sway, seed) if style is not None else None
    nods = within(nods + follow, duration) if seamless else nods + follow
    return tuple(sorted(nods, key=lambda n: n.start)), tuple(saccades), sway


def within(nods: list[Nod], duration: float) -> list[Nod]:
    """The gestures, each over by the utterance's end (one that would run past it is made
    shorter, or dropped if under MIN_NOD): a text spoken in parts keeps no head turned
    where one part ends and the next begins."""
    out = []
    for n in nods:
        if n.start + n.length > duration:
            if duration - n.start < MIN_NOD:
                continue
            n = replace(n, length=on_ms_grid(duration - n.start - 0.001))
        out.append(n)
    return out
