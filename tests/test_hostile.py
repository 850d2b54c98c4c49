"""Hardening, second round (issue 22): batch job lines that try to be options, recordings and
streams that expand, outputs that collide, peers that stay silent or publish uninvited. Each
hostile input is made here, small; each test failed before its fix."""

import json
import os
import socket
import struct
import threading
import time
import tracemalloc
import wave
from pathlib import Path

import numpy as np
import pytest

from snhc_gl.app import batch, jobs
from snhc_gl.app.jobs import read_jobs
from snhc_gl.core import files
from snhc_gl.core.errors import SnhcError
from snhc_gl.recorded import dtw, recognise
from snhc_gl.stream import audio, header
from snhc_gl.stream.arith import CodingError
from conftest import cli, one_line

pytestmark = pytest.mark.process

SMALL = "128x150"
HUMAN = Path(__file__).parent / "fixtures" / "sense_and_sensibility_0880.wav"


def write_jobs(path, rows):
    path.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")
    return path


# ---- batch: a job is data ------------------------------------------------------------------

def test_a_job_text_that_looks_like_an_option_is_spoken(tmp_path):
    planted = tmp_path / "t.json"
    rows = [{"id": "leak", "text": "--file=/etc/hostname", "speech_marks": True,
             "size": SMALL},
            {"id": "w1", "text": f"--trace={planted}", "size": SMALL}]
    for job in read_jobs(write_jobs(tmp_path / "jobs.jsonl", rows)):
        got = batch.render_job(job.text, job.request, job.outputs, {})
        assert "error" not in got, got
        if job.id == "leak":
            marks = [json.loads(line) for line in
                     got["files"]["leak.marks.jsonl"].decode().splitlines()]
            words = [m["value"].lower() for m in marks if m["type"] == "word"]
            assert words[0] == "file" and words[-1] == "hostname"  # the text, not the file
    assert not planted.exists()


def test_jobs_that_would_write_one_file_are_refused_by_line(tmp_path):
    cases = [([{"id": "batch", "text": "Hi.", "trace": True}], "the batch's record"),
             ([{"id": "a", "text": "Hi.", "cues": "json"},
               {"id": "a.cues", "text": "Hi.", "trace": True}], "line 1's job"),
             ([{"id": "Clip", "text": "Hi."}, {"id": "clip", "text": "Hi."}], "line 1's job")]
    for rows, whose in cases:
        with pytest.raises(SnhcError) as err:
            read_jobs(write_jobs(tmp_path / "jobs.jsonl", rows))
        assert f"line {len(rows)}" in str(err.value) and whose in str(err.value)


@pytest.mark.parametrize("name,content,message", [
    ("deep.jsonl", "[" * 100_000 + "]" * 100_000 + "\n", "nested too deep"),
    ("wide.csv", "id,text\nlong," + "a" * 300_000 + "\n", "200,000 characters"),
    ("huge.csv", "id,text\nlong," + "a" * 900_000 + "\n", "field larger than"),
])
def test_job_files_that_break_parsers_are_one_short_line(tmp_path, name, content, message):
    (tmp_path / name).write_text(content, encoding="utf-8")
    with pytest.raises(SnhcError) as err:
        read_jobs(tmp_path / name)
    assert message in str(err.value) and len(str(err.value)) < 400
    assert "\n" not in str(err.value)


def test_a_bad_value_fails_its_job_in_one_short_line_and_a_bom_is_no_id(tmp_path):
    rows = [{"id": "s", "text": "Hi.", "seed": "9" * 5000}, {"id": "ok", "text": "Hi."}]
    bad, good = read_jobs(write_jobs(tmp_path / "jobs.jsonl", rows))
    assert "is not a whole number" in bad.error and len(bad.error) < 300 and not good.error
    (tmp_path / "bom.csv").write_text("\ufeffid,text\nx,Hi.\n", encoding="utf-8")
    assert [j.id for j in read_jobs(tmp_path / "bom.csv")] == ["x"]  # a spreadsheet's CSV


def test_each_distinct_file_is_read_once_however_many_jobs_share_it(tmp_path):
    (tmp_path / "v.wav").write_bytes(HUMAN.read_bytes())
    rows = [{"id": f"j{k}", "audio": "v.wav"} for k in range(50)]
    got = read_jobs(write_jobs(tmp_path / "jobs.jsonl", rows))
    assert len({id(j.files["audio"]) for j in got}) == 1


def test_a_jobs_files_land_in_a_private_folder_and_are_checked(tmp_path):
    bundle = [("v.wav", b"RIFF....WAVE")]
    with pytest.raises(SnhcError, match="damaged"):
        batch._materialised("0" * 64, bundle)
    path = batch._materialised(jobs.digest(bundle), bundle)
    assert path.read_bytes() == bundle[0][1]
    assert path.parent.stat().st_uid == os.getuid()
    assert path.parent.stat().st_mode & 0o777 == 0o700  # mkdtemp's: no one else's
    assert jobs.digest(bundle) not in str(path)  # not a name another user could foresee


# ---- batch: schedulers that do not answer --------------------------------------------------

@pytest.mark.parametrize("address", ["foo", "tcp://", "inproc://x", "udp://127.0.0.1:5",
                                     "tcp://127.0.0.1:99999", "tcp://host:80/path"])
def test_a_scheduler_address_is_checked_at_once(address):
    with pytest.raises(SnhcError, match="not a Dask scheduler's address"):
        batch.scheduler_address(address)


def _server(behaviour):
    """A TCP server on loopback that accepts and then does `behaviour(conn)`."""
    s = socket.create_server(("127.0.0.1", 0))
    held = []

    def serve():
        while True:
            try:
                conn, _ = s.accept()
            except OSError:
                return
            held.append(conn)
            behaviour(conn)
    threading.Thread(target=serve, daemon=True).start()
    return s, f"tcp://127.0.0.1:{s.getsockname()[1]}"


@pytest.mark.parametrize("behaviour,message", [
    (lambda conn: None, "no Dask scheduler answered at"),  # accepts and stays silent
    (lambda conn: conn.sendall(b"HTTP/1.0 200 OK\r\n\r\n" + b"x" * 4000),
     "did not answer as a Dask scheduler"),
])
def test_a_peer_that_is_not_a_scheduler_is_one_line_within_the_deadline(
        monkeypatch, behaviour, message):
    monkeypatch.setattr(batch, "CONNECT_SECONDS", 1)
    server, address = _server(behaviour)
    t = time.monotonic()
    with pytest.raises(SnhcError, match=message):
        with batch.cluster(None, address, False):
            pass
    assert time.monotonic() - t < 10
    server.close()


def test_a_closed_port_is_said_at_once(tmp_path):
    s = socket.create_server(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now
    write_jobs(tmp_path / "jobs.jsonl", [{"id": "a", "text": "Hi."}])
    r = cli("batch", tmp_path / "jobs.jsonl", "-o", tmp_path / "out", "--scheduler",
            f"tcp://127.0.0.1:{port}")
    assert "cannot reach" in one_line(r) and not (tmp_path / "out").exists()
    r = cli("batch", tmp_path / "jobs.jsonl", "-o", tmp_path / "out", "--workers", "1000")
    assert "--workers 1000 is out of range" in one_line(r)


# ---- recordings that expand ----------------------------------------------------------------

def _wav(path, rate, samples, channels=1):
    with wave.open(str(path), "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(np.ascontiguousarray(samples, "<i2").tobytes())
    return path


def test_a_recording_whose_header_makes_it_days_long_is_refused_from_the_header(tmp_path):
    noise = np.random.default_rng(0).integers(-3000, 3000, 200_000)
    slow = _wav(tmp_path / "slow.wav", 1, noise)  # 1 Hz: 55 hours of 400 kB
    tracemalloc.start()
    with pytest.raises(SnhcError, match="at most 180 minutes"):
        recognise.read_audio(slow)
    assert tracemalloc.get_traced_memory()[1] < 20e6
    tracemalloc.stop()


def test_a_playlist_named_wav_is_refused(tmp_path):
    playlist = tmp_path / "playlist.wav"
    playlist.write_text("ffconcat version 1.0\n" + "file playlist.wav\n" * 1000)
    with pytest.raises(SnhcError, match="playlists and lists of other files are refused"):
        recognise.read_audio(playlist)
    (tmp_path / "real.wav").write_bytes(HUMAN.read_bytes())
    playlist.write_text("ffconcat version 1.0\n" + "file real.wav\n" * 1000)
    with pytest.raises(SnhcError, match="playlists and lists of other files are refused"):
        recognise.read_audio(playlist)


def test_odd_rates_and_channel_counts_are_read_as_mono_within_8_to_48_khz(tmp_path):
    t = np.arange(8000) / 4000
    tone = (8000 * np.sin(2 * np.pi * 300 * t)).astype(np.int16)
    low = recognise.read_audio(_wav(tmp_path / "low.wav", 4000, tone))
    assert low[1] == recognise.MIN_RATE and abs(len(low[0]) - 16000) <= 32
    many = np.repeat(tone[:, None], 32, 1)  # 32 channels, the same tone in each
    samples, rate, at16k = recognise.read_audio(_wav(tmp_path / "32.wav", 4000, many, 32))
    assert rate == 8000 and np.abs(samples).max() > 6000  # mixed down, not cut off


def test_a_recording_longer_than_an_utterance_is_refused_before_any_work(tmp_path,
                                                                         monkeypatch):
    from snhc_gl import pipeline
    from snhc_gl.engine import Recording, SayOptions, performances
    monkeypatch.setattr(performances, "MAX_UTTERANCE_SECONDS", 2)
    started = time.monotonic()
    with pytest.raises(SnhcError, match="at most 2 s"):
        pipeline.encode(Recording(HUMAN, None), SayOptions(), tmp_path / "x.snhc")
    assert time.monotonic() - started < 5 and not (tmp_path / "x.snhc").exists()


def test_a_low_rate_recording_encodes_to_a_stream_that_decodes(tmp_path):
    from snhc_gl import pipeline
    from snhc_gl.engine import Recording, SayOptions
    with wave.open(str(HUMAN)) as w:
        pcm = np.frombuffer(w.readframes(w.getnframes()), "<i2")
        rate = w.getframerate()
    low = _wav(tmp_path / "low.wav", 4000, pcm[::rate // 4000][:4000 * 3])
    pipeline.encode(Recording(low, None), SayOptions(), tmp_path / "x.snhc")
    r = cli("decode", tmp_path / "x.snhc", "--wav", tmp_path / "back.wav", "--size", SMALL)
    assert r.returncode == 0, r.stderr
    with wave.open(str(tmp_path / "back.wav")) as w:
        assert w.getnframes() / w.getframerate() == pytest.approx(3, abs=0.05)


def test_a_long_warp_is_linear_and_as_accurate_as_the_short_one():
    """82 s of features (8,200 frames a side) once took 11 s and a quadratic band."""
    rng = np.random.default_rng(1)
    n = 8200
    truth = np.cumsum(rng.uniform(0.6, 1.6, n))  # the recording's frame of each synthetic
    truth = truth / truth[-1] * (int(n * 1.1) - 1)
    recorded = rng.normal(size=(int(n * 1.1), 13)).cumsum(0) * 0.1
    synthetic = recorded[np.round(truth).astype(int)] + rng.normal(scale=0.05, size=(n, 13))
    tracemalloc.start()
    path = dtw.warp(synthetic, recorded)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert len(path) == n and path[0] == 0 and path[-1] == len(recorded) - 1
    assert np.median(np.abs(path - truth)) <= 1 and np.percentile(np.abs(path - truth), 99) < 5
    assert peak < 150e6  # the full band: about 8,200 x 4,100 cells of 8 bytes, and more


# ---- streams that expand -------------------------------------------------------------------

def _ogg_crc_table():
    out = []
    for i in range(256):
        r = i << 24
        for _ in range(8):
            r = ((r << 1) ^ 0x04C11DB7) if r & 0x80000000 else r << 1
        out.append(r & 0xFFFFFFFF)
    return out


def _ogg_page(packets, granule, seq, flags=0, table=_ogg_crc_table()):
    lacing = b"".join(b"\xff" * (len(p) // 255) + bytes([len(p) % 255]) for p in packets)
    page = struct.pack("<4sBBqIIIB", b"OggS", 0, flags, granule, 1, seq, 0, len(lacing))
    page += lacing + b"".join(packets)
    crc = 0
    for byte in page:
        crc = ((crc << 8) & 0xFFFFFFFF) ^ table[((crc >> 24) & 0xFF) ^ byte]
    return page[:22] + struct.pack("<I", crc) + page[26:]


def opus_bomb(packets: int) -> bytes:
    """Ogg Opus whose packets are two bytes each: TOC code 3 (SILK, 60 ms frames), two frames
    of no bytes; each decodes to 120 ms, 2 bytes of stream to 3,840 of PCM at 16 kHz."""
    head = b"OpusHead" + struct.pack("<BBHIhB", 1, 1, 0, 48000, 0, 0)
    tags = b"OpusTags" + struct.pack("<II", 0, 0)
    pages = [_ogg_page([head], 0, 0, flags=2), _ogg_page([tags], 0, 1)]
    packet, done = bytes([(3 << 3) | 3, 2]), 0
    while done < packets:
        n = min(255, packets - done)
        done += n
        pages.append(_ogg_page([packet] * n, done * 5760, len(pages),
                               flags=4 if done == packets else 0))
    return b"".join(pages)


def test_an_opus_bomb_is_decoded_only_to_the_utterances_length():
    bomb = opus_bomb(30_000)  # 94 kB: an hour of audio, 115 MB at 16 kHz
    tracemalloc.start()
    pcm = audio.decode(bomb, 16000, 16000)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert len(bomb) < 100_000 and len(pcm) == 16000 and peak < 5e6


def test_a_header_out_of_range_says_what_is():
    packed = header.Header(30.0, b"12345678", 160, 50, "en-us", 16000).pack()
    bad = packed[:9] + struct.pack(">I", 4000) + packed[13:]  # a 4 kHz sample rate
    with pytest.raises(CodingError, match="sample rate 4000 Hz is out of range"):
        header.Header.unpack(bad)


# ---- outputs that collide ------------------------------------------------------------------

def test_two_receivers_numbering_into_one_folder_each_claim_their_own(tmp_path):
    with files.claim_numbered(tmp_path, 0, ".mp4") as (a, path_a), \
            files.claim_numbered(tmp_path, 0, ".mp4") as (b, path_b):
        assert (a, b) == (1, 2) and path_a != path_b
        path_a.write_bytes(b"clip")
        path_b.write_bytes(b"clip")
    with pytest.raises(RuntimeError):
        with files.claim_numbered(tmp_path, 0, ".mp4") as (n, path):
            raise RuntimeError("the render failed")
    assert n == 3 and sorted(p.name for p in tmp_path.iterdir()) == ["0001.mp4", "0002.mp4"]


# ---- what users meet -----------------------------------------------------------------------

def test_an_output_ending_snhc_gl_does_not_write_is_refused(tmp_path):
    r = cli("say", "Hi.", "-o", tmp_path / "x.avi", "--trace", tmp_path / "t.json")
    assert ".webm, .gif" in one_line(r) and not list(tmp_path.iterdir())
    r = cli("say", "Hi.", "-o", tmp_path / "x.mp4", "--transparent")
    assert "ending .webm" in one_line(r) and not list(tmp_path.iterdir())


def test_a_file_option_given_twice_is_refused(tmp_path):
    r = cli("say", "Hi.", "--cues", tmp_path / "a.tsv", "--cues", tmp_path / "b.json")
    assert "--cues was given twice" in one_line(r) and not list(tmp_path.iterdir())


def test_a_transcript_that_names_a_file_is_refused_with_the_option_to_read_it(tmp_path):
    (tmp_path / "X.txt").write_text("Hello there.")
    r = cli("say", "--audio", HUMAN, "X.txt", "-o", "x.mp4", cwd=tmp_path)
    assert "give -f X.txt" in one_line(r) and not (tmp_path / "x.mp4").exists()


@pytest.mark.parametrize("args,message", [
    (["say", "--ouput", "x.mp4", "Hi."], "did you mean --output?"),
    (["say", "--lang", "x" * 10_000, "Hi.", "--trace", "t.json"], "no language 'xxxx"),
    (["phonemes", "--lang", "german", "Hallo"], None),
    (["say", "--lang", "kl", "1,000 0.1 007 -0.5 1.000.000", "--trace", "t.json"], None),
])
def test_messages_are_short_and_names_and_numbers_work(tmp_path, args, message):
    r = cli(*args, cwd=tmp_path)
    if message is None:
        assert r.returncode == 0, r.stderr
        return
    line = one_line(r)
    assert message in line and len(line) < 400 and "snhc-gl snhc-gl" not in line
