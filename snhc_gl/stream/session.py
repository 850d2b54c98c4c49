"""A stream as a sequence of packets: the writer (header, utterances, end) and the reader
that turns packets back into (header, utterance) pairs, tolerating loss and damage.

In a stream of recorded speech (Header.recorded) each utterance's own audio, Opus-coded,
goes just before it in AUDIO packets: the first piece starts with FIRST and the timing's
code (TIMINGS), the last with LAST, the rest with 0; then the Ogg Opus bytes."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace

from ..core.errors import SnhcError
from ..core.expression_library import using
from ..core.limits import MAX_AUDIO_BYTES, MAX_STREAM_BYTES, MAX_STREAM_SECONDS
from ..core.performance import Performance
from . import audio
from .arith import CodingError
from .codec import decode_utterance, encode_utterance
from .header import Header, US_ENGLISH
from .models import LAYOUTS
from .packets import AUDIO, END, HEADER, MAX_PAYLOAD, Packet, PacketReader, UTTERANCE

log = logging.getLogger("snhc_gl")
READ_CHUNK = 2 ** 16
HEADER_EVERY = 10.0  # seconds of speech between repeats of the header (joining mid-stream)
FIRST, LAST = 1, 2  # an AUDIO packet's flags
TIMINGS = ("alignment", "recognition")  # where a recorded utterance's phoneme times came from
PART_AUDIO = "audio"  # the bitrate split's name for the Opus bytes


class StreamWriter:
    """Packets for a header and the utterances that follow it."""

    def __init__(self, header: Header) -> None:
        self.header, self.seq = header, 0
        self.since_header: float | None = None  # speech seconds since the last header
        self.cost: dict[str, float] = {}  # part -> information bits, all utterances so far

    def _packet(self, kind: bytes, payload: bytes) -> bytes:
        data = Packet(kind, self.seq, payload).pack()
        self.seq = (self.seq + 1) % 256
        return data

    def header_packet(self) -> bytes:
        self.since_header = 0.0
        return self._packet(HEADER, self.header.pack())

    def utterance(self, u: Performance) -> bytes:
        """The utterance's packet, after a header when one is due: every HEADER_EVERY
        seconds, and where the language or the voice changes (a text in several languages,
        SSML xml:lang; the header first made before the voice was known)."""
        out = b""
        if not self.header.recorded and (u.language, u.voice) != (self.header.language,
                                                                  self.header.voice):
            self.header = replace(self.header, language=u.language, voice=u.voice,
                                  sample_rate=u.sample_rate)
            self.since_header = None
        if self.since_header is None or self.since_header >= HEADER_EVERY:
            out += self.header_packet()
        if self.header.recorded:
            out += self._audio(u)
        payload, cost = encode_utterance(u, self.header.sample_rate, self.header.ipa,
                                         resynthesised=not self.header.recorded)
        for part, bits in cost.items():
            self.cost[part] = self.cost.get(part, 0.0) + bits
        self.since_header = (self.since_header or 0.0) + u.samples / self.header.sample_rate
        return out + self._packet(UTTERANCE, payload)

    def _audio(self, u: Performance) -> bytes:
        if u.timing not in TIMINGS or u.audio is None or u.sample_rate != self.header.sample_rate:
            raise SnhcError("a stream of recorded speech carries only recorded utterances "
                            f"at {self.header.sample_rate} Hz")
        if u.language != US_ENGLISH:  # its phonemes are coded as Table 1's
            raise SnhcError("a recording in another language than US English cannot be "
                            "streamed yet; render it with say --audio --lang")
        coded = audio.encode(u.audio, u.sample_rate)
        self.cost[PART_AUDIO] = self.cost.get(PART_AUDIO, 0.0) + 8 * len(coded)
        step = MAX_PAYLOAD - 2
        pieces = [coded[at:at + step] for at in range(0, len(coded), step)] or [b""]
        return b"".join(self._packet(AUDIO, bytes([
            (FIRST if k == 0 else 0) | (LAST if k == len(pieces) - 1 else 0)])
            + (bytes([TIMINGS.index(u.timing)]) if k == 0 else b"") + piece)
            for k, piece in enumerate(pieces))

    def end(self) -> bytes:
        return self._packet(END, b"")


@dataclass
class StreamReader:
    """Packets in, (header, utterance) out. Utterances before the first header, damaged
    packets and undecodable payloads are dropped with a logged reason."""

    packets: PacketReader = field(default_factory=PacketReader)  # strict on a TCP link
    header: Header | None = None
    ended: bool = False
    dropped: int = 0  # packets that checked out but could not be used
    _seq: int | None = None
    _refused: str = ""  # why the last header packet was refused, if it was
    _audio: bytearray | None = None  # the recorded audio of the next utterance, so far
    _timing: str = ""
    _whole: bool = False  # its last piece is in

    def feed(self, data: bytes) -> list[tuple[Header, Performance]]:
        return self._take(self.packets.feed(data))

    def finish(self) -> list[tuple[Header, Performance]]:
        return self._take(self.packets.finish())

    def _take(self, packets: list[Packet]) -> list[tuple[Header, Performance]]:
        out = []
        for p in packets:
            starts = p.type == HEADER and p.seq == 0  # a new stream (a relay's next publisher)
            if self._seq is not None and p.seq != (self._seq + 1) % 256 and not starts:
                log.warning("stream: %d packet(s) lost before packet %d",
                            (p.seq - self._seq - 1) % 256, p.seq)
            self._seq = p.seq
            if p.type == END:
                self.ended = True
            elif p.type == HEADER:
                try:
                    self.header, self._refused = Header.unpack(p.payload), ""
                except Exception as exc:  # noqa: BLE001 - any packet is refused, never raised
                    self.header, self._refused = None, _why(exc)
                    self._drop(f"a header packet: {_why(exc)}")
            elif self.header is None:
                self._drop(f"an utterance of a stream whose header was refused ({self._refused})"
                           if self._refused else "an utterance before any header (joined "
                           "mid-stream)")
            elif p.type == AUDIO:
                self._take_audio(p.payload)
            else:
                try:
                    out.append((self.header, self._utterance(p.payload)))
                except Exception as exc:  # noqa: BLE001 - any packet is refused, never raised
                    self._drop(f"undecodable utterance packet: {_why(exc)}")
        return out

    def _take_audio(self, piece: bytes) -> None:
        flags, data = (piece[0], piece[1:]) if piece else (0, b"")
        if flags & FIRST:
            if not data or data[0] >= len(TIMINGS):
                self._drop("a malformed audio packet")
                return
            self._audio, self._timing, self._whole = bytearray(), TIMINGS[data[0]], False
            data = data[1:]
        if self._audio is None:
            self._drop("audio without its start (joined mid-utterance)")
        elif len(self._audio) + len(data) > MAX_AUDIO_BYTES:
            self._audio = None
            self._drop(f"an utterance's audio over {MAX_AUDIO_BYTES:,} bytes")
        else:
            self._audio += data
            self._whole = bool(flags & LAST)

    def _utterance(self, payload: bytes) -> Performance:
        """The utterance, with its recorded audio when the stream carries it."""
        with using(self.header.library()):  # its expressions are the header's
            u = self._decoded(payload)
        if not self.header.recorded:
            return u
        coded, self._audio = self._audio, None
        if coded is None:
            raise CodingError("a recorded utterance whose audio was lost")
        if not self._whole:
            log.warning("stream: part of an utterance's audio was lost; silence there")
        return replace(u, timing=self._timing,
                       audio=audio.decode(bytes(coded), u.sample_rate, u.samples))

    def _decoded(self, payload: bytes) -> Performance:
        """The utterance in the first of the header's layouts that decodes it whole (an old
        stream's layout is not always told by its header: a wrong one fails its checks)."""
        h = self.header
        for name in h.layouts[:-1]:
            try:
                return decode_utterance(payload, h.sample_rate, h.ipa, LAYOUTS[name])
            except CodingError:
                pass  # the next one, then
        return decode_utterance(payload, h.sample_rate, h.ipa, LAYOUTS[h.layouts[-1]])

    def _drop(self, why: str) -> None:
        self.dropped += 1
        log.warning("stream: dropped %s", why)


def _why(exc: Exception) -> str:
    """A refused packet's reason: the decoder's own words, or what else broke on it."""
    if isinstance(exc, (CodingError, SnhcError)):
        return str(exc)
    return f"it broke the decoder ({type(exc).__name__})"


def read_all(data: bytes) -> tuple[list[tuple[Header, Performance]], StreamReader]:
    """Every utterance of a whole stream (at most MAX_STREAM_BYTES, MAX_STREAM_SECONDS of
    speech in all: checked as it is read, so a hostile stream stops early)."""
    if len(data) > MAX_STREAM_BYTES:
        raise SnhcError(f"the stream is {len(data):,} bytes; at most {MAX_STREAM_BYTES:,} are "
                        "decoded at once (split it)")
    reader = StreamReader()
    got: list[tuple[Header, Performance]] = []
    seconds = 0.0
    for at in range(0, len(data), READ_CHUNK):
        for item in reader.feed(data[at:at + READ_CHUNK]):
            got.append(item)
            seconds += item[1].duration
            if seconds > MAX_STREAM_SECONDS:
                raise SnhcError(f"the stream holds more than {MAX_STREAM_SECONDS // 3600} "
                                "hour(s) of speech; decode it in parts")
    return got + reader.finish(), reader
