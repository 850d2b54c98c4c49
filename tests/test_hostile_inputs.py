"""Hardening, third round (issue 35, classes 3, 8, 9, 10): a sender's stream cannot kill a
receiver, a relay's subscribers or `decode`; numbers from outside are finite and bounded;
what `encode` writes, `decode` reads; the smaller ones. Each hostile input is made here,
small."""

import json
import logging
from dataclasses import replace

import pytest
from conftest import cli, one_line

from snhc_gl import pipeline
from snhc_gl.app.cli import main
from snhc_gl.core.performance import Nod
from snhc_gl.engine import SayOptions, request
from snhc_gl.face.sources import load_face
from snhc_gl.stream import header, session
from snhc_gl.stream.arith import CodingError

SMALL = ["--size", "128x150"]


@pytest.fixture(scope="module")
def good():
    """A sender's header and two utterances, the first with a gesture of 0 ms."""
    head = request.stream_header(load_face(None), SayOptions())
    first = pipeline.perform("Nod now.", SayOptions(seed=3))
    nod = Nod(first.gestures.nods[0].start if first.gestures.nods else 0.1, 0.0, 2.0, 0.0, 0.0)
    zero = replace(first, gestures=replace(first.gestures, nods=(nod,)))
    return head, zero, pipeline.perform("Still here.", SayOptions(seed=4))


def deep_header(head):
    return replace(head, expressions='{"expressions":' + "[" * 30_000 + "]" * 30_000 + "}")


def hostile_stream(head, zero, fine) -> bytes:
    """A deep library's header, then a fine header, a 0 ms nod, a fine utterance, the end."""
    writer = session.StreamWriter(deep_header(head))
    data = writer.header_packet()
    writer.header = head
    data += writer.header_packet() + writer.utterance(zero) + writer.utterance(fine)
    return data + writer.end()


def test_a_header_nested_30000_deep_is_refused_not_a_recursion(good):
    with pytest.raises(CodingError, match="nests deeper than 32 levels"):
        header.Header.unpack(deep_header(good[0]).pack())


def test_a_stream_naming_a_voice_file_is_refused(good):
    for speaker in ("piper:/tmp/x/evil.onnx", "piper:../../evil", "piper:evil.onnx"):
        with pytest.raises(CodingError, match="never names a file"):
            header.Header.unpack(replace(good[0], voice=speaker).pack())
    assert header.Header.unpack(replace(good[0], voice="espeak:Mr serious").pack())


def test_any_packet_that_breaks_the_decoder_is_refused_with_a_warning(good, caplog):
    head, zero, fine = good
    reader = session.StreamReader()
    with caplog.at_level(logging.WARNING, logger="snhc_gl"):
        got = reader.feed(hostile_stream(head, zero, fine)) + reader.finish()
    words = [[w.text for w in u.tokens if hasattr(w, "text")] for _, u in got]
    assert words == [["Still", "here"]]
    assert reader.dropped == 2
    assert "nests deeper" in caplog.text and "a duration of 0 ms" in caplog.text


def test_decode_of_a_hostile_stream_draws_what_it_can(good, tmp_path, capsys):
    (tmp_path / "bad.snhc").write_bytes(hostile_stream(*good))
    assert main(["decode", str(tmp_path / "bad.snhc"), "--trace", str(tmp_path / "t.json"),
                 *SMALL]) == 0
    assert "Traceback" not in capsys.readouterr().err
    assert (tmp_path / "t.json").is_file()


@pytest.mark.process
def test_a_receiver_behind_a_relay_survives_a_hostile_sender(good, tmp_path):
    from test_link import announced_port, spawn
    relay = spawn("relay", "--listen", "127.0.0.1:0", "--once")
    port = announced_port(relay)
    rcv = spawn("receive", "--from", f"127.0.0.1:{port}", "-o", str(tmp_path), "--trace", *SMALL)
    try:
        assert "joined" in relay.stderr.readline()
        import socket
        with socket.create_connection(("127.0.0.1", port)) as sock:
            sock.sendall(hostile_stream(*good))
        assert rcv.wait(120) == 0
        err = rcv.stderr.read()
        assert "Traceback" not in err and "received 1 utterance(s)" in err, err
        assert [p.name for p in tmp_path.glob("*.mp4")] == ["0001.mp4"]
    finally:
        for p in (rcv, relay):
            p.kill()
            p.wait()


@pytest.mark.process
def test_what_encode_writes_decode_reads_or_encode_refuses(tmp_path):
    marks = "".join(f'<mark name="m{k}"/>' for k in range(70))
    r = cli("encode", f"<speak>One {marks} two.</speak>", "-o", tmp_path / "m.snhc")
    assert "at most 64 in a row" in one_line(r)
    assert not (tmp_path / "m.snhc").exists()
    marks = "".join(f'<mark name="m{k}"/>' for k in range(64))
    assert main(["encode", f"<speak>One {marks} two.</speak>", "-o",
                 str(tmp_path / "ok.snhc")]) == 0
    got, reader = session.read_all((tmp_path / "ok.snhc").read_bytes())
    assert len(got) == 1 and reader.dropped == 0


@pytest.mark.parametrize("ssml, message", [
    ('<prosody pitch="+99999st">hi</prosody>', "99999 is out of range; give 0-96"),
    (f'<prosody rate="{"1" * 400}%">hi</prosody>', "is not a number"),
    (f'<prosody volume="{"9" * 400}">hi</prosody>', "give one of"),
    (f'<break time="{"9" * 400}ms"/>hi', "is longer than 10 s"),
])
def test_ssml_numbers_out_of_any_range_are_one_line(tmp_path, capsys, ssml, message):
    assert main(["say", f"<speak>{ssml}</speak>", "--wav", str(tmp_path / "o.wav")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def test_say_wav_alone_draws_no_frame(tmp_path, monkeypatch):
    from snhc_gl.render import cpu, gl

    def drawn(*_):
        raise AssertionError("a frame was drawn for --wav alone")
    monkeypatch.setattr(gl.GlRenderer, "render_frame", drawn)
    monkeypatch.setattr(cpu.CpuRenderer, "render_frame", drawn)
    assert main(["say", "Only the sound.", "--wav", str(tmp_path / "a.wav"),
                 "--trace", str(tmp_path / "a.json")]) == 0
    assert (tmp_path / "a.wav").stat().st_size > 10_000
    assert json.loads((tmp_path / "a.json").read_text())["frames"]


def test_a_piper_voice_whose_sample_rate_is_no_rate_is_one_line(tmp_path):
    pytest.importorskip("piper")
    from snhc_gl.core.errors import SnhcError
    from snhc_gl.speech import piper_voice
    for k, rate in enumerate((0, -22050, 1e9, 1, "22050x", None)):
        voice = tmp_path / f"v{k}.onnx"
        voice.write_bytes(b"not a model")
        settings = {"espeak": {"voice": "en-us"}, "audio": {"sample_rate": rate},
                    "phoneme_id_map": {"_": [0]}}
        voice.with_name(voice.name + ".json").write_text(json.dumps(settings))
        with pytest.raises(SnhcError, match="sample rate .* is (out of range|not a number)"):
            piper_voice.load(voice)


def test_an_svg_whose_size_is_no_number_is_one_line(tmp_path):
    from snhc_gl.core.errors import SnhcError
    from snhc_gl.face.pictures import svg_size
    for box in ("0 0 1e400 600", "0 0 nan 600", "0 0 -5 600"):
        data = f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{box}"/>'.encode()
        with pytest.raises(SnhcError, match="width .*(out of range|not a number)"):
            svg_size(data, tmp_path / "a.svg")


def test_a_studio_message_names_no_server_path():
    from snhc_gl.app.studio_words import plain
    said = plain("no face found in /home/me/.local/state/snhc-gl/studio/uploads/235015d3.jpg; "
                 "give its points, or /tmp/snhc-gl-batch-x1/face.json")
    assert "/home" not in said and "/tmp" not in said and said.startswith("no face was found")
    said = plain("cannot read the face model /tmp/snhc-gl-batch-x1/face.json: no 'names'")
    assert "/tmp" not in said and "cannot read the face model the file" in said


@pytest.mark.cluster
def test_batch_progress_counts_refused_jobs_in_its_total(tmp_path):
    import re
    from snhc_gl.app import batch
    from snhc_gl.app.jobs import read_jobs
    rows = [{"id": "bad1", "text": "x", "rate": 5}, {"id": "bad2", "text": "x", "fps": 0},
            {"id": "ok1", "text": "One.", "size": "128x150"},
            {"id": "ok2", "text": "Two.", "size": "128x150"}]
    (tmp_path / "jobs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    said = []
    batch.run(read_jobs(tmp_path / "jobs.jsonl"), tmp_path / "out", workers=1,
              announce=said.append)
    counts = [tuple(map(int, m.groups())) for line in said
              for m in [re.search(r"\[(\d+)/(\d+) jobs", line)] if m]
    assert counts and all(done <= total == 4 for done, total in counts), said
    assert counts[-1] == (4, 4) and not any("ETA -" in line for line in said)


def test_a_stream_of_a_newer_format_says_which_snhc_gl_reads_it(good, tmp_path, capsys):
    packed = bytearray(good[0].pack())
    packed[4] = header.FORMAT_VERSION + 1
    with pytest.raises(CodingError, match=f"version {header.FORMAT_VERSION + 1}, newer than"):
        header.Header.unpack(bytes(packed))
