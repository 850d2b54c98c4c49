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

import asyncio
import logging
import socket
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from ..errors import SnhcError
from ..performance import Performance
from .codec import Header
from .packets import END, HEADER, SYNC, Packet, PacketReader
from .session import StreamReader

log = logging.getLogger("snhc_gl")

SUBSCRIBE = b"SNHC-SUBSCRIBE\n"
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
         utterances: Iterable[bytes]) -> int:
    """Connect and send the header, each utterance's packets as it is ready, then the end
    packet (the last item of `utterances`). Returns the bytes sent."""
    try:
        sock = socket.create_connection(address, timeout=CONNECT_TIMEOUT)
    except OSError as exc:
        raise SnhcError(f"cannot connect to {address[0]}:{address[1]}: "
                        f"{exc.strerror or exc}; is a receiver or relay listening there?") \
            from None
    sent = 0
    with sock:
        try:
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
            idle_timeout: float = IDLE_TIMEOUT, first: bytes = b"") -> Received:
    """Read a stream from a connected socket (`first`: bytes already read from it), calling
    `on_utterance` for each utterance as soon as its packet is in, until the end packet or
    the peer closes."""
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
                if stream.ended:
                    break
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
                elif stream.header is None:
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


# ---- the relay ---------------------------------------------------------------------------

class Relay:
    """An asyncio server that forwards one publisher's packets to every subscriber.

    The last header packet is kept and sent first to whoever subscribes later, so a late
    joiner starts at the next utterance. A subscriber that falls QUEUE_PACKETS behind, or
    that sends anything, is dropped; a publisher sending what is not a stream is cut off.
    """

    def __init__(self, once: bool = False, say: Callable[[str], None] = lambda m: None):
        self.once, self.say = once, say
        self.subscribers: dict[asyncio.Queue, str] = {}
        self.header: bytes | None = None
        self.publisher: tuple[str, asyncio.Task] | None = None  # (peer, its task)
        self.last_packet_at = 0.0  # loop time of the publisher's last packet
        self.done = asyncio.Event()
        self.ending: set[asyncio.Queue] = set()  # the subscribers an end packet went to
        self.last_seq = 0

    async def serve(self, address: tuple[str, int], ready=None) -> None:
        server = await asyncio.start_server(self._client, *address)
        async with server:
            bound = server.sockets[0].getsockname()[:2]
            self.say(f"relay listening on {bound[0]}:{bound[1]}")
            if ready is not None:
                ready(bound)
            await self.done.wait()
            try:
                await asyncio.wait_for(self._ends_written(), WRITE_TIMEOUT * 2)
            except asyncio.TimeoutError:
                log.warning("relay: closing with subscribers still behind")

    async def _ends_written(self) -> None:
        """Until every subscriber sent the end packet has written it (and left)."""
        while self.ending & self.subscribers.keys():
            await asyncio.sleep(0.05)

    async def _client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter):
        peer = "%s:%s" % writer.get_extra_info("peername")[:2]
        try:
            first = await asyncio.wait_for(reader.readexactly(len(SYNC)), HELLO_TIMEOUT)
            if first == SYNC:
                await self._publisher(first, reader, peer)
            elif first == SUBSCRIBE[:len(SYNC)]:
                rest = await asyncio.wait_for(
                    reader.readexactly(len(SUBSCRIBE) - len(SYNC)), HELLO_TIMEOUT)
                if first + rest != SUBSCRIBE:
                    raise LinkError("not a subscription request")
                await self._subscriber(reader, writer, peer)
            else:
                raise LinkError("neither a stream nor a subscription request")
        except (LinkError, asyncio.IncompleteReadError, asyncio.TimeoutError,
                ConnectionError, StopAsyncIteration) as exc:
            reason = "timed out waiting for it" if isinstance(exc, asyncio.TimeoutError) \
                else str(exc) or type(exc).__name__
            log.warning("relay: closed %s: %s", peer, reason)
        finally:
            writer.close()
            try:
                await writer.wait_closed()
            except ConnectionError:
                pass

    async def _publisher(self, first: bytes, reader: asyncio.StreamReader, peer: str):
        """Forward a publisher's packets. It is admitted with a whole header packet; while
        another is admitted it is refused, unless that one has sent nothing for
        PACKET_TIMEOUT, which it then replaces (a silent peer cannot hold the slot). A
        publisher that breaks off or sends junk is cut off and, on a lasting relay, nobody
        else hears of it: subscribers wait for the next one."""
        packets = _packets(reader, PacketReader(strict=True), first)
        header = await packets.__anext__()
        if header.type != HEADER:
            raise LinkError("a stream must start with its header")
        loop = asyncio.get_running_loop()
        if self.publisher is not None:
            if loop.time() - self.last_packet_at < PACKET_TIMEOUT:
                raise LinkError("another publisher is already sending")
            log.warning("relay: replaced publisher %s, silent for %.0f s", self.publisher[0],
                        loop.time() - self.last_packet_at)
            self.publisher[1].cancel()
        self.publisher = (peer, asyncio.current_task())
        self.say(f"publisher {peer} connected")
        ended = False
        try:
            packet = header
            while True:
                self.last_packet_at = loop.time()
                self._broadcast(packet)
                if packet.type == END:
                    ended = True
                    break
                packet = await packets.__anext__()
        finally:
            if self.publisher is not None and self.publisher[1] is asyncio.current_task():
                self.publisher = None
                if not ended and self.once:  # the one stream is over: subscribers learn it
                    self._broadcast(Packet(END, (self.last_seq + 1) % 256, b""))
                self.say(f"publisher {peer} finished")
                if self.once:
                    self.done.set()

    def _broadcast(self, packet: Packet) -> None:
        data = packet.pack()
        self.last_seq = packet.seq
        if packet.type == HEADER:
            self.header = data
        elif packet.type == END:
            self.ending = set(self.subscribers)
        for queue, peer in list(self.subscribers.items()):
            try:
                queue.put_nowait((packet.type, data))
            except asyncio.QueueFull:
                self.subscribers.pop(queue, None)  # its writer stops at the next packet
                log.warning("relay: dropped subscriber %s: more than %d packets behind",
                            peer, QUEUE_PACKETS)

    async def _subscriber(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter,
                          peer: str) -> None:
        queue: asyncio.Queue = asyncio.Queue(QUEUE_PACKETS)
        if self.header is not None and self.publisher is not None:
            queue.put_nowait((HEADER, self.header))
        self.subscribers[queue] = peer
        self.say(f"subscriber {peer} joined ({len(self.subscribers)} listening)")
        listen = asyncio.ensure_future(reader.read(1))  # a subscriber has nothing to say
        try:
            while queue in self.subscribers:
                get = asyncio.ensure_future(queue.get())
                done, _ = await asyncio.wait({get, listen}, timeout=IDLE_TIMEOUT,
                                             return_when=asyncio.FIRST_COMPLETED)
                if listen in done:
                    get.cancel()
                    if listen.result():
                        raise LinkError("a subscriber sent data")
                    raise LinkError("the subscriber left")
                if not done:
                    get.cancel()
                    raise LinkError("idle for too long")
                kind, data = get.result()
                writer.write(data)
                await asyncio.wait_for(writer.drain(), WRITE_TIMEOUT)
                if kind == END:
                    self.say(f"subscriber {peer} has the whole stream")
                    break
        finally:
            listen.cancel()
            self.subscribers.pop(queue, None)


async def _packets(reader: asyncio.StreamReader, packets: PacketReader, data: bytes):
    """The packets a peer sends, each whole within PACKET_TIMEOUT of its first byte (however
    slowly it drips), with up to IDLE_TIMEOUT of quiet between them; LinkError on junk."""
    deadline = _Deadline(asyncio.get_running_loop().time, IDLE_TIMEOUT)
    while True:
        got = packets.feed(data)
        for p in got:  # what came whole before any junk still counts
            yield p
        _check(packets)
        wait = deadline.wait(bool(got), bool(packets.pending))
        data = await asyncio.wait_for(reader.read(READ_SIZE), wait)
        if not data:
            raise LinkError("the publisher left without an end packet")


def run_relay(address: tuple[str, int], once: bool, say: Callable[[str], None],
              ready=None) -> None:
    relay = Relay(once, say)
    try:
        asyncio.run(relay.serve(address, ready))
    except OSError as exc:
        raise SnhcError(f"the relay cannot listen on {address[0]}:{address[1]}: "
                        f"{exc.strerror or exc}") from None

