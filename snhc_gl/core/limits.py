"""Every bound on what snhc-gl accepts, in one table (the README's "Limits" lists them).

Each keeps one kind of input from costing unbounded memory or time, or from reaching a
library that cannot take it: libespeak-ng overruns fixed buffers on a word of about 110
phonemes or 410 letters (measured; espeak-ng PR #2495 fixes one such overflow), a GL
texture has a largest side, and a stream of a few bytes must not ask for hours of video.
Numbers and JSON documents from outside are read by `number` and `json_of`, here.
"""

import json
import math
import re

from .errors import SnhcError

#: Text: characters of one request (about 3.5 hours of speech).
MAX_TEXT_CHARS = 200_000
#: A longer run of letters is read as pieces of this many letters each.
MAX_WORD_LETTERS = 40
#: Phonemes of one word reaching espeak-ng or read from a stream (espeak fails near 110).
MAX_WORD_PHONEMES = 64

#: Requests: the random seed; frames a second of a video (a .fap file may say up to
#: MAX_FAP_FPS); words a minute espeak-ng speaks at; how far --exaggerate scales the FAPs.
MAX_SEED = 2 ** 32 - 1
MIN_FPS, MAX_FPS = 1, 120
MAX_FAP_FPS = 1000
MIN_RATE_WPM, MAX_RATE_WPM = 80, 450
MIN_GAIN, MAX_GAIN = 0.25, 3.0

#: Audio: a stream's (or a voice's) sample rate; a recording is read at its own rate within
#: RECORDING_RATES (outside them, resampled to the nearest).
SAMPLE_RATES = (8000, 96000)
RECORDING_RATES = (8000, 48000)

#: Uploads to the studio: bytes of one photo or recording; characters of a clip's text
#: (about 25 minutes of speech).
MAX_UPLOAD_BYTES = 40 * 2 ** 20
MAX_STUDIO_TEXT = 20_000

#: Images (face photos, scenes) and videos: pixels a side. A larger photo is refused before
#: it is decoded; scale it down first.
MIN_SIDE, MAX_SIDE = 64, 4096
#: A drawn character's mouth canvas: pixels on its longest side.
MAX_CANVAS = 1024

#: Streams: bytes of one word's text, events of one utterance, one phoneme's, silence's or
#: gesture's length, one utterance's length, a whole stream's length and size.
MAX_WORD_BYTES = 255
MAX_EVENTS = 200_000
MAX_EVENT_MS = 10_000
MAX_UTTERANCE_SECONDS = 1200
MAX_STREAM_SECONDS = 4 * 3600
MAX_STREAM_BYTES = 16 * 2 ** 20
#: Pauses, prosody changes and marks in a row between two words (encode refuses more).
MAX_BETWEEN = 64
MAX_AUDIO_BYTES = 8 * 2 ** 20  # one recorded utterance's Opus audio (20 min is 3.6 MB)

#: Recorded speech (say --audio): seconds of one recording, checked from its header and
#: again while it is decoded (3 hours: about 1 GB of samples at 48 kHz). A stream's
#: recording is one utterance, so MAX_UTTERANCE_SECONDS bounds it there.
MAX_RECORDING_SECONDS = 3 * 3600

#: .fap files: frames, and bytes read before the header's promise is checked.
MAX_FAP_FRAMES = 1_000_000

#: SSML: the longest `<break>` (a stream codes a pause in whole ms up to MAX_EVENT_MS), and
#: how deep elements may nest.
MAX_BREAK_SECONDS = 10
MAX_SSML_DEPTH = 32

#: Numbers given as text (SSML values, a face's number, a voice's settings): characters.
MAX_NUMBER_CHARS = 32
#: JSON documents (expressions files, character.json, a stream's library, a voice's
#: settings): how deep objects and lists may nest.
MAX_JSON_DEPTH = 32

_DECIMAL = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d{1,3})?")


def number(value, what: str, low: float, high: float, whole: bool = False) -> float:
    """`value` (a JSON number, or its text in ASCII decimal) as a finite number in
    [low, high], an int if `whole`: the one checked reader of numbers that come from
    outside. SnhcError naming `what` otherwise: NaN, infinities, 400 digits, "²", True."""
    shown = str(value)[:MAX_NUMBER_CHARS] + ("..." if len(str(value)) > MAX_NUMBER_CHARS else "")
    if isinstance(value, str):
        text = value.strip()
        if len(text) > MAX_NUMBER_CHARS or not _DECIMAL.fullmatch(text):
            raise SnhcError(f"{what} {shown!r} is not a number")
        value = float(text)
    elif isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SnhcError(f"{what} {shown!r} is not a number")
    try:
        value = float(value)
    except OverflowError:
        value = math.inf
    if not math.isfinite(value) or not low <= value <= high:
        span = f"{low:g} to {high:g}" if low < 0 else f"{low:g}-{high:g}"
        raise SnhcError(f"{what} {shown} is out of range; give {span}")
    if whole:
        if value != int(value):
            raise SnhcError(f"{what} {shown} is not a whole number")
        return int(value)
    return value


def json_of(data: bytes | str, what: str):
    """A JSON document read strictly (UTF-8, a BOM allowed; no NaN or Infinity; nested at
    most MAX_JSON_DEPTH deep); SnhcError "cannot read WHAT: ..." otherwise."""
    try:
        text = data.decode("utf-8-sig") if isinstance(data, bytes) else data.removeprefix("\ufeff")
    except UnicodeDecodeError:
        raise SnhcError(f"cannot read {what}: it is not UTF-8 text") from None
    if _depth(text) > MAX_JSON_DEPTH:
        raise SnhcError(f"cannot read {what}: it nests deeper than {MAX_JSON_DEPTH} levels")
    try:
        return json.loads(text, parse_constant=_no_constant)
    except (ValueError, RecursionError) as exc:
        raise SnhcError(f"cannot read {what}: it is not JSON "
                        f"({str(exc).split(':')[0][:60]})") from None


def _no_constant(name: str):
    raise ValueError(f"{name} is not a number JSON allows")


_BRACKETS = re.compile(r'"(?:[^"\\]|\\.)*"|[\[{]|[\]}]')


def _depth(text: str) -> int:
    """How deep a JSON text's brackets nest (strings skipped), without parsing it."""
    depth = most = 0
    for m in _BRACKETS.finditer(text):
        c = m.group()
        if c in "[{":
            depth += 1
            most = max(most, depth)
        elif c in "]}":
            depth -= 1
    return most
