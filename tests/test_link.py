"""The live link on loopback: send, receive and the relay, with peers that leave or lie."""

import asyncio
import json
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

from snhc_gl import pipeline
from snhc_gl.engine import request
from snhc_gl.app.cli import main
from snhc_gl.engine import SayOptions
from snhc_gl.face.sources import load_face
from snhc_gl.stream import link, relay as relay_module, session
from snhc_gl.stream.packets import PacketReader

pytestmark = pytest.mark.process

LINES = ["Hello everyone.", "[joy] It is good to see you.", "Let us begin."]


@pytest.fixture(scope="module")
def stream():
    """A short stream as the packets a sender writes: header, three utterances, end."""
    writer = session.StreamWriter(request.stream_header(load_face(None),
                                                         SayOptions()))
    chunks = [writer.header_packet()]
    for i, line in enumerate(LINES):
        chunks.append(writer.utterance(pipeline.perform(line, SayOptions(seed=i))))
    chunks.append(writer.end())
    return chunks


class RelayThread:
    def __init__(self, once=True, key=None):
        self.relay = relay_module.Relay(once, key=key)
        self.address = None
        ready = threading.Event()

        def bound(address):
            self.address = address
            ready.set()
        self.thread = threading.Thread(
            target=lambda: asyncio.run(self.relay.serve(("127.0.0.1", 0), bound)), daemon=True)
        self.thread.start()
        assert ready.wait(5)

    def wait_for_subscribers(self, n):
        deadline = time.time() + 5
        while len(self.relay.subscribers) < n:
            assert time.time() < deadline, "subscribers did not register"
            time.sleep(0.01)


def read_to_end(sock, limit=None):
    """What a subscriber gets up to its stream's end packet (or the relay closing), or (with
    `limit`) the first `limit` packets."""
    sock.settimeout(10)
    data, reader, count = b"", PacketReader(), 0
    while True:
        chunk = sock.recv(4096)
        if not chunk:
            return data
        data += chunk
        got = reader.feed(chunk)
        count += len(got)
        if (limit is not None and count >= limit) or any(p.type == b"E" for p in got):
            return data


def publish(address, chunks, pause=0.0, between=None):
    with socket.create_connection(address) as pub:
        for i, c in enumerate(chunks):
            pub.sendall(c)
            if between is not None:
                between(i)
            time.sleep(pause)


def test_relay_fans_out_and_a_subscriber_that_leaves_harms_nobody(stream):
    relay = RelayThread()
    subs = [link.subscribe(relay.address) for _ in range(3)]
    relay.wait_for_subscribers(3)
    results = {}

    def collect(i):
        results[i] = read_to_end(subs[i], limit=2 if i == 1 else None)
        if i == 1:
            subs[1].close()  # this one goes away after the first utterance
    threads = [threading.Thread(target=collect, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    publish(relay.address, stream, pause=0.1)
    for t in threads:
        t.join(15)
    relay.thread.join(15)
    whole = b"".join(stream)
    assert results[0] == whole and results[2] == whole
    assert whole.startswith(results[1]) and len(results[1]) < len(whole)
    assert not relay.thread.is_alive()


def test_a_late_subscriber_gets_the_header_then_the_next_utterance(stream):
    relay = RelayThread()
    early = link.subscribe(relay.address)
    relay.wait_for_subscribers(1)
    got = {}
    t0 = threading.Thread(target=lambda: got.setdefault("early", read_to_end(early)))
    t0.start()

    def join_late(i):
        if i == 1:  # after the header and the first utterance
            got["late_sock"] = link.subscribe(relay.address)
            relay.wait_for_subscribers(2)
            threading.Thread(target=lambda: got.setdefault(
                "late", read_to_end(got["late_sock"]))).start()
    publish(relay.address, stream, pause=0.05, between=join_late)
    relay.thread.join(15)
    t0.join(5)
    deadline = time.time() + 5
    while "late" not in got and time.time() < deadline:
        time.sleep(0.01)
    assert got["early"] == b"".join(stream)
    assert got["late"] == stream[0] + b"".join(stream[2:])
    decoded, _ = session.read_all(got["late"])
    assert [u.text for _, u in decoded] == ["It is good to see you", "Let us begin"]


def test_hostile_peers_are_cut_off_and_the_stream_goes_on(stream, caplog):
    relay = RelayThread()
    good = link.subscribe(relay.address)
    chatty = link.subscribe(relay.address)
    relay.wait_for_subscribers(2)
    got = {}
    t = threading.Thread(target=lambda: got.setdefault("good", read_to_end(good)))
    t.start()
    chatty.sendall(b"let me in")  # a subscriber has nothing to say
    with socket.create_connection(relay.address) as junk:  # neither stream nor hello
        junk.sendall(b"GET / HTTP/1.1\r\n\r\n")
        junk.settimeout(5)
        assert junk.recv(100) == b""  # closed on it
    with socket.create_connection(relay.address) as pub:
        pub.sendall(stream[0] + stream[1])
        time.sleep(0.2)
        damaged = bytearray(stream[2])
        damaged[12] ^= 0xFF
        pub.sendall(bytes(damaged) + stream[3])  # a bad packet: the publisher is cut off
        pub.settimeout(5)
        assert pub.recv(100) == b""
    relay.thread.join(15)
    t.join(5)
    packets = PacketReader().feed(got["good"])
    assert [p.type for p in packets] == [b"H", b"U", b"E"]  # what came intact, then an end
    assert got["good"].startswith(stream[0] + stream[1])
    log = caplog.text
    assert "a subscriber sent data" in log and "malformed stream" in log
    assert "neither a stream nor a subscription" in log


def test_a_second_publisher_is_refused_while_one_is_sending(stream, caplog):
    relay = RelayThread()
    first = socket.create_connection(relay.address)
    first.sendall(stream[0])
    time.sleep(0.2)
    with socket.create_connection(relay.address) as second:
        second.sendall(stream[0])
        second.settimeout(5)
        assert second.recv(10) == b""
    first.sendall(b"".join(stream[1:]))
    first.close()
    relay.thread.join(15)
    assert "another publisher" in caplog.text


# ---- the commands, as separate processes ------------------------------------------------

def spawn(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "snhc_gl.app.cli", *args],
                            stderr=subprocess.PIPE, text=True, **kw)


def announced_port(proc, pattern=r"listening on [\d.]+:(\d+)"):
    line = proc.stderr.readline()
    m = re.search(pattern, line)
    assert m, line
    return int(m.group(1))


def wait_for(path, proc=None, timeout=120):
    deadline = time.time() + timeout
    while not path.exists():
        assert time.time() < deadline, f"{path} never came"
        assert proc is None or proc.poll() is None, proc.stderr.read()
        time.sleep(0.05)


SMALL = ["--size", "128x150"]


def test_the_receiver_renders_the_first_utterance_before_the_sender_is_done(tmp_path):
    (tmp_path / "0007.mp4").write_bytes(b"an earlier session's")
    rcv = spawn("receive", "--listen", "127.0.0.1:0", "-o", str(tmp_path), "--trace", *SMALL)
    port = announced_port(rcv)
    snd = spawn("send", "--to", f"127.0.0.1:{port}", "-f", "-", stdin=subprocess.PIPE)
    snd.stdin.write(LINES[0] + "\n")
    snd.stdin.flush()
    wait_for(tmp_path / "0008.mp4", rcv)  # rendered while the sender still waits for input
    assert snd.poll() is None
    snd.stdin.write("\n" + LINES[1] + "\n")
    snd.stdin.close()
    assert snd.wait(60) == 0 and rcv.wait(120) == 0
    assert sorted(p.name for p in tmp_path.glob("*.mp4")) == ["0007.mp4", "0008.mp4",
                                                                "0009.mp4"]
    assert (tmp_path / "0007.mp4").read_bytes() == b"an earlier session's"  # kept
    # what the receiver drew is what `say` draws for that line and seed
    trace = json.loads((tmp_path / "0009.json").read_text())
    assert main(["say", LINES[1], "--seed", "1", "--trace", str(tmp_path / "say.json"),
                 *SMALL]) == 0
    assert trace == json.loads((tmp_path / "say.json").read_text())
    err = rcv.stderr.read()
    assert "received 2 utterance(s); end of stream" in err and "Traceback" not in err


def test_three_receivers_through_a_relay_one_killed_mid_stream(tmp_path):
    relay = spawn("relay", "--listen", "127.0.0.1:0", "--once")
    port = announced_port(relay)
    dirs = [tmp_path / f"r{i}" for i in range(3)]
    receivers = []
    for d in dirs:
        d.mkdir()
        receivers.append(spawn("receive", "--from", f"127.0.0.1:{port}", "-o", str(d),
                               "--trace", *SMALL))
    for _ in range(3):  # each subscription is announced by the relay
        assert "joined" in relay.stderr.readline()
    snd = spawn("send", "--to", f"127.0.0.1:{port}", "-f", "-", stdin=subprocess.PIPE)
    snd.stdin.write(LINES[0] + "\n")
    snd.stdin.flush()
    wait_for(dirs[1] / "0001.mp4", receivers[1])
    receivers[1].send_signal(signal.SIGKILL)
    receivers[1].wait(10)
    snd.stdin.write("\n".join(LINES[1:]) + "\n")
    snd.stdin.close()
    assert snd.wait(60) == 0
    for i in (0, 2):
        assert receivers[i].wait(120) == 0, receivers[i].stderr.read()
    assert relay.wait(30) == 0
    names = ["0001.json", "0002.json", "0003.json"]
    for name in names:
        a, b = (json.loads((d / name).read_text()) for d in (dirs[0], dirs[2]))
        assert a == b and a["frames"]
    assert not (dirs[1] / "0003.mp4").exists()
    relay_log = relay.stderr.read()
    assert relay_log.count("has the whole stream") == 2


@pytest.mark.parametrize("args,message", [
    (["send", "--to", "127.0.0.1:{port}", "hello"], "cannot connect"),
    (["send", "--to", "nowhere", "hello"], "HOST:PORT"),
    (["send", "--to", "127.0.0.1:{port}"], "no text"),
    (["send", "--to", "127.0.0.1:{port}", "hello", "   "], "no words"),
    (["send", "--to", "127.0.0.1:{port}", "hello", "--fps", "500"], "out of range"),
    (["send", "--to", "127.0.0.1:{port}", "-f", "{d}/missing.txt"], "cannot read"),
    (["receive", "--listen", "0"], "needs an output"),
    (["receive", "--listen", "0", "-o", "{d}/missing"], "not a folder"),
    (["receive", "--from", "127.0.0.1:{port}", "-o", "{d}"], "cannot connect"),
    (["relay", "--listen", "127.0.0.1:99999"], "HOST:PORT"),
])
def test_link_commands_reject_bad_input_in_one_line(tmp_path, capsys, args, message):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code = main([a.format(d=tmp_path, port=port) for a in args])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and message in err, err


def test_a_listening_receiver_drops_a_junk_peer_and_takes_the_real_sender(tmp_path, stream):
    rcv = spawn("receive", "--listen", "127.0.0.1:0", "-o", str(tmp_path), *SMALL)
    port = announced_port(rcv)
    with socket.create_connection(("127.0.0.1", port)) as s:
        s.sendall(b"\xa5\x5aU\x00\x00\x05hello-and-no-checksum" * 3)
        s.settimeout(10)
        assert s.recv(10) == b""  # hung up on
    publish(("127.0.0.1", port), [stream[0], stream[1], stream[-1]])
    assert rcv.wait(120) == 0
    err = rcv.stderr.read()
    assert "malformed stream" in err and "received 1 utterance(s); end of stream" in err
    assert "Traceback" not in err and [p.name for p in tmp_path.iterdir()] == ["0001.mp4"]


def test_a_silent_first_connection_does_not_keep_the_sender_out(stream, monkeypatch):
    monkeypatch.setattr(link, "HELLO_TIMEOUT", 0.5)
    bound = threading.Event()
    where = {}

    def ready(address):
        where["address"] = address
        bound.set()
    got = {}
    t = threading.Thread(target=lambda: got.setdefault(
        "conn", link.accept_stream(("127.0.0.1", 0), ready, timeout=20)))
    t.start()
    assert bound.wait(5)
    silent = socket.create_connection(where["address"])
    time.sleep(0.1)
    real = socket.create_connection(where["address"])
    real.sendall(stream[0])
    t.join(10)
    conn, first = got["conn"]
    assert first == stream[0]
    conn.close()
    real.close()
    silent.close()


def _subscriber(relay):
    sock = link.subscribe(relay.address)
    got = {}
    t = threading.Thread(target=lambda: got.setdefault("data", read_to_end(sock)))  # to E
    t.start()
    return t, got


def test_a_junk_publisher_ends_nobody_s_stream(stream, caplog):
    relay = RelayThread(once=False)
    t, got = _subscriber(relay)
    relay.wait_for_subscribers(1)
    with socket.create_connection(relay.address) as junk:
        junk.sendall(b"\xa5\x5a" + b"junk" * 20)
        junk.settimeout(5)
        assert junk.recv(10) == b""
    publish(relay.address, [stream[0], stream[1], stream[-1]])
    t.join(15)
    assert [p.type for p in PacketReader().feed(got["data"])] == [b"H", b"U", b"E"]
    assert got["data"] == stream[0] + stream[1] + stream[-1]


def test_a_silent_publisher_is_replaced_by_the_next_one(stream, caplog, monkeypatch):
    monkeypatch.setattr(link, "PACKET_TIMEOUT", 0.5)
    relay = RelayThread(once=False)
    t, got = _subscriber(relay)
    relay.wait_for_subscribers(1)
    squatter = socket.create_connection(relay.address)
    squatter.sendall(stream[0])  # a header, then nothing
    time.sleep(0.8)
    publish(relay.address, [stream[0], stream[1], stream[-1]])
    t.join(15)
    packets = PacketReader().feed(got["data"])
    assert [p.type for p in packets] == [b"H", b"H", b"U", b"E"]  # the squatter's header, ours
    assert got["data"] == stream[0] + stream[0] + stream[1] + stream[-1]
    assert "replaced publisher" in caplog.text
    squatter.settimeout(5)
    assert squatter.recv(10) == b""
    squatter.close()


def test_a_drip_fed_packet_is_cut_off_at_the_packet_timeout(stream, caplog, monkeypatch):
    monkeypatch.setattr(link, "PACKET_TIMEOUT", 1.0)
    relay = RelayThread()
    started = time.time()
    with socket.create_connection(relay.address) as pub:
        pub.sendall(stream[0])
        with pytest.raises(OSError):
            for byte in stream[1]:  # a byte every 0.2 s: each read is quick, the packet not
                pub.sendall(bytes([byte]))
                time.sleep(0.2)
                assert time.time() - started < 10, "still connected"
    relay.thread.join(10)
    assert "timed out waiting for it" in caplog.text


def test_an_utterance_for_another_face_is_skipped_not_fatal(stream, tmp_path, caplog):
    from snhc_gl.stream.header import Header
    header = Header.unpack(PacketReader().feed(stream[0])[0].payload)
    writer = session.StreamWriter(Header(header.fps, b"\x00" * 8, header.rate_wpm,
                                         header.pitch, header.language, header.sample_rate))
    foreign = writer.header_packet() + writer.utterance(
        pipeline.perform(LINES[0], SayOptions()))
    ours, theirs = socket.socketpair()
    theirs.sendall(foreign + stream[0] + stream[1] + stream[-1])
    theirs.close()
    from snhc_gl.engine.request import Look
    opts = SayOptions(look=Look(size=(128, 150)))
    got = pipeline.receive(ours, tmp_path, opts)
    assert got.utterances == 2 and got.reason == link.END_OF_STREAM
    assert [p.name for p in tmp_path.iterdir()] == ["0001.mp4"]
    assert "skipped an utterance" in caplog.text and "made for face" in caplog.text


def test_encode_to_stdout_decodes_from_stdin(tmp_path):
    enc = subprocess.run([sys.executable, "-m", "snhc_gl.app.cli", "encode", "Hi there.", "-o", "-"],
                         capture_output=True, timeout=60)
    assert enc.returncode == 0 and enc.stdout[:2] == b"\xa5\x5a"
    dec = subprocess.run([sys.executable, "-m", "snhc_gl.app.cli", "decode", "-", "--wav",
                          str(tmp_path / "x.wav")], input=enc.stdout, capture_output=True,
                         timeout=60)
    assert dec.returncode == 0 and (tmp_path / "x.wav").stat().st_size > 10000


def test_a_publisher_that_stalls_inside_a_packet_is_timed_out(stream, caplog, monkeypatch):
    monkeypatch.setattr(link, "PACKET_TIMEOUT", 0.5)
    relay = RelayThread()
    with socket.create_connection(relay.address) as pub:
        pub.sendall(stream[0] + stream[1][:7])  # a header, then half a packet
        pub.settimeout(5)
        assert pub.recv(10) == b""
    relay.thread.join(10)
    assert "timed out waiting for it" in caplog.text


OTHER_LANGUAGES = [("ru", "Привет, как дела?"), ("de", "Grüß Gott, meine Damen."),
                   ("cmn", "你好，我们开始吧。"), ("ar", "مرحبا بكم جميعا.")]


def test_texts_in_other_languages_go_through_a_relay_as_say_draws_them(tmp_path):
    """send once checked every text with the US-English front end (Russian: "no words",
    German lost its ß); each language's own front end reads it now."""
    relay = spawn("relay", "--listen", "127.0.0.1:0")
    port = announced_port(relay)
    rcv = spawn("receive", "--from", f"127.0.0.1:{port}", "-o", str(tmp_path), "--trace",
                *SMALL)
    assert "joined" in relay.stderr.readline()
    for k, (lang, text) in enumerate(OTHER_LANGUAGES):
        snd = spawn("send", "--to", f"127.0.0.1:{port}", "--lang", lang, "--seed", str(k),
                    text)
        assert snd.wait(120) == 0, snd.stderr.read()
        wait_for(tmp_path / f"{k + 1:04d}.json", rcv)
    rcv.terminate()
    relay.terminate()
    for k, (lang, text) in enumerate(OTHER_LANGUAGES):
        assert main(["say", "--lang", lang, text, "--seed", str(k), "--trace",
                     str(tmp_path / "say.json"), *SMALL]) == 0
        said = json.loads((tmp_path / "say.json").read_text())
        got = json.loads((tmp_path / f"{k + 1:04d}.json").read_text())
        assert got == said and got["language"] == lang
    rcv.wait(10)
    relay.wait(10)
