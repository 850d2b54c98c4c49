"""What keeps a speaker alive between the visemes: random blinks and brow raises.

Both are seeded (numpy's PCG64 from `seed`), so the same text and seed give the same
frames. Blinks come every 2-6 s (uniform), each lasting 100-300 ms: the upper lids close
quickly down onto the lower lids, stay shut for at least one frame, and open more slowly.
Brow raises mark stressed words (visual prosody): some primary-stressed content words lift
the brows a little around their stressed vowel, and every emphasised word (SSML emphasis) and
a question's last word around its vowels.
"""

from __future__ import annotations

import bisect

import numpy as np

from ..core.fap import EYELID_FAPS, EYE_CLOSED, Fap
from ..core.performance import Blink, BrowRaise, Timed, on_ms_grid
from ..core.phonetics import is_vowel
from . import sampling

BLINK_GAP = (2.0, 6.0)  # seconds between blink starts
BLINK_LENGTH = (0.10, 0.30)  # seconds
FIRST_BLINK = (0.4, 2.5)  # the first one comes sooner than a full gap
CLOSING, OPENING = 0.35, 0.5  # shares of a blink spent closing and opening; the rest shut

BROW_CHANCE = 0.4  # of a primary-stressed content word
BROW_GAP = 1.2  # seconds at least between brow raises
BROW_FAPS = {Fap.RAISE_L_I_EYEBROW: 55, Fap.RAISE_R_I_EYEBROW: 55,  # ENS, a gentle lift
             Fap.RAISE_L_M_EYEBROW: 70, Fap.RAISE_R_M_EYEBROW: 70,
             Fap.RAISE_L_O_EYEBROW: 50, Fap.RAISE_R_O_EYEBROW: 50}
BROW_RISE, BROW_FALL = 0.12, 0.3  # seconds before the vowel / after it


def closure(blink: Blink, t: float, fps: float | None = None) -> float:
    """0 open .. 1 shut at time t. Sampled at `fps`, the shut plateau lasts at least one
    frame period, so a frame always shows the eye closed."""
    shut = max(blink.length * (1 - CLOSING - OPENING), sampling.whole_frame(fps) if fps else 0.0)
    close = blink.length * CLOSING
    open_ = blink.length * OPENING
    u = t - blink.start
    if u < 0 or u > close + shut + open_:
        return 0.0
    if u < close:
        return _ease(u / close)
    if u <= close + shut:
        return 1.0
    return _ease(1 - (u - close - shut) / open_)


def _ease(x: float) -> float:
    return x * x * (3 - 2 * x)  # smoothstep


def blinks(seed: int, duration: float) -> list[Blink]:
    rng = np.random.default_rng([seed, 1])
    out = []
    t = float(rng.uniform(*FIRST_BLINK))
    while t < duration:  # on whole milliseconds, as the parameter stream carries them
        length = round(float(rng.uniform(*BLINK_LENGTH)), 3)
        if t + length > duration:  # none cut by the end (the next part's eyes are open)
            break
        out.append(Blink(round(t, 3), length))
        t += float(rng.uniform(*BLINK_GAP))
    return out


def closure_at(blinks: list[Blink] | tuple[Blink, ...], t: float, fps: float | None = None
               ) -> float:
    """How shut the eyes are at time t under a schedule from `blinks()` (sorted, never
    overlapping): only the last blink begun by t can be under way."""
    i = bisect.bisect_right([b.start for b in blinks], t) - 1 if blinks else -1
    return closure(blinks[i], t, fps) if i >= 0 else 0.0


def blink_faps(closure: float, faps: np.ndarray) -> np.ndarray:
    """FAP additions that close the upper lids the `closure` fraction of the way from where
    `faps` (the rest of the frame) puts them down to the lower lids."""
    add = np.zeros_like(faps)
    if closure > 0:
        for upper, lower in EYELID_FAPS:
            add[upper] = closure * (EYE_CLOSED - faps[upper] - faps[lower])
    return add


def brow_level(raise_: BrowRaise, t: float) -> float:
    """0 .. 1: how far a brow raise lifts the brows at time t."""
    if t < raise_.start - BROW_RISE or t > raise_.end + BROW_FALL:
        return 0.0
    if t < raise_.start:
        return _ease((t - raise_.start + BROW_RISE) / BROW_RISE)
    if t <= raise_.end:
        return 1.0
    return _ease(1 - (t - raise_.end) / BROW_FALL)


def brow_raises(seed: int, timeline: tuple[Timed, ...], content_words: set[int],
                marked_words: frozenset[int] = frozenset()) -> list[BrowRaise]:
    """Raises on the primary-stressed vowels of some content words (by word index), and
    over the vowels of every marked word (an emphasised word, a question's last), which
    the chance ones keep BROW_GAP away from."""
    rng = np.random.default_rng([seed, 2])
    out: list[BrowRaise] = []
    for seg in timeline:
        if seg.stress != 1 or seg.word_index not in content_words:
            continue
        if rng.uniform() >= BROW_CHANCE:
            continue
        if out and seg.start - out[-1].end < BROW_GAP:
            continue
        out.append(BrowRaise(seg.start, seg.end))
    marked = []
    for word in sorted(marked_words):
        vowels = [s for s in timeline if s.word_index == word and is_vowel(s.symbol)]
        if vowels:
            marked.append(BrowRaise(vowels[0].start, vowels[-1].end))
    out = [r for r in out if all(r.start - m.end >= BROW_GAP or m.start - r.end >= BROW_GAP
                                 for m in marked)]
    # None still raised when the utterance ends: a raise near it lets go earlier.
    end = timeline[-1].end if timeline else 0.0
    return sorted((BrowRaise(r.start, max(r.start, min(r.end, on_ms_grid(end - BROW_FALL))))
                   for r in out + marked), key=lambda r: r.start)
