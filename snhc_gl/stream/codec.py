"""What one utterance is on the wire, and back: the stream header and the arithmetic-coded
utterance (docs/stream.md has the byte-by-byte layout).

An utterance is sent as timed events, not frames: each word (its text, and the pause
before it), each phoneme (Table 1 symbol, stress, duration in ms), each silence, and the
expression changes, blinks and brow raises at millisecond offsets into the phoneme or
silence they fall in. Everything the receiver draws follows from these with the same code
the sender used, and its speech from the phonemes with the same espeak-ng
settings, so nothing is lost.
"""

from __future__ import annotations

import functools
import json
import struct
from dataclasses import dataclass

from ..core.errors import SnhcError
from ..core.expression import Change, Expression, MAX_INTENSITY, NAMES
from ..core.limits import (MAX_EVENTS, MAX_EVENT_MS, MAX_UTTERANCE_SECONDS, MAX_WORD_BYTES,
                           MAX_WORD_PHONEMES)
from ..core.paths import asset_path
from ..core.performance import Blink, BrowRaise, Gestures, Performance, Timed, in_ms
from ..core.phonetics import PHONEMES, SILENCE, ipa_of, ipa_symbol, is_ipa, is_vowel
from ..core.tokens import Pause, Sound, Token, Word
from .arith import CodingError, Decoder, Encoder, Model, lengths_model

MAGIC = b"SNHC"
#: The header's voice of a stream of recorded speech: there is no voice to speak with, each
#: utterance's own audio travels before it in AUDIO packets (stream/audio.py).
RECORDED = ""
US_ENGLISH = "en-us"  # the voice whose phonemes are Table 1's
FORMAT_VERSION = 1
#: Table 1 order; a phoneme is sent as its index here (changing it needs a new version).
SYMBOLS = tuple(s for s in PHONEMES if s != SILENCE)
STRESSES = (None, 0, 1, 2)
WORD, PHONE, SILENCE_EVENT, EXPRESSION, BLINK, BROW, END = range(7)
EVENT_NAMES = ("word", "phoneme", "silence", "expression", "blink", "brow", "end")
PAUSES = (None, False, True)  # the pauses before a word: no more, short (comma), long (stop)
END_OF_WORD = 256  # the text alphabet: bytes 0-255 (UTF-8), then this
MAX_IPA_BYTES = 32  # one phoneme's IPA, UTF-8
#: Which part of the stream each coded symbol belongs to (the bitrate bench's split).
PART_PHONEMES, PART_TEXT, PART_ANIMATION = "phonemes", "text", "animation"


@dataclass(frozen=True)
class Header:
    """Stream settings every utterance after it is decoded with."""

    fps: float
    face_id: bytes  # 8 bytes: Face.identity of the face the sender rendered
    rate_wpm: int
    pitch: int
    voice: str  # the espeak-ng voice; RECORDED: the audio travels in the stream
    sample_rate: int

    @property
    def recorded(self) -> bool:
        return self.voice == RECORDED

    @property
    def ipa(self) -> bool:
        """Whether its phonemes are IPA (a language other than US English)."""
        return self.voice not in (RECORDED, US_ENGLISH)

    def pack(self) -> bytes:
        voice = self.voice.encode("ascii")
        return (MAGIC + struct.pack(">BIIHB", FORMAT_VERSION, round(self.fps * 1000),
                                    self.sample_rate, self.rate_wpm, self.pitch)
                + self.face_id + bytes([len(voice)]) + voice)

    @classmethod
    def unpack(cls, data: bytes) -> Header:
        if data[:4] != MAGIC:
            raise CodingError("not an snhc-gl stream header")
        if len(data) < 25 or data[4] != FORMAT_VERSION:
            raise CodingError(f"stream format version {data[4] if len(data) > 4 else '?'} "
                              f"is not supported (this snhc-gl reads version {FORMAT_VERSION})")
        _, fps_milli, sample_rate, rate, pitch = struct.unpack(">BIIHB", data[4:16])
        face_id, n = data[16:24], data[24]
        voice = data[25:25 + n]
        if len(voice) != n or len(data) != 25 + n or not voice.isascii():
            raise CodingError("malformed stream header")
        if not 1000 <= fps_milli <= 120_000:
            raise CodingError(f"its frame rate {fps_milli / 1000:g} fps is out of range (1-120)")
        if not 8000 <= sample_rate <= 96000:
            raise CodingError(f"its sample rate {sample_rate} Hz is out of range (8000-96000)")
        return cls(fps_milli / 1000, face_id, rate, pitch, voice.decode("ascii"), sample_rate)


# ---- the models --------------------------------------------------------------------------

@functools.cache
def _priors() -> dict:
    return json.loads(asset_path("stream_priors.json").read_text(encoding="utf-8"))


class _Models:
    """All adaptive models of one packet, created fresh (from the priors) for each."""

    def __init__(self) -> None:
        self.kind = {k: Model(len(EVENT_NAMES)) for k in range(len(EVENT_NAMES))}
        self.phone: dict[str, Model] = {}
        self.stress = {v: Model(len(STRESSES)) for v in (False, True)}
        self.duration = {k: lengths_model() for k in range(4)}
        self.letters: dict[str, Model] = {}
        self.ipa: dict[int | None, Model] = {}  # an IPA phoneme's bytes, after the last
        self.pause = Model(len(PAUSES))
        self.select = Model(len(NAMES))
        self.intensity = Model(MAX_INTENSITY + 1)
        self.lengths = {p: lengths_model() for p in ("seed", "offset", "ramp", "blink", "brow",
                                                    "end")}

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


def _duration_class(symbol: str, stress: int | None) -> int:
    if symbol == SILENCE:
        return 0
    if not is_vowel(symbol):
        return 1
    return 3 if stress in (1, 2) else 2


def _zigzag(v: int) -> int:
    return 2 * v if v >= 0 else -2 * v - 1


def _unzigzag(u: int) -> int:
    return u // 2 if u % 2 == 0 else -(u + 1) // 2


# ---- encoding ----------------------------------------------------------------------------

def _timed_events(life: Gestures) -> list[tuple[int, int, tuple]]:
    """(time in ms, order, fields) of the expression changes, blinks and brow raises."""
    events = [(in_ms(c.time), 0, (EXPRESSION, c.expression, in_ms(c.ramp))) for c in life.changes]
    events += [(in_ms(b.start), 1, (BLINK, in_ms(b.length))) for b in life.blinks]
    events += [(in_ms(b.start), 2, (BROW, in_ms(b.end) - in_ms(b.start))) for b in life.brows]
    return sorted(events, key=lambda e: (e[0], e[1]))


def encode_utterance(u: Performance, sample_rate: int,
                     ipa: bool = False) -> tuple[bytes, dict[str, float]]:
    """The coded utterance, and the bits of information each part took; with `ipa` (a
    language other than US English: Header.ipa) each phoneme as its IPA's bytes."""
    if len(u.timeline) + len(u.gestures.blinks) + len(u.gestures.brows) > MAX_EVENTS or \
            u.duration > MAX_UTTERANCE_SECONDS:
        raise SnhcError(f"the utterance is longer than a stream's {MAX_EVENTS} events or "
                        f"{MAX_UTTERANCE_SECONDS // 60} minutes; send it in parts")
    enc, m = Encoder(), _Models()
    enc.uint(m.lengths["seed"], u.seed, PART_ANIMATION)
    enc.symbol(m.select, u.gestures.start.select, PART_ANIMATION)
    enc.symbol(m.intensity, u.gestures.start.intensity, PART_ANIMATION)
    kind = END

    def event(k: int, part: str) -> None:
        nonlocal kind
        enc.symbol(m.kind[kind], k, part)
        kind = k

    pauses = _pauses_before_words(u.tokens)
    words = [t for t in u.tokens if isinstance(t, Word)]
    pending = _timed_events(u.gestures)
    word_index, prev_phone = -1, "^"
    clock = 0
    for i, seg in enumerate(u.timeline):
        last = i == len(u.timeline) - 1
        start = in_ms(seg.start)
        end = int(u.samples * 1000 // sample_rate) if last else in_ms(seg.end)
        while pending and (last or pending[0][0] < end):
            when, _, fields = pending.pop(0)
            part = PART_ANIMATION
            event(fields[0], part)
            enc.uint(m.lengths["offset"], when - start, part)
            if fields[0] == EXPRESSION:
                enc.symbol(m.select, fields[1].select, part)
                enc.symbol(m.intensity, fields[1].intensity, part)
                enc.uint(m.lengths["ramp"], fields[2], part)
            else:
                enc.uint(m.lengths["blink" if fields[0] == BLINK else "brow"], fields[1], part)
        if seg.symbol == SILENCE:
            event(SILENCE_EVENT, PART_PHONEMES)
            prev_phone = "^"
        else:
            if seg.word_index != word_index:
                word_index = seg.word_index
                event(WORD, PART_TEXT)
                for long in pauses[word_index] + [None]:
                    enc.symbol(m.pause, PAUSES.index(long), PART_TEXT)
                text = words[word_index].text.encode("utf-8")
                if len(text) > MAX_WORD_BYTES:
                    raise SnhcError(f"the word {words[word_index].text[:20]!r}... is longer "
                                    f"than the stream's {MAX_WORD_BYTES} bytes")
                prev = None
                for byte in text:
                    enc.symbol(m.letter_after(prev), byte, PART_TEXT)
                    prev = byte
                enc.symbol(m.letter_after(prev), END_OF_WORD, PART_TEXT)
                prev_phone = "^"
            event(PHONE, PART_PHONEMES)
            if ipa:
                _encode_ipa(enc, m, seg.symbol)
            else:
                enc.symbol(m.phone_after(prev_phone), SYMBOLS.index(seg.symbol), PART_PHONEMES)
            enc.symbol(m.stress[is_vowel(seg.symbol)], STRESSES.index(seg.stress),
                       PART_PHONEMES)
            prev_phone = seg.symbol
        if start != clock:
            raise ValueError(f"the timeline has a gap or overlap at {seg.start}")
        enc.uint(m.duration[_duration_class(seg.symbol, seg.stress)], end - start,
                 PART_PHONEMES)
        clock = end
    event(END, PART_PHONEMES)
    enc.uint(m.lengths["end"], _zigzag(u.samples - clock * sample_rate // 1000), PART_PHONEMES)
    for long in pauses[-1] + [None]:  # after the last word
        enc.symbol(m.pause, PAUSES.index(long), PART_TEXT)
    return enc.finish(), dict(enc.cost)


def _encode_ipa(enc: Encoder, m: _Models, symbol: str) -> None:
    data = ipa_of(symbol).encode("utf-8")
    if not is_ipa(symbol) or not 0 < len(data) <= MAX_IPA_BYTES:
        raise SnhcError(f"the phoneme {symbol!r} cannot be sent as IPA")
    prev = None
    for byte in data:
        enc.symbol(m.ipa_after(prev), byte, PART_PHONEMES)
        prev = byte
    enc.symbol(m.ipa_after(prev), END_OF_WORD, PART_PHONEMES)


def _decode_ipa(dec: Decoder, m: _Models) -> str:
    data, prev = bytearray(), None
    while (byte := dec.symbol(m.ipa_after(prev))) != END_OF_WORD:
        if len(data) >= MAX_IPA_BYTES:
            raise CodingError(f"a phoneme longer than {MAX_IPA_BYTES} bytes")
        data.append(byte)
        prev = byte
    try:
        return ipa_symbol(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise CodingError("a phoneme that is not UTF-8") from None


def _pauses_before_words(tokens: tuple[Token, ...]) -> list[list[bool]]:
    """For each word the pauses (long or not) just before it, and last those after the
    last word: all that espeak-ng's input has besides the words."""
    out: list[list[bool]] = [[]]
    for tok in tokens:
        if isinstance(tok, Pause):
            out[-1].append(tok.long)
        elif isinstance(tok, Word):
            out.append([])
    return out


# ---- decoding ----------------------------------------------------------------------------

def decode_utterance(data: bytes, sample_rate: int, ipa: bool = False) -> Performance:
    """The utterance coded in `data` (`ipa`: as encode_utterance); CodingError if it is
    not one."""
    dec, m = Decoder(data), _Models()
    seed = dec.uint(m.lengths["seed"])
    start = _expression(dec.symbol(m.select), dec.symbol(m.intensity))
    kind = END
    order: list[Pause | int] = []  # the pauses, and each word by its index in `words`
    words: list[tuple[str, list[Sound]]] = []
    timeline: list[Timed] = []
    changes, blinks, brows = [], [], []
    clock, prev_phone, n_events = 0, "^", 0
    while True:
        n_events += 1
        if n_events > MAX_EVENTS:
            raise CodingError(f"more than {MAX_EVENTS} events in one utterance")
        kind = dec.symbol(m.kind[kind])
        if kind == END:
            break
        if kind == WORD:
            order += _decode_pauses(dec, m)
            text, prev = bytearray(), None
            while True:
                byte = dec.symbol(m.letter_after(prev))
                if byte == END_OF_WORD:
                    break
                if len(text) >= MAX_WORD_BYTES:
                    raise CodingError(f"a word longer than {MAX_WORD_BYTES} bytes")
                text.append(byte)
                prev = byte
            try:
                words.append((text.decode("utf-8"), []))
            except UnicodeDecodeError:
                raise CodingError("a word that is not UTF-8") from None
            order.append(len(words) - 1)
            prev_phone = "^"
            continue
        if kind in (EXPRESSION, BLINK, BROW):
            when = clock + _bounded(dec.uint(m.lengths["offset"]))
            if kind == EXPRESSION:
                ex = _expression(dec.symbol(m.select), dec.symbol(m.intensity))
                ramp = _bounded(dec.uint(m.lengths["ramp"]))
                changes.append(Change(when / 1000, ex, ramp / 1000))
            elif kind == BLINK:
                length = _bounded(dec.uint(m.lengths["blink"]))
                blinks.append(Blink(when / 1000, length / 1000))
            else:
                length = _bounded(dec.uint(m.lengths["brow"]))
                brows.append(BrowRaise(when / 1000, (when + length) / 1000))
            continue
        if kind == SILENCE_EVENT:
            symbol, stress, word, index = SILENCE, None, "", -1
            prev_phone = "^"
        else:  # PHONE
            if not words:
                raise CodingError("a phoneme before the first word")
            symbol = _decode_ipa(dec, m) if ipa else SYMBOLS[dec.symbol(m.phone_after(prev_phone))]
            stress = STRESSES[dec.symbol(m.stress[is_vowel(symbol)])]
            word, index = words[-1][0], len(words) - 1
            if len(words[-1][1]) >= MAX_WORD_PHONEMES:
                raise CodingError(f"a word of more than {MAX_WORD_PHONEMES} phonemes")
            words[-1][1].append(Sound(symbol, stress))
            prev_phone = symbol
        length = _bounded(dec.uint(m.duration[_duration_class(symbol, stress)]))
        timeline.append(Timed(symbol, clock / 1000, (clock + length) / 1000, word, stress, index))
        clock += length
        if clock > MAX_UTTERANCE_SECONDS * 1000:
            raise CodingError(f"an utterance longer than {MAX_UTTERANCE_SECONDS // 60} minutes")
    samples = clock * sample_rate // 1000 + _unzigzag(dec.uint(m.lengths["end"]))
    order += _decode_pauses(dec, m)
    if not timeline or samples <= 0 or int(samples * 1000 // sample_rate) != clock:
        raise CodingError("the utterance's audio length does not match its phonemes")
    timeline[-1] = Timed(timeline[-1].symbol, timeline[-1].start, samples / sample_rate,
                         timeline[-1].word, timeline[-1].stress, timeline[-1].word_index)
    if any(not sounds for _, sounds in words):
        raise CodingError("a word without phonemes")
    tokens = tuple(Word(words[t][0], tuple(words[t][1]), "stream") if isinstance(t, int) else t
                   for t in order)
    return Performance(seed, tokens, tuple(timeline),
                       Gestures(start, tuple(changes), tuple(blinks), tuple(brows)), samples,
                       sample_rate, timing="synthesis")


def _decode_pauses(dec: Decoder, m: _Models) -> list[Pause]:
    out = []
    while (long := PAUSES[dec.symbol(m.pause)]) is not None:
        if len(out) >= 16:
            raise CodingError("more than 16 pauses in a row")
        out.append(Pause("." if long else ",", long))
    return out


def _expression(select: int, intensity: int) -> Expression:
    return Expression(select, intensity)


def _bounded(ms: int) -> int:
    if ms > MAX_EVENT_MS:
        raise CodingError(f"a duration of {ms} ms in the stream (at most {MAX_EVENT_MS})")
    return ms
