"""What the face does, neutrally: a *performance*. Plain data, made by
`engine/performances.py` from any source (text, a recording, a stream's events), and read
by every consumer: the animation (animation/animate.py), the stream codec
(stream/codec.py), the sinks.

A performance is its words (tokens), its timed phonemes (timeline: Table 1 symbols in US
English, IPA between slashes in any other language) and where their timing came from, its
gestures (the starting expression and its changes, blinks, brow raises, the head's gestures
and sway, the eyes' saccades), the length of its audio and, where it has been made, the
audio itself, and its language. Times are seconds,
every phoneme boundary and gesture on the millisecond grid (`on_ms_grid`, `in_ms`): far finer
than a frame, and exactly what the parameter stream carries.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace

import numpy as np

from .expression import Change, Expression, NEUTRAL
from .phonetics import SILENCE
from .tokens import Token, Word


def on_ms_grid(t: float) -> float:
    """The time `t` on whole milliseconds (the one rounding every timeline is made with)."""
    return round(t * 1000) / 1000


def last_ms(duration: float) -> float:
    """The last whole millisecond in `duration` seconds of audio: where a timeline's
    boundaries stop (its last end is the audio's own). Rounded to the microsecond first, so
    that a float's error (0.58 * 1000 = 579.99...) does not lose a millisecond; exact for
    any number of samples at 8-96 kHz."""
    return (round(duration * 1_000_000) // 1000) / 1000


def covering(phones: Iterable[Timed], duration: float, hold: float = 0.0) -> tuple[Timed, ...]:
    """Phonemes in order (each starting at or after the end of the one before) as a
    timeline of all the audio: silence in every gap (a gap shorter than `hold` taken by the
    phoneme before), and to the end. The one way every source's timeline is made (speech
    synthesised, recordings aligned or recognised), with `on_grid` after it."""
    out: list[Timed] = []
    cursor = 0.0
    for p in phones:
        if p.start > cursor + 1e-9:
            if out and p.start - cursor < hold:
                out[-1] = replace(out[-1], end=p.start)
            else:
                out.append(Timed(SILENCE, cursor, p.start))
        out.append(p)
        cursor = p.end
    if cursor < duration:
        out.append(Timed(SILENCE, cursor, duration))
    return tuple(out)


def on_grid(timeline: tuple[Timed, ...], duration: float) -> tuple[Timed, ...]:
    """Every boundary on whole milliseconds, none past the audio's last one (`last_ms`),
    and the last end the audio's end: the one rule for a timeline's end."""
    end = last_ms(duration)
    out = [replace(seg, start=min(on_ms_grid(seg.start), end),
                   end=min(on_ms_grid(seg.end), end)) for seg in timeline]
    out[-1] = replace(out[-1], end=duration)
    return tuple(out)


def in_ms(t: float) -> int:
    """A time on the millisecond grid as whole milliseconds; ValueError if it is off it."""
    ms = round(t * 1000)
    if abs(ms / 1000 - t) > 1e-9:
        raise ValueError(f"time {t!r} is not on the millisecond grid the stream carries")
    return ms


@dataclass(frozen=True)
class Timed:
    """A phoneme (or silence, `_`) of the spoken utterance, times in seconds."""

    symbol: str
    start: float
    end: float
    word: str = ""  # the word it belongs to; "" for silence
    stress: int | None = None
    word_index: int = -1  # which word of the utterance (0-based); -1 for silence


@dataclass(frozen=True)
class Blink:
    """Both eyes shut and open again: from `start`, for `length` seconds (animation/blinks_brows.py)."""

    start: float
    length: float


@dataclass(frozen=True)
class BrowRaise:
    """The brows lifted around a stressed vowel: held from `start` to `end` (animation/blinks_brows.py)."""

    start: float  # the stressed vowel's onset
    end: float


@dataclass(frozen=True)
class Nod:
    """A head gesture: from `start`, over `length` seconds, the head goes to (pitch, yaw,
    roll) degrees and back (a nod is mostly pitch, a turn yaw; MPEG-4's signs: pitch down,
    yaw to the face's left, roll to its right shoulder); gestures that overlap add up."""

    start: float
    length: float
    pitch: float
    yaw: float
    roll: float


@dataclass(frozen=True)
class Saccade:
    """The eyes jump at `time` to (yaw, pitch) degrees from the viewer (yaw to the face's
    left, pitch down) and stay there until the next saccade."""

    time: float
    yaw: float
    pitch: float


@dataclass(frozen=True)
class Sway:
    """The head's slow, never-repeating sway: its amplitude in degrees, and the seed its
    phases are drawn from (the performance's; animation/head.py)."""

    amplitude: float
    seed: int


@dataclass(frozen=True)
class Gestures:
    """The non-speech layers of a performance."""

    start: Expression = NEUTRAL
    changes: tuple[Change, ...] = ()
    blinks: tuple[Blink, ...] = ()
    brows: tuple[BrowRaise, ...] = ()
    nods: tuple[Nod, ...] = ()
    saccades: tuple[Saccade, ...] = ()
    sway: Sway | None = None
    gaze: str = "none"  # the eyes: fixed in the head, on the "viewer", or "natural"
    tween: str = "linear"  # the mouth between phones: Eq. 1's "linear" or "coarticulated"
    #: each timeline segment's, dB from the median vowel's; None: to be measured from the
    #: audio when it is made (a received utterance whose speech the receiver makes again)
    loudness: tuple[int, ...] | None = ()
    #: planned to end as it begins (head centred, eyes on the viewer, no gesture cut: a
    #: long text's parts meet without a seam); False in streams of formats before 4
    seamless: bool = True


@dataclass(frozen=True)
class Performance:
    """One utterance: everything a sink or a receiver needs to reproduce it."""

    seed: int
    tokens: tuple[Token, ...]  # words and pauses (what is spoken), expression marks
    timeline: tuple[Timed, ...]  # every phoneme and silence, covering the audio
    gestures: Gestures
    samples: int  # length of the audio, in samples
    sample_rate: int
    timing: str = "synthesis"  # where the phoneme times came from
    audio: np.ndarray | None = field(default=None, compare=False, repr=False)  # int16 mono
    language: str = "en-us"  # its language's code (languages.py)
    voice: str = ""  # who spoke it (speech/voices.py's canonical name; "": espeak-ng's)

    @property
    def duration(self) -> float:
        return self.samples / self.sample_rate

    @property
    def text(self) -> str:
        return " ".join(t.text for t in self.tokens if isinstance(t, Word))


def token_times(tokens: tuple[Token, ...], timeline: tuple[Timed, ...]
                ) -> list[tuple[Token, float]]:
    """Each token that is not a word with the time it takes effect: the start of the next
    word's first phoneme, or the end of the speech after the last word."""
    starts = word_starts(timeline)
    speech_end = max((p.end for p in timeline if p.word_index >= 0), default=0.0)
    out, words = [], 0
    for tok in tokens:
        if isinstance(tok, Word):
            words += 1
        else:
            out.append((tok, starts.get(words, speech_end)))
    return out


def word_starts(timeline: tuple[Timed, ...]) -> dict[int, float]:
    """Word index -> the start of its first phoneme (silence's index -1 included)."""
    starts: dict[int, float] = {}
    for seg in timeline:
        starts.setdefault(seg.word_index, seg.start)
    return starts
