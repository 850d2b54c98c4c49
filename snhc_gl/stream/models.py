"""The coded alphabet of an utterance (event kinds, phoneme symbols, stresses, pauses, the
head-and-gaze plans) and the adaptive models each packet is coded with, started from the
priors in assets/stream_priors.json."""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass

from ..core import gestures as planning
from ..core.expression import MAX_INTENSITY
from ..core.expression_library import MAX_EXPRESSIONS
from ..core.paths import asset_path
from ..core.phonetics import PHONEMES, SILENCE, is_vowel
from .arith import Model, lengths_model

#: Table 1 order; a phoneme is sent as its index here (changing it needs a new version).
SYMBOLS = tuple(s for s in PHONEMES if s != SILENCE)
STRESSES = (None, 0, 1, 2)
WORD, PHONE, SILENCE_EVENT, EXPRESSION, BLINK, BROW, END, NOD, SACCADE = range(9)
EVENT_NAMES = ("word", "phoneme", "silence", "expression", "blink", "brow", "end", "nod",
               "saccade")
GAZES = planning.GAZE_STYLES
HEADS = tuple(planning.HEAD_STYLES)
#: How an utterance's head gestures, saccades and sway are sent: 0, event by event; k > 0,
#: as the plan of style PLANS[k - 1] (head, gaze), which the receiver makes again.
PLANS = tuple((h, g) for h in HEADS for g in GAZES)
TWEENS = ("linear", "coarticulated")
#: What may come between two words, each sent as its index here: no more; a pause (its mark,
#: then 0 for the voice's own length or 1 + its length in ms); a prosody; a mark's name.
BETWEEN = ("end", ",", ".", "?", "!", "prosody", "mark")
END_OF_WORD = 256  # the text alphabet: bytes 0-255 (UTF-8), then this
MAX_IPA_BYTES = 32  # one phoneme's IPA, UTF-8
#: Which part of the stream each coded symbol belongs to (the bitrate bench's split).
PART_PHONEMES, PART_TEXT, PART_ANIMATION = "phonemes", "text", "animation"


#: How the text between two words was coded before format 3: pauses only (no more, a short
#: one, a long one).
PAUSES = (None, False, True)


@dataclass(frozen=True)
class Layout:
    """What one layout of an utterance codes: every stream snhc-gl ever wrote is one of
    LAYOUTS (docs/stream.md section 8). Several layouts were written under one format
    number; the header tells the format, and which layouts it may hold (Header.layouts)."""

    name: str
    kinds: int = len(EVENT_NAMES)  # event kinds: 7 before the head's and eyes' (NOD, SACCADE)
    motion: bool = True  # the head's and eyes' plan, gaze and sway are coded
    tweens: int = 3  # per tween: 0 none coded (linear, no loudness), 2 loudness sent or not,
    #                  3 also measured by the receiver
    between: bool = True  # pauses, prosody and marks between words (before: PAUSES)
    selects: int = MAX_EXPRESSIONS  # FAP 2's expression_select alphabet (7 before 16)
    seamless: bool = False  # the receiver plans each utterance to end as it begins (4)


LAYOUTS = {layout.name: layout for layout in (
    Layout("1", kinds=7, motion=False, tweens=0, between=False, selects=7),
    Layout("2a", tweens=0, between=False, selects=7),  # the head and eyes
    Layout("2b", tweens=2, between=False, selects=7),  # coarticulation, loudness
    Layout("2c", between=False, selects=7),  # loudness measured by the receiver
    Layout("3a", selects=7),  # SSML: prosody, timed pauses, marks
    Layout("3b"),  # 16 expressions
    Layout("4", seamless=True),  # utterances that end as they begin: a long text's parts
)}
CURRENT = LAYOUTS["4"]


# ---- the models --------------------------------------------------------------------------

@functools.cache
def _priors() -> dict:
    return json.loads(asset_path("stream_priors.json").read_text(encoding="utf-8"))


class Models:
    """All adaptive models of one packet, created fresh (from the priors) for each."""

    def __init__(self, layout: Layout = CURRENT) -> None:
        self.kind = {k: Model(layout.kinds) for k in range(layout.kinds)}
        self.phone: dict[str, Model] = {}
        self.stress = {v: Model(len(STRESSES)) for v in (False, True)}
        self.duration = {k: lengths_model() for k in range(4)}
        self.letters: dict[str, Model] = {}
        self.ipa: dict[int | None, Model] = {}  # an IPA phoneme's bytes, after the last
        self.between = Model(len(BETWEEN))
        self.pause = Model(len(PAUSES))
        self.select = Model(layout.selects)
        self.intensity = Model(MAX_INTENSITY + 1)
        self.lengths = {p: lengths_model() for p in ("seed", "offset", "ramp", "blink", "brow",
                                                    "end", "sway", "nod", "angle", "loud",
                                                    "pause", "prosody")}
        self.gaze = Model(len(GAZES))
        self.plan = Model(len(PLANS) + 1)
        # the tween, and the vowels' loudness: none, sent, or measured by the receiver
        self.tween = Model(max(layout.tweens, 1) * len(TWEENS))

    def phone_after(self, prev: str) -> Model:
        if prev not in self.phone:
            table = _priors()["phoneme_after"].get(prev, {})
            self.phone[prev] = Model([table.get(s, 1) for s in SYMBOLS])
        return self.phone[prev]

    def letter_after(self, prev: int | None) -> Model:
        key = "^" if prev is None else chr(prev).lower() if prev < 128 else "?"
        if key not in self.letters:
            table = _priors()["letter_after"].get(key, {})
            counts = [1] * (END_OF_WORD + 1)
            for ch, c in table.items():
                if ch == "$":
                    counts[END_OF_WORD] = c
                else:
                    counts[ord(ch)] = c
                    if ch.isalpha():  # capitals: mostly word-initial
                        counts[ord(ch.upper())] = max(1, c // (4 if key == "^" else 64))
            self.letters[key] = Model(counts)
        return self.letters[key]


    def ipa_after(self, prev: int | None) -> Model:
        if prev not in self.ipa:
            self.ipa[prev] = Model(END_OF_WORD + 1)
        return self.ipa[prev]


def duration_class(symbol: str, stress: int | None) -> int:
    if symbol == SILENCE:
        return 0
    if not is_vowel(symbol):
        return 1
    return 3 if stress in (1, 2) else 2


def zigzag(v: int) -> int:
    return 2 * v if v >= 0 else -2 * v - 1


def unzigzag(u: int) -> int:
    return u // 2 if u % 2 == 0 else -(u + 1) // 2
