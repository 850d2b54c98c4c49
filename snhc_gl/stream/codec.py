"""What one utterance is on the wire, and back: the arithmetic-coded utterance (the header is
header.py's; docs/stream.md has the byte-by-byte layout).

An utterance is sent as timed events, not frames: each word (its text, and the pauses,
prosody changes and marks before it), each phoneme (Table 1 symbol, stress, duration in
ms), each silence, and the expression changes, blinks, brow raises, head gestures and
saccades at millisecond offsets into the phoneme or silence they fall in (angles in tenths
of a degree), or as the plan the receiver makes again. Everything the receiver draws
follows from these with the same code the sender used, and its speech from the phonemes
and prosody with the same espeak-ng settings. A mark arrives as its name. Every older
layout is decoded too (models.LAYOUTS).
"""

from __future__ import annotations


from ..core import gestures as planning
from ..core.gestures import carries_loudness
from ..core.errors import SnhcError
from ..core.expression import Change, Expression, names
from ..core.limits import (MAX_BETWEEN, MAX_EVENTS, MAX_EVENT_MS, MAX_UTTERANCE_SECONDS,
                           MAX_WORD_BYTES, MAX_WORD_PHONEMES)
from ..core.performance import (Blink, BrowRaise, Gestures, Nod, Performance, Saccade, Sway,
                                Timed, in_ms)
from ..core.phonetics import SILENCE, ipa_of, ipa_symbol, is_ipa, is_vowel
from ..core.tokens import Mark, Pause, Prosody, Sound, Token, Word
from .arith import CodingError, Decoder, Encoder
from .models import (BETWEEN, BLINK, BROW, CURRENT, END, END_OF_WORD, EXPRESSION, GAZES,
                     MAX_IPA_BYTES, NOD, PART_ANIMATION, PART_PHONEMES, PART_TEXT, PAUSES, PHONE,
                     PLANS, SACCADE, SILENCE_EVENT, STRESSES, SYMBOLS, TWEENS, WORD, Layout,
                     Models, duration_class, unzigzag, zigzag)

# ---- encoding ----------------------------------------------------------------------------

def _plan_of(u: Performance) -> int:
    """1 + the index in PLANS of the style whose plan the utterance's head gestures,
    saccades and sway are; 0 if none is (they are then sent one by one)."""
    g = u.gestures
    for k, (head, gaze) in enumerate(PLANS):
        if gaze == g.gaze and planning.plan(u.seed, u.timeline, u.duration, head, gaze) == \
                (g.nods, g.saccades, g.sway):
            return k + 1
    return 0


def _timed_events(life: Gestures, explicit: bool = True) -> list[tuple[int, int, tuple]]:
    """(time in ms, order, fields) of the expression changes, blinks and brow raises, and
    (if `explicit`) the head gestures and saccades."""
    events = [(in_ms(c.time), 0, (EXPRESSION, c.expression, in_ms(c.ramp))) for c in life.changes]
    events += [(in_ms(b.start), 1, (BLINK, in_ms(b.length))) for b in life.blinks]
    events += [(in_ms(b.start), 2, (BROW, in_ms(b.end) - in_ms(b.start))) for b in life.brows]
    if explicit:
        events += [(in_ms(n.start), 3, (NOD, n)) for n in life.nods]
        events += [(in_ms(s.time), 4, (SACCADE, s)) for s in life.saccades]
    return sorted(events, key=lambda e: (e[0], e[1]))


def _tenths(degrees: float) -> int:
    """An angle in whole tenths of a degree, zigzagged; ValueError if it is not on them."""
    t = round(degrees * 10)
    if abs(t / 10 - degrees) > 1e-9:
        raise ValueError(f"the angle {degrees!r} is not in whole tenths of a degree")
    return zigzag(t)


def encode_utterance(u: Performance, sample_rate: int, ipa: bool = False,
                     resynthesised: bool = False) -> tuple[bytes, dict[str, float]]:
    """The coded utterance (CURRENT), and the bits each part took; `ipa` (Header.ipa): each
    phoneme as its IPA's bytes; `resynthesised` (the receiver makes the speech again, sample
    for sample): the vowels' loudness left for it to measure where that gives the same."""
    g = u.gestures
    events = len(u.timeline) + len(g.blinks) + len(g.brows) + len(g.nods) + len(g.saccades)
    if events > MAX_EVENTS or u.duration > MAX_UTTERANCE_SECONDS:
        raise SnhcError(f"the utterance is longer than a stream's {MAX_EVENTS} events or "
                        f"{MAX_UTTERANCE_SECONDS // 60} minutes; send it in parts")
    enc, m = Encoder(), Models()
    enc.uint(m.lengths["seed"], u.seed, PART_ANIMATION)
    enc.symbol(m.select, u.gestures.start.select, PART_ANIMATION)
    enc.symbol(m.intensity, u.gestures.start.intensity, PART_ANIMATION)
    plan = _plan_of(u)
    enc.symbol(m.plan, plan, PART_ANIMATION)
    loud = bool(g.loudness)
    if loud and (len(g.loudness) != len(u.timeline) or any(
            v for v, seg in zip(g.loudness, u.timeline) if not carries_loudness(seg.symbol))):
        raise ValueError("the loudness is one value a timeline segment, 0 but for vowels")
    measured = g.loudness is None or (loud and resynthesised and u.audio is not None and
                                      planning.loudness_of(u.timeline, u.audio, u.sample_rate)
                                      == g.loudness)
    enc.symbol(m.tween, CURRENT.tweens * TWEENS.index(g.tween) + (2 if measured else loud),
               PART_ANIMATION)
    loud = loud and not measured
    if not plan:
        enc.symbol(m.gaze, GAZES.index(g.gaze), PART_ANIMATION)
        enc.uint(m.lengths["sway"], 0 if g.sway is None else 1 + _tenths(g.sway.amplitude)
                 // 2, PART_ANIMATION)  # 0: none, else 1 + tenths of a degree
    kind = END

    def event(k: int, part: str) -> None:
        nonlocal kind
        enc.symbol(m.kind[kind], k, part)
        kind = k

    between = _between_words(u.tokens)
    words = [t for t in u.tokens if isinstance(t, Word)]
    pending = _timed_events(u.gestures, explicit=not plan)
    word_index, prev_phone, prev_loud = -1, "^", 0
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
            elif fields[0] == NOD:
                n = fields[1]
                enc.uint(m.lengths["nod"], in_ms(n.length), part)
                for angle in (n.pitch, n.yaw, n.roll):
                    enc.uint(m.lengths["angle"], _tenths(angle), part)
            elif fields[0] == SACCADE:
                for angle in (fields[1].yaw, fields[1].pitch):
                    enc.uint(m.lengths["angle"], _tenths(angle), part)
            else:
                enc.uint(m.lengths["blink" if fields[0] == BLINK else "brow"], fields[1], part)
        if seg.symbol == SILENCE:
            event(SILENCE_EVENT, PART_PHONEMES)
            prev_phone = "^"
        else:
            if seg.word_index != word_index:
                word_index = seg.word_index
                event(WORD, PART_TEXT)
                _encode_between(enc, m, between[word_index])
                _encode_text(enc, m, words[word_index].text, "word")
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
        enc.uint(m.duration[duration_class(seg.symbol, seg.stress)], end - start,
                 PART_PHONEMES)
        if loud and carries_loudness(seg.symbol):
            enc.uint(m.lengths["loud"], zigzag(g.loudness[i] - prev_loud), PART_ANIMATION)
            prev_loud = g.loudness[i]
        clock = end
    event(END, PART_PHONEMES)
    enc.uint(m.lengths["end"], zigzag(u.samples - clock * sample_rate // 1000), PART_PHONEMES)
    _encode_between(enc, m, between[-1])  # after the last word
    return enc.finish(), dict(enc.cost)


def _encode_text(enc: Encoder, m: Models, text: str, what: str) -> None:
    data = text.encode("utf-8")
    if len(data) > MAX_WORD_BYTES:
        raise SnhcError(f"the {what} {text[:20]!r}... is longer than the stream's "
                        f"{MAX_WORD_BYTES} bytes")
    _encode_bytes(enc, m.letter_after, data, PART_TEXT)


def _encode_bytes(enc: Encoder, model_after, data: bytes, part: str) -> None:
    """Bytes, each a symbol of the model after the byte before (None first), then
    END_OF_WORD: a word's text, a mark's name, an IPA phoneme."""
    prev = None
    for byte in data:
        enc.symbol(model_after(prev), byte, part)
        prev = byte
    enc.symbol(model_after(prev), END_OF_WORD, part)


def _decode_bytes(dec: Decoder, model_after, most: int, what: str) -> str:
    """What _encode_bytes coded, as UTF-8 text of at most `most` bytes; CodingError
    naming `what` it is if not."""
    data, prev = bytearray(), None
    while (byte := dec.symbol(model_after(prev))) != END_OF_WORD:
        if len(data) >= most:
            raise CodingError(f"{what} longer than {most} bytes")
        data.append(byte)
        prev = byte
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise CodingError(f"{what} that is not UTF-8") from None


def _encode_between(enc: Encoder, m: Models, tokens: list[Token]) -> None:
    """The pauses, prosody changes and marks between two words (models.BETWEEN)."""
    if len(tokens) > MAX_BETWEEN:
        raise SnhcError(f"{len(tokens)} pauses, marks and prosody changes stand between two "
                        f"words; a stream carries at most {MAX_BETWEEN} in a row (spread them "
                        "over the text)")
    for tok in tokens:
        if isinstance(tok, Pause):
            mark = tok.mark[0] if tok.intoned else "." if tok.long else ","
            enc.symbol(m.between, BETWEEN.index(mark), PART_TEXT)
            enc.uint(m.lengths["pause"], 0 if tok.seconds is None else
                     1 + in_ms(tok.seconds), PART_TEXT)
        elif isinstance(tok, Prosody):
            enc.symbol(m.between, BETWEEN.index("prosody"), PART_TEXT)
            for value in (tok.rate, tok.pitch, tok.volume, tok.range, int(tok.emphasis)):
                enc.uint(m.lengths["prosody"], value, PART_TEXT)
        elif isinstance(tok, Mark):
            enc.symbol(m.between, BETWEEN.index("mark"), PART_TEXT)
            _encode_text(enc, m, tok.name, "mark")
        else:  # a Language: an utterance is in its header's language
            raise ValueError(f"an utterance cannot hold {tok!r}")
    enc.symbol(m.between, BETWEEN.index("end"), PART_TEXT)


def _encode_ipa(enc: Encoder, m: Models, symbol: str) -> None:
    data = ipa_of(symbol).encode("utf-8")
    if not is_ipa(symbol) or not 0 < len(data) <= MAX_IPA_BYTES:
        raise SnhcError(f"the phoneme {symbol!r} cannot be sent as IPA")
    _encode_bytes(enc, m.ipa_after, data, PART_PHONEMES)


def _decode_ipa(dec: Decoder, m: Models) -> str:
    return ipa_symbol(_decode_bytes(dec, m.ipa_after, MAX_IPA_BYTES, "a phoneme"))


def _between_words(tokens: tuple[Token, ...]) -> list[list[Token]]:
    """For each word the tokens just before it (pauses, prosody, marks), and last those
    after the last word: all that espeak-ng's input has besides the words, and the marks."""
    out: list[list[Token]] = [[]]
    for tok in tokens:
        if isinstance(tok, Word):
            out.append([])
        else:
            out[-1].append(tok)
    return out


# ---- decoding ----------------------------------------------------------------------------

def decode_utterance(data: bytes, sample_rate: int, ipa: bool = False,
                     layout: Layout = CURRENT) -> Performance:
    """The utterance coded in `data` (`ipa`: as encode_utterance; `layout`: as that
    version of the stream coded it, models.LAYOUTS, with the defaults an older one implied:
    no head or eye motion before 2, linear tweens without loudness before 2b); CodingError
    if it is not one."""
    dec, m = Decoder(data), Models(layout)
    seed = dec.uint(m.lengths["seed"])
    start = _expression(dec.symbol(m.select), dec.symbol(m.intensity))
    plan = dec.symbol(m.plan) if layout.motion else None
    tween, loud = divmod(dec.symbol(m.tween), layout.tweens) if layout.tweens else (0, 0)
    if tween >= len(TWEENS):
        raise CodingError("an unknown tween")
    measured, loud = loud == 2, loud == 1
    loudness: list[int] = []
    prev_loud = 0
    if plan is None:
        gaze, sway = "none", None
    elif plan:
        gaze, sway = PLANS[plan - 1][1], None
    else:
        gaze = GAZES[dec.symbol(m.gaze)]
        sway_tenths = dec.uint(m.lengths["sway"])
        if sway_tenths > 900:
            raise CodingError(f"a sway of {sway_tenths - 1} tenths of a degree")
        sway = Sway((sway_tenths - 1) / 10, seed) if sway_tenths else None
    kind = END
    order: list[Token | int] = []  # what is between words, and each word by its index
    words: list[tuple[str, list[Sound]]] = []
    timeline: list[Timed] = []
    changes, blinks, brows, nods, saccades = [], [], [], [], []
    clock, prev_phone, n_events = 0, "^", 0
    while True:
        n_events += 1
        if n_events > MAX_EVENTS:
            raise CodingError(f"more than {MAX_EVENTS} events in one utterance")
        kind = dec.symbol(m.kind[kind])
        if kind == END:
            break
        if kind == WORD:
            order += _decode_between(dec, m, layout)
            words.append((_decode_text(dec, m, "word"), []))
            order.append(len(words) - 1)
            prev_phone = "^"
            continue
        if kind in (EXPRESSION, BLINK, BROW, NOD, SACCADE):
            when = clock + _bounded(dec.uint(m.lengths["offset"]))
            if kind == NOD:
                length = _bounded(dec.uint(m.lengths["nod"]), least=1)
                pitch, yaw, roll = (_angle(dec, m) for _ in range(3))
                nods.append(Nod(when / 1000, length / 1000, pitch, yaw, roll))
            elif kind == SACCADE:
                yaw, pitch = _angle(dec, m), _angle(dec, m)
                saccades.append(Saccade(when / 1000, yaw, pitch))
            elif kind == EXPRESSION:
                ex = _expression(dec.symbol(m.select), dec.symbol(m.intensity))
                ramp = _bounded(dec.uint(m.lengths["ramp"]))
                changes.append(Change(when / 1000, ex, ramp / 1000))
            elif kind == BLINK:
                length = _bounded(dec.uint(m.lengths["blink"]), least=1)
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
        length = _bounded(dec.uint(m.duration[duration_class(symbol, stress)]))
        if loud:
            if carries_loudness(symbol):
                prev_loud += unzigzag(dec.uint(m.lengths["loud"]))
                if abs(prev_loud) > 99:
                    raise CodingError(f"a loudness of {prev_loud} dB")
            loudness.append(prev_loud if carries_loudness(symbol) else 0)
        timeline.append(Timed(symbol, clock / 1000, (clock + length) / 1000, word, stress, index))
        clock += length
        if clock > MAX_UTTERANCE_SECONDS * 1000:
            raise CodingError(f"an utterance longer than {MAX_UTTERANCE_SECONDS // 60} minutes")
    samples = clock * sample_rate // 1000 + unzigzag(dec.uint(m.lengths["end"]))
    order += _decode_between(dec, m, layout)
    if not timeline or samples <= 0 or int(samples * 1000 // sample_rate) != clock:
        raise CodingError("the utterance's audio length does not match its phonemes")
    timeline[-1] = Timed(timeline[-1].symbol, timeline[-1].start, samples / sample_rate,
                         timeline[-1].word, timeline[-1].stress, timeline[-1].word_index)
    if any(not sounds for _, sounds in words):
        raise CodingError("a word without phonemes")
    tokens = tuple(Word(words[t][0], tuple(words[t][1]), "stream") if isinstance(t, int) else t
                   for t in order)
    timeline = tuple(timeline)
    if plan:  # None before format 2: no motion at all
        nods, saccades, sway = planning.plan(seed, timeline, samples / sample_rate,
                                             *PLANS[plan - 1], seamless=layout.seamless)
    return Performance(seed, tokens, timeline, Gestures(
        start, tuple(changes), tuple(blinks), tuple(brows), tuple(nods), tuple(saccades), sway,
        gaze, TWEENS[tween], None if measured else tuple(loudness), layout.seamless),
        samples, sample_rate, timing="synthesis")


def _angle(dec: Decoder, m: Models) -> float:
    tenths = unzigzag(dec.uint(m.lengths["angle"]))
    if abs(tenths) > 900:
        raise CodingError(f"an angle of {tenths / 10:g} degrees")
    return tenths / 10


def _decode_text(dec: Decoder, m: Models, what: str) -> str:
    return _decode_bytes(dec, m.letter_after, MAX_WORD_BYTES, f"a {what}")


def _decode_between(dec: Decoder, m: Models, layout: Layout) -> list[Token]:
    def next_item() -> str:  # before format 3 only pauses, short or long, were coded
        if layout.between:
            return BETWEEN[dec.symbol(m.between)]
        return {None: "end", False: ",", True: "."}[PAUSES[dec.symbol(m.pause)]]
    out: list[Token] = []
    while (item := next_item()) != "end":
        if len(out) >= MAX_BETWEEN:
            raise CodingError(f"more than {MAX_BETWEEN} pauses, prosody changes and marks in "
                              "a row")
        if item == "prosody":
            values = [dec.uint(m.lengths["prosody"]) for _ in range(5)]
            if max(values[:4]) > 1000 or values[4] > 1:
                raise CodingError(f"a prosody of {values}")
            out.append(Prosody(*values[:4], bool(values[4])))
        elif item == "mark":
            out.append(Mark(name=_decode_text(dec, m, "mark")))
        else:  # 0: the voice's own length, else 1 + ms (not coded before format 3)
            timed = dec.uint(m.lengths["pause"]) if layout.between else 0
            out.append(Pause(item, item != ",", _bounded(timed - 1) / 1000 if timed else None))
    return out


def _expression(select: int, intensity: int) -> Expression:
    if select >= len(names()):
        raise CodingError(f"expression {select}, which this snhc-gl does not have")
    return Expression(select, intensity)


def _bounded(ms: int, least: int = 0) -> int:
    """A duration read from the stream: `least` (a gesture lasts at least 1 ms) to
    MAX_EVENT_MS."""
    if not least <= ms <= MAX_EVENT_MS:
        raise CodingError(f"a duration of {ms} ms in the stream (give {least}-{MAX_EVENT_MS})")
    return ms
