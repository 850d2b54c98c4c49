"""The live link: streams over TCP. A sender connects to a receiver, or to a relay that fans
the stream out to any number of subscribing receivers.

A connection to a relay says what it is by its first bytes: a publisher's stream starts
with a packet's sync marker, a subscriber sends SUBSCRIBE. TCP delivers bytes intact, so a
peer whose bytes are not valid packets is broken or hostile: its connection is closed with
the reason logged, and nobody else notices. Every read has a timeout and a size bound: a
packet once begun must be complete within PACKET_TIMEOUT of its first byte, a quiet link is
closed after IDLE_TIMEOUT, and no reader holds more than one packet's bytes. A publisher is
admitted with its header packet and holds the relay only while it speaks (docs/stream.md
section 5 has the rules).
"""

from __future__ import annotations

import logging
import socket
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from ..core.errors import SnhcError
from ..core.performance import Performance
from .header import Header
from .packets import HEADER, PacketReader
from .session import StreamReader

log = logging.getLogger("snhc_gl")

SUBSCRIBE = b"SNHC-SUBSCRIBE\n"
PUBLISH = b"SNHC-PUBLISH "  # then the relay's publisher key and a newline, then the stream
MAX_KEY_BYTES = 256
CONNECT_TIMEOUT = 10.0
HELLO_TIMEOUT = 10.0  # for a new connection's first bytes
PACKET_TIMEOUT = 10.0  # for the rest of a packet once its first bytes have come
IDLE_TIMEOUT = 3600.0  # for a link with nothing to say (a sender may pause for a while)
WRITE_TIMEOUT = 10.0  # for a subscriber to take what it was sent
QUEUE_PACKETS = 256  # a subscriber this many packets behind is dropped
READ_SIZE = 4096


def parse_address(text: str, default_host: str = "127.0.0.1") -> tuple[str, int]:
    """'HOST:PORT' or 'PORT' -> (host, port); SnhcError if it is neither."""
    host, _, port = text.rpartition(":")
    try:
        number = int(port)
    except ValueError:
        number = -1
    if not 0 <= number <= 65535:
        raise SnhcError(f"{text!r} is not HOST:PORT or PORT (a port is 0-65535)")
    return host.strip("[]") or default_host, number


class LinkError(Exception):
    """Why a connection is being closed."""


def _check(reader: PacketReader) -> None:
    if reader.broken:
        raise LinkError(f"malformed stream: {reader.broken}")


# ---- sending -----------------------------------------------------------------------------

def send(address: tuple[str, int], header_packet: bytes,
         utterances: Iterable[bytes], key: str | None = None) -> int:
    """Connect and send the header, each utterance's packets as it is ready, then the end
    packet (the last item of `utterances`); `key`: a relay's publisher key, said first.
    Returns the bytes sent."""
    try:
        sock = socket.create_connection(address, timeout=CONNECT_TIMEOUT)
    except OSError as exc:
        raise SnhcError(f"cannot connect to {address[0]}:{address[1]}: "
                        f"{exc.strerror or exc}; is a receiver or relay listening there?") \
            from None
    sent = 0
    with sock:
        try:
            if key is not None:
                sock.sendall(publish_line(key))
            sock.sendall(header_packet)
            sent += len(header_packet)
            for data in utterances:
                sock.sendall(data)
                sent += len(data)
            sock.shutdown(socket.SHUT_WR)
        except OSError as exc:
            raise SnhcError(f"the link to {address[0]}:{address[1]} broke: "
                            f"{exc.strerror or exc}") from None
    return sent


def publish_line(key: str) -> bytes:
    """What a publisher says before its stream to a relay that asks for a key."""
    data = key.encode("utf-8")
    if not data or len(data) > MAX_KEY_BYTES or b"\n" in data:
        raise SnhcError(f"a publisher key is 1-{MAX_KEY_BYTES} bytes on one line")
    return PUBLISH + data + b"\n"


# ---- receiving ---------------------------------------------------------------------------

END_OF_STREAM = "end of stream"


@dataclass
class Received:
    utterances: int = 0
    reason: str = END_OF_STREAM  # or why the link ended early


class _Deadline:
    """When the next read must come: a packet must be whole within PACKET_TIMEOUT of its
    first byte (however slowly it drips), and `idle` may pass between packets."""

    def __init__(self, clock: Callable[[], float], idle: float) -> None:
        self.clock, self.idle, self.at = clock, idle, None

    def wait(self, completed: bool, pending: bool) -> float:
        if completed or not pending:
            self.at = None
        if pending and self.at is None:
            self.at = self.clock() + PACKET_TIMEOUT
        return self.idle if self.at is None else max(self.at - self.clock(), 0.0)


def receive(sock: socket.socket, on_utterance: Callable[[Header, Performance], None],
            idle_timeout: float = IDLE_TIMEOUT, first: bytes = b"",
            follow: bool = False) -> Received:
    """Read a stream from a connected socket (`first`: bytes already read from it), calling
    `on_utterance` for each utterance as soon as its packet is in, until the end packet or
    the peer closes. `follow` (a relay's subscriber): an end packet ends one publisher's
    stream, and the next publisher's is read on, until the relay closes."""
    stream = StreamReader(PacketReader(strict=True))
    deadline = _Deadline(time.monotonic, idle_timeout)
    got = Received()
    data, completed = first, False
    with sock:
        while not stream.ended:
            if data:
                before = stream.packets.pending
                items = stream.feed(data)
                completed = stream.packets.pending < before + len(data)  # a packet ended
                try:
                    _check(stream.packets)
                except LinkError as exc:
                    got.reason = str(exc)
                    break
                for header, utterance in items:
                    got.utterances += 1
                    on_utterance(header, utterance)
                if stream.ended and not follow:
                    break
                if stream.ended:  # the next publisher starts with its own header
                    stream.ended, stream.header = False, None
            sock.settimeout(deadline.wait(completed, bool(stream.packets.pending)))
            try:
                data = sock.recv(READ_SIZE)
            except TimeoutError:
                got.reason = "timed out waiting for the sender"
                break
            except OSError as exc:
                got.reason = f"connection lost: {exc.strerror or exc}"
                break
            if not data:
                if stream.packets.pending:
                    got.reason = "connection closed inside a packet"
                elif stream.header is None and not (follow and got.utterances):
                    got.reason = "connection closed before any stream header"
                break
    return got


def accept_stream(address: tuple[str, int], ready: Callable[[tuple[str, int]], None],
                  timeout: float = IDLE_TIMEOUT) -> tuple[socket.socket, bytes]:
    """Listen on `address`, tell `ready` the address bound, and return the first connection
    that starts a stream (a whole header packet within HELLO_TIMEOUT) with the bytes read
    from it. A peer that is silent or sends anything else is closed and listening goes on."""
    with socket.create_server(address) as server:
        ready(server.getsockname()[:2])
        until = time.monotonic() + timeout
        while True:
            server.settimeout(max(until - time.monotonic(), 0.001))
            try:
                conn, peer = server.accept()
            except TimeoutError:
                raise SnhcError(f"no sender connected within {timeout:g} s") from None
            try:
                return conn, _hello(conn)
            except (LinkError, OSError) as exc:
                log.warning("closed %s:%s: %s", *peer[:2], exc)
                conn.close()


def _hello(conn: socket.socket) -> bytes:
    """The bytes of a connection up to and including its first packet, a header."""
    packets, data = PacketReader(strict=True), b""
    until = time.monotonic() + HELLO_TIMEOUT
    while True:
        conn.settimeout(max(until - time.monotonic(), 0.001))
        try:
            chunk = conn.recv(READ_SIZE)
        except TimeoutError:
            raise LinkError("no stream header within "
                            f"{HELLO_TIMEOUT:g} s") from None
        if not chunk:
            raise LinkError("closed before any stream header")
        data += chunk
        got = packets.feed(chunk)
        _check(packets)
        if got:
            if got[0].type != HEADER:
                raise LinkError("a stream must start with its header")
            return data


def subscribe(address: tuple[str, int]) -> socket.socket:
    """A connection to a relay that has asked for its stream."""
    try:
        sock = socket.create_connection(address, timeout=CONNECT_TIMEOUT)
        sock.sendall(SUBSCRIBE)
    except OSError as exc:
        raise SnhcError(f"cannot connect to the relay at {address[0]}:{address[1]}: "
                        f"{exc.strerror or exc}") from None
    return sock
