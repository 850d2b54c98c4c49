"""The relay: an asyncio server that fans one publisher's stream out to any number of
subscribing receivers (`snhc-gl relay`); docs/stream.md section 5 has the rules.

A connection says what it is by its first bytes: a publisher's stream starts with a
packet's sync marker (or, to a relay with a key, with `SNHC-PUBLISH KEY`), a subscriber
sends SUBSCRIBE. The link's bounds (link.py) hold here too: a first line within
HELLO_TIMEOUT, a packet whole within PACKET_TIMEOUT of its first byte, a subscriber at most
QUEUE_PACKETS behind.
"""

from __future__ import annotations

import asyncio
import hmac
import ipaddress
import logging
from collections.abc import Callable

from ..core.errors import SnhcError
from . import link
from .link import LinkError, PUBLISH, SUBSCRIBE, _Deadline, _check, publish_line
from .packets import END, HEADER, Packet, PacketReader, SYNC

log = logging.getLogger("snhc_gl")


class Relay:
    """An asyncio server that forwards one publisher's packets to every subscriber.

    The last header packet is kept and sent first to whoever subscribes later, so a late
    joiner starts at the next utterance. A subscriber that falls QUEUE_PACKETS behind, or
    that sends anything, is dropped; a publisher sending what is not a stream is cut off.
    With a `key`, only a publisher that says it first (`SNHC-PUBLISH KEY`, compared in
    constant time) is admitted; without one, only publishers on this machine (loopback).
    A lasting relay keeps its subscribers from one publisher's stream to the next (each
    ends with its end packet); with `once` the first stream's end ends the relay.
    """

    def __init__(self, once: bool = False, say: Callable[[str], None] = lambda m: None,
                 key: str | None = None):
        self.once, self.say = once, say
        self.key = None if key is None else publish_line(key)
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
                await asyncio.wait_for(self._ends_written(), link.WRITE_TIMEOUT * 2)
            except asyncio.TimeoutError:
                log.warning("relay: closing with subscribers still behind")

    async def _ends_written(self) -> None:
        """Until every subscriber sent the end packet has written it (and left)."""
        while self.ending & self.subscribers.keys():
            await asyncio.sleep(0.05)

    async def _client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter):
        address = writer.get_extra_info("peername")[:2]
        peer = "%s:%s" % address
        try:
            first = await asyncio.wait_for(reader.readexactly(len(SYNC)), link.HELLO_TIMEOUT)
            if first == SYNC:
                if self.key is not None:
                    raise LinkError("this relay admits publishers with its key only "
                                    "(send --key)")
                if not _loopback(address[0]):
                    raise LinkError("a relay without --publish-key admits publishers on "
                                    "this machine only")
                await self._publisher(first, reader, peer)
            elif first == SUBSCRIBE[:len(SYNC)]:
                line = first + await asyncio.wait_for(self._line(reader), link.HELLO_TIMEOUT)
                if line == SUBSCRIBE:
                    await self._subscriber(reader, writer, peer)
                elif not line.startswith(PUBLISH):
                    raise LinkError("not a subscription request")
                elif self.key is None or not hmac.compare_digest(line, self.key):
                    raise LinkError("a publisher with a wrong key" if self.key else
                                    "a publisher key, and this relay has none")
                else:
                    sync = await asyncio.wait_for(reader.readexactly(len(SYNC)),
                                                  link.HELLO_TIMEOUT)
                    if sync != SYNC:
                        raise LinkError("a publisher's key not followed by a stream")
                    await self._publisher(sync, reader, peer)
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

    @staticmethod
    async def _line(reader: asyncio.StreamReader) -> bytes:
        """The rest of a first line (a subscription or a publisher's key), bounded."""
        try:
            return await reader.readuntil(b"\n")
        except asyncio.LimitOverrunError:
            raise LinkError("a first line too long") from None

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
            if loop.time() - self.last_packet_at < link.PACKET_TIMEOUT:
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
                            peer, link.QUEUE_PACKETS)

    async def _subscriber(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter,
                          peer: str) -> None:
        queue: asyncio.Queue = asyncio.Queue(link.QUEUE_PACKETS)
        if self.header is not None and self.publisher is not None:
            queue.put_nowait((HEADER, self.header))
        self.subscribers[queue] = peer
        self.say(f"subscriber {peer} joined ({len(self.subscribers)} listening)")
        listen = asyncio.ensure_future(reader.read(1))  # a subscriber has nothing to say
        try:
            while queue in self.subscribers:
                get = asyncio.ensure_future(queue.get())
                done, _ = await asyncio.wait({get, listen}, timeout=link.IDLE_TIMEOUT,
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
                await asyncio.wait_for(writer.drain(), link.WRITE_TIMEOUT)
                if kind == END and self.once:
                    self.say(f"subscriber {peer} has the whole stream")
                    break
        finally:
            listen.cancel()
            self.subscribers.pop(queue, None)


def _loopback(host: str) -> bool:
    ip = ipaddress.ip_address(host.split("%")[0])
    return (getattr(ip, "ipv4_mapped", None) or ip).is_loopback


async def _packets(reader: asyncio.StreamReader, packets: PacketReader, data: bytes):
    """The packets a peer sends, each whole within PACKET_TIMEOUT of its first byte (however
    slowly it drips), with up to IDLE_TIMEOUT of quiet between them; LinkError on junk."""
    deadline = _Deadline(asyncio.get_running_loop().time, link.IDLE_TIMEOUT)
    while True:
        got = packets.feed(data)
        for p in got:  # what came whole before any junk still counts
            yield p
        _check(packets)
        wait = deadline.wait(bool(got), bool(packets.pending))
        data = await asyncio.wait_for(reader.read(link.READ_SIZE), wait)
        if not data:
            raise LinkError("the publisher left without an end packet")


def run_relay(address: tuple[str, int], once: bool, say: Callable[[str], None],
              ready=None, key: str | None = None) -> None:
    relay = Relay(once, say, key)
    try:
        asyncio.run(relay.serve(address, ready))
    except OSError as exc:
        raise SnhcError(f"the relay cannot listen on {address[0]}:{address[1]}: "
                        f"{exc.strerror or exc}") from None

