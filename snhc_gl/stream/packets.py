"""Self-delimiting packets: sync marker, type, sequence number, length, payload, CRC-32.

    sync  2 bytes  0xA5 0x5A
    type  1 byte   'H' stream header, 'A' recorded audio, 'U' utterance, 'E' end
    seq   1 byte   packet counter mod 256 (a gap tells the receiver a packet was lost)
    len   2 bytes  payload length, big-endian (at most MAX_PAYLOAD)
    payload
    crc   4 bytes  CRC-32 (zlib) of type, seq, len and payload, big-endian

A reader that joins mid-stream, or meets a damaged packet, scans for the next sync marker
whose packet checks out; whatever it skipped is counted, never fatal.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass

SYNC = b"\xa5\x5a"
HEADER, AUDIO, UTTERANCE, END = b"H", b"A", b"U", b"E"
TYPES = (HEADER, AUDIO, UTTERANCE, END)
MAX_PAYLOAD = 65535
_FIXED = struct.Struct(">2scBH")  # sync, type, seq, len
OVERHEAD = _FIXED.size + 4


@dataclass(frozen=True)
class Packet:
    type: bytes
    seq: int
    payload: bytes

    def pack(self) -> bytes:
        if len(self.payload) > MAX_PAYLOAD:
            raise ValueError(f"payload of {len(self.payload)} bytes; at most {MAX_PAYLOAD}")
        head = _FIXED.pack(SYNC, self.type, self.seq & 0xFF, len(self.payload))
        body = head[2:] + self.payload
        return head + self.payload + struct.pack(">I", zlib.crc32(body))


class PacketReader:
    """Turns bytes, fed in any pieces, into the valid packets they hold.

    `strict` (a TCP link, where bytes arrive intact): the first byte that is not part of a
    valid packet stops the reader for good; `broken` says why, and only the packets before
    it are returned."""

    def __init__(self, strict: bool = False) -> None:
        self.buffer = bytearray()
        self.strict = strict
        self.broken: str | None = None
        self.skipped = 0  # bytes thrown away: not inside any valid packet
        self.rejected = 0  # candidate packets that failed their check

    def feed(self, data: bytes) -> list[Packet]:
        self.buffer += data
        return self._drain(final=False)

    def finish(self) -> list[Packet]:
        """At the end of the input: the packets still buffered; the rest is skipped."""
        packets = self._drain(final=True)
        self.skipped += len(self.buffer)
        self.buffer.clear()
        return packets

    def _drain(self, final: bool) -> list[Packet]:
        out: list[Packet] = []
        buf = self.buffer
        while self.broken is None:
            at = buf.find(SYNC)
            if at < 0:  # keep a last byte that may begin a marker
                keep = 1 if buf[-1:] == SYNC[:1] else 0
                self._skip(len(buf) - keep)
                return out
            self._skip(at)
            if self.broken:
                break
            if len(buf) < _FIXED.size:
                return out  # (at the end, finish() counts the rest as skipped)
            _, kind, seq, length = _FIXED.unpack_from(buf)
            if kind not in TYPES:
                self._reject()
                continue
            end = _FIXED.size + length + 4
            if len(buf) < end:
                if final:
                    self._reject()
                    continue
                return out
            body = bytes(buf[2:_FIXED.size + length])
            (crc,) = struct.unpack_from(">I", buf, _FIXED.size + length)
            if zlib.crc32(body) != crc:
                self._reject()
                continue
            out.append(Packet(kind, seq, bytes(buf[_FIXED.size:_FIXED.size + length])))
            del buf[:end]
        return out

    def _skip(self, n: int) -> None:
        if n > 0:
            if self.strict:
                self.broken = self.broken or f"{n} stray bytes where a packet should begin"
                return
            del self.buffer[:n]
            self.skipped += n

    def _reject(self) -> None:
        """A false or damaged packet at the front: step past its sync marker's first byte."""
        self.rejected += 1
        if self.strict:
            self.broken = "a damaged or unknown packet"
        else:
            self._skip(1)

    @property
    def pending(self) -> int:
        """Bytes held for a packet not complete yet."""
        return len(self.buffer)
