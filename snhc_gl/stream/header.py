"""The stream header: the settings every utterance after it is decoded with (the frame rate,
the face the sender drew, the voice and its rate and pitch, the sample rate), and the
format's version. docs/stream.md has the layout."""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field

from ..core.errors import SnhcError
from ..core.limits import MAX_FPS, MIN_FPS, SAMPLE_RATES
from .arith import CodingError
from .models import CURRENT

MAGIC = b"SNHC"
#: The header's voice of a stream of recorded speech: there is no voice to speak with, each
#: utterance's own audio travels before it in AUDIO packets (stream/audio.py).
RECORDED = ""
US_ENGLISH = "en-us"  # the voice whose phonemes are Table 1's
FORMAT_VERSION = 4  # 2: head gestures, saccades, sway and gaze; 3: prosody, breaks, marks;
#                    4: the head, eyes and sway planned to end as they begin
#: The older formats still read, with the layouts their utterances may be in, likelier first
#: (format 3's: a header without a voice, 3a; with one but no expressions, 3b or 3a).
OLDER = (1, 2, 3)
OLDER_LAYOUTS = {1: ("1",), 2: ("2c", "2b", "2a")}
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
    #: The utterance layouts (models.LAYOUTS) its utterances may be in, the likelier first:
    #: an older stream's, read from what its header holds (packing writes the current one).
    layouts: tuple[str, ...] = field(default=(CURRENT.name,), compare=False)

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
        if len(data) < 25 or data[4] not in OLDER + (FORMAT_VERSION,):
            raise CodingError(f"stream format version {data[4] if len(data) > 4 else '?'} "
                              f"is not supported (this snhc-gl reads version {FORMAT_VERSION})")
        version, fps_milli, sample_rate, rate, pitch = struct.unpack(">BIIHB", data[4:16])
        face_id, n = data[16:24], data[24]
        language, rest = data[25:25 + n], data[25 + n:]
        voice, library, layouts = b"", b"", OLDER_LAYOUTS.get(version, ("3a",))
        if version >= 3 and rest:  # its voice, then its expressions
            voice, rest = rest[1:1 + rest[0]], rest[1 + rest[0]:]
            if len(voice) != data[25 + n] or len(rest) == 1:
                raise CodingError("malformed stream header")
            layouts = ("3b", "3a")  # 16 expressions came a little before the library
            if rest:
                k = struct.unpack(">H", rest[:2])[0]
                library, rest, layouts = rest[2:2 + k], rest[2 + k:], ("3b",)
                if len(library) != k:
                    raise CodingError("malformed stream header")
        if version == FORMAT_VERSION:
            layouts = (CURRENT.name,)
        if len(language) != n or rest or not language.isascii() or not voice.isascii():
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
                   sample_rate, voice.decode("ascii"), expressions, layouts)
