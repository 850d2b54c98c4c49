"""The stream header: the settings every utterance after it is decoded with (the frame rate,
the face the sender drew, the voice and its rate and pitch, the sample rate), and the
format's version. docs/stream.md has the layout."""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass

from ..core.errors import SnhcError
from ..core.limits import MAX_FPS, MIN_FPS, SAMPLE_RATES
from .arith import CodingError

MAGIC = b"SNHC"
#: The header's voice of a stream of recorded speech: there is no voice to speak with, each
#: utterance's own audio travels before it in AUDIO packets (stream/audio.py).
RECORDED = ""
US_ENGLISH = "en-us"  # the voice whose phonemes are Table 1's
FORMAT_VERSION = 3  # 2: head gestures, saccades, sway and gaze; 3: prosody, breaks, marks
#: A voice as a stream names it (voices.canonical): kind:NAME, never a path, so a sender
#: cannot make a receiver load a file of its choosing; the receiver looks NAME up among its
#: own installed voices.
VOICE = re.compile(r"([a-z]{1,16}:[A-Za-z0-9_][A-Za-z0-9_ +-]{0,63})?")


@dataclass(frozen=True)
class Header:
    """Stream settings every utterance after it is decoded with."""

    fps: float
    face_id: bytes  # 8 bytes: Face.identity of the face the sender rendered
    rate_wpm: int
    pitch: int
    language: str  # espeak-ng's code; RECORDED: the audio travels in the stream
    sample_rate: int
    voice: str = ""  # who speaks it (speech/voices.py's canonical name; "": espeak-ng's)
    expressions: str = ""  # a library other than the built-in one (expression_library JSON)

    def library(self):
        """The expression library its utterances are drawn with (None: the built-in)."""
        from ..core.expression_library import from_json
        return from_json(self.expressions) if self.expressions else None

    @property
    def recorded(self) -> bool:
        return self.language == RECORDED

    @property
    def ipa(self) -> bool:
        """Whether its phonemes are IPA (a language other than US English)."""
        return self.language not in (RECORDED, US_ENGLISH)

    def pack(self) -> bytes:
        language, voice = self.language.encode("ascii"), self.voice.encode("ascii")
        library = self.expressions.encode("utf-8")
        return (MAGIC + struct.pack(">BIIHB", FORMAT_VERSION, round(self.fps * 1000),
                                    self.sample_rate, self.rate_wpm, self.pitch)
                + self.face_id + bytes([len(language)]) + language + bytes([len(voice)]) + voice
                + struct.pack(">H", len(library)) + library)

    @classmethod
    def unpack(cls, data: bytes) -> Header:
        if data[:4] != MAGIC:
            raise CodingError("not an snhc-gl stream header")
        if len(data) > 4 and data[4] > FORMAT_VERSION:
            raise CodingError(f"the stream is format version {data[4]}, newer than the "
                              f"version {FORMAT_VERSION} this snhc-gl reads; decode it with a "
                              "newer snhc-gl")
        if len(data) < 25 or data[4] != FORMAT_VERSION:
            raise CodingError(f"stream format version {data[4] if len(data) > 4 else '?'} "
                              f"is not supported (this snhc-gl reads version {FORMAT_VERSION})")
        _, fps_milli, sample_rate, rate, pitch = struct.unpack(">BIIHB", data[4:16])
        face_id, n = data[16:24], data[24]
        language = data[25:25 + n]
        m = data[25 + n] if len(data) > 25 + n else -1
        voice = data[26 + n:26 + n + m]
        at = 26 + n + m
        k = struct.unpack(">H", data[at:at + 2])[0] if len(data) >= at + 2 else -1
        library = data[at + 2:at + 2 + k]
        if len(language) != n or m < 0 or k < 0 or len(data) != at + 2 + k \
                or not language.isascii() or not voice.isascii():
            raise CodingError("malformed stream header")
        if not VOICE.fullmatch(voice.decode("ascii")):
            raise CodingError(f"its voice {voice[:40].decode('ascii')!r} is not a voice's "
                              "name (kind:NAME; a stream never names a file)")
        try:
            expressions = library.decode("utf-8")
            if expressions:
                from ..core.expression_library import from_json
                from_json(expressions)  # checked now, as any user's file is
        except UnicodeDecodeError:
            raise CodingError("its expressions are not UTF-8") from None
        except SnhcError as exc:
            raise CodingError(str(exc)) from None
        if not MIN_FPS * 1000 <= fps_milli <= MAX_FPS * 1000:
            raise CodingError(f"its frame rate {fps_milli / 1000:g} fps is out of range (1-120)")
        low, high = SAMPLE_RATES
        if not low <= sample_rate <= high:
            raise CodingError(f"its sample rate {sample_rate} Hz is out of range ({low}-{high})")
        return cls(fps_milli / 1000, face_id, rate, pitch, language.decode("ascii"),
                   sample_rate, voice.decode("ascii"), expressions)
