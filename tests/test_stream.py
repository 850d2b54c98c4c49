"""The parameter stream: the arithmetic coder, packets, utterance coding, and the decoder
rendering exactly what the sender rendered."""

import json
import math
import zlib
from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import SENTENCE, envelope_match
from snhc_gl import pipeline
from snhc_gl.engine import request
from snhc_gl.app.cli import main
from snhc_gl.core.expression import parse
from snhc_gl.core.performance import Performance
from snhc_gl.engine import SayOptions
from snhc_gl.engine.request import GestureOptions, Look, Targets, Voice
from snhc_gl.face.sources import load_face
from snhc_gl.stream import session
from snhc_gl.stream.arith import CodingError, Decoder, Encoder, Model, lengths_model
from snhc_gl.stream.codec import decode_utterance, encode_utterance
from snhc_gl.stream.header import FORMAT_VERSION, Header, RECORDED
from snhc_gl.stream.packets import OVERHEAD, Packet, PacketReader, SYNC
from snhc_gl.ttp import Pause, Word

RATE = 22050
FUZZ = settings(max_examples=150, deadline=None)


# ---- the arithmetic coder -----------------------------------------------------------------

@FUZZ
@given(st.integers(2, 300), st.lists(st.integers(0, 10 ** 9), max_size=40),
       st.lists(st.floats(0, 1), max_size=400), st.integers(1, 64))
def test_coder_round_trips_symbols_and_integers(n, ints, draws, increment):
    symbols = [min(int(d * d * n), n - 1) for d in draws]  # skewed, like real data
    enc, m, lengths = Encoder(), Model(n, increment), lengths_model()
    for s, v in zip(symbols, ints + [0] * len(symbols)):
        enc.symbol(m, s)
        enc.uint(lengths, v)
    data = enc.finish()
    dec, m, lengths = Decoder(data), Model(n, increment), lengths_model()
    out = [(dec.symbol(m), dec.uint(lengths)) for _ in symbols]
    assert out == list(zip(symbols, ints + [0] * len(symbols)))


def test_coder_spends_what_the_model_predicts():
    # 2000 symbols of a 4-symbol source with p = .7 .1 .1 .1 (entropy 1.357 bit): the
    # adaptive model must get within a few percent of it, and the bytes within 2 bytes of
    # the information it counted.
    import random
    rnd = random.Random(1)
    symbols = rnd.choices(range(4), weights=[7, 1, 1, 1], k=2000)
    enc, m = Encoder(), Model(4)
    for s in symbols:
        enc.symbol(m, s, "x")
    data = enc.finish()
    assert enc.cost["x"] / 2000 < 1.357 * 1.04
    assert abs(len(data) - enc.cost["x"] / 8) <= 2


def test_decoder_gives_up_on_data_that_ends_too_soon():
    dec, lengths = Decoder(b"\xff\xff"), lengths_model()
    with pytest.raises(CodingError):
        for _ in range(1000):
            dec.uint(lengths)


# ---- packets ------------------------------------------------------------------------------

def packets_of(n=5):
    return [Packet(b"HUUUE"[i % 5:i % 5 + 1], i, bytes(range(i * 7 % 256)) * (i % 3))
            for i in range(n)]


def test_packet_layout_is_the_documented_one():
    data = Packet(b"U", 7, b"abc").pack()
    assert data[:2] == SYNC == b"\xa5\x5a" and data[2:3] == b"U" and data[3] == 7
    assert data[4:6] == b"\x00\x03" and data[6:9] == b"abc"
    assert int.from_bytes(data[9:], "big") == zlib.crc32(data[2:9])
    assert len(data) == 3 + OVERHEAD


@FUZZ
@given(st.lists(st.integers(1, 50), min_size=1, max_size=30))
def test_packets_survive_any_chunking(cuts):
    want = packets_of(12)
    data = b"".join(p.pack() for p in want)
    reader, got, at = PacketReader(), [], 0
    for c in cuts * 10:
        got += reader.feed(data[at:at + c])
        at += c
    got += reader.feed(data[at:]) + reader.finish()
    assert got == want and reader.skipped == 0 and reader.rejected == 0


@FUZZ
@given(st.binary(max_size=3000))
def test_random_bytes_never_crash_the_packet_reader(junk):
    reader = PacketReader()
    got = reader.feed(junk) + reader.finish()
    for p in got:  # only what checks out comes through
        assert Packet(p.type, p.seq, p.payload).pack() in junk


@FUZZ
@given(st.data())
def test_a_damaged_packet_is_dropped_and_the_rest_kept(data):
    want = packets_of(8)
    raw = bytearray(b"".join(p.pack() for p in want))
    bounds = [0]
    for p in want:
        bounds.append(bounds[-1] + len(p.pack()))
    victim = data.draw(st.integers(0, len(want) - 1))
    bit = data.draw(st.integers(8 * bounds[victim] + 16, 8 * bounds[victim + 1] - 1))
    raw[bit // 8] ^= 1 << (bit % 8)  # one bit flipped after the sync marker
    reader = PacketReader()
    got = reader.feed(bytes(raw)) + reader.finish()
    assert got == want[:victim] + want[victim + 1:]


@FUZZ
@given(st.data())
def test_a_truncated_stream_keeps_every_whole_packet(data):
    want = packets_of(8)
    raw = b"".join(p.pack() for p in want)
    cut = data.draw(st.integers(0, len(raw)))
    reader = PacketReader()
    got = reader.feed(raw[:cut]) + reader.finish()
    assert got == want[:len(got)]
    kept = sum(len(p.pack()) for p in got)
    assert kept <= cut and (cut == len(raw) or cut < kept + len(want[len(got)].pack()))


# ---- utterances ---------------------------------------------------------------------------

TEXTS = [
    ("Hello world.", {}),
    (SENTENCE, {"seed": 7}),
    ("[joy 12] Good news! [surprise] It costs $3.50, not 100%... [neutral]",
     {"gestures": GestureOptions(parse("sadness:9"))}),
    ("Dr. Smith met NASA's team at 7:30 on the 3rd of May; they'd flown from Zürich.",
     {"voice": Voice(260, 80), "seed": 123456789}),
    ("One, two. Three; four: five!", {"gestures": GestureOptions(blinks=False, brows=False)}),
]


def spoken_words(u):
    return [(t.text, t.sounds) if isinstance(t, Word) else t.long for t in u.tokens
            if isinstance(t, (Word, Pause))]


def same(a, b):
    """Two utterances that draw and sound the same (the words' sources aside): `a` received,
    whose vowels' loudness may be left to measure from the speech made again (b's is)."""
    from dataclasses import replace
    from snhc_gl.core.gestures import loudness_of
    if a.gestures.loudness is None and b.audio is not None and \
            loudness_of(b.timeline, b.audio, b.sample_rate) == b.gestures.loudness:
        b = replace(b, gestures=replace(b.gestures, loudness=None))
    return (a.timeline, a.gestures, a.samples, a.seed, spoken_words(a)) == \
        (b.timeline, b.gestures, b.samples, b.seed, spoken_words(b))


@pytest.mark.parametrize("text,kw", TEXTS)
def test_utterances_decode_to_exactly_what_was_coded(text, kw):
    u = pipeline.perform(text, SayOptions(**kw))
    data, cost = encode_utterance(u, RATE)
    back = decode_utterance(data, RATE)
    assert same(back, u) and back.samples == len(u.audio)
    from snhc_gl.speech.synth import phoneme_text
    assert phoneme_text(back.tokens) == phoneme_text(u.tokens)  # what espeak-ng speaks
    assert set(cost) <= {"phonemes", "text", "animation"}
    assert abs(8 * len(data) - sum(cost.values())) <= 10


@FUZZ
@given(st.binary(max_size=400))
def test_undecodable_payloads_are_a_clean_error(junk):
    try:
        u = decode_utterance(junk, RATE)
    except CodingError:
        return
    assert isinstance(u, Performance) and u.timeline  # random bytes that happen to decode


@pytest.fixture(scope="module")
def coded():
    u = pipeline.perform(TEXTS[2][0], SayOptions(**TEXTS[2][1]))
    return u, encode_utterance(u, RATE)[0]


@FUZZ
@given(st.data())
def test_flipped_bits_in_a_payload_never_crash_the_decoder(coded, data):
    u, payload = coded
    raw = bytearray(payload)
    for _ in range(data.draw(st.integers(1, 4))):
        bit = data.draw(st.integers(0, 8 * len(raw) - 1))
        raw[bit // 8] ^= 1 << (bit % 8)
    cut = data.draw(st.integers(0, len(raw)))
    try:
        decode_utterance(bytes(raw[:cut] if data.draw(st.booleans()) else raw), RATE)
    except CodingError:
        pass


def test_header_round_trip_and_version_check():
    h = Header(29.97, b"12345678", 175, 50, "en-us", 22050)
    assert Header.unpack(h.pack()) == h
    bad = bytearray(h.pack())
    bad[4] = FORMAT_VERSION + 1
    with pytest.raises(CodingError, match="version"):
        Header.unpack(bytes(bad))
    with pytest.raises(CodingError):
        Header.unpack(b"SNHX" + h.pack()[4:])


# ---- streams: joining mid-stream ----------------------------------------------------------

@pytest.fixture(scope="module")
def conference():
    """Eight utterances (about 20 s) as one stream, with the header repeated every 10 s."""
    lines = ["Good morning, everyone.", "Thank you for joining the meeting today.",
             "We have three items on the agenda.", "First, the budget for next year.",
             "Second, the new office in Boston.", "Third, the schedule for the launch.",
             "Let's start with the budget.", "Sales grew by twelve percent last quarter."]
    face = load_face(None)
    opts = SayOptions()
    writer = session.StreamWriter(request.stream_header(face, opts))
    utterances, chunks = [], []
    for i, line in enumerate(lines):
        u = pipeline.perform(line, replace(opts, seed=i))
        utterances.append(u)
        chunks.append(writer.utterance(u))
    chunks.append(writer.end())
    return utterances, chunks


def test_the_header_repeats_so_a_receiver_can_join(conference):
    utterances, chunks = conference
    with_header = [i for i, c in enumerate(chunks[:-1]) if c[2:3] == b"H"]
    assert with_header[0] == 0 and len(with_header) >= 2
    speech = [u.samples / RATE for u in utterances]
    for a, b in zip(with_header, with_header[1:]):
        assert sum(speech[a:b]) >= session.HEADER_EVERY


def test_joining_mid_stream_gets_every_utterance_after_the_next_header(conference, caplog):
    utterances, chunks = conference
    data = b"".join(chunks)
    starts = [sum(len(c) for c in chunks[:i]) for i in range(len(chunks))]
    second_header = [i for i, c in enumerate(chunks[:-1]) if c[2:3] == b"H"][1]
    for cut in range(1, starts[second_header] + 1, 37):
        got, reader = session.read_all(data[cut:])
        assert len(got) == len(utterances) - second_header
        assert all(same(u, want) for (_, u), want in zip(got, utterances[second_header:]))
        assert reader.ended


def test_a_corrupt_utterance_packet_is_dropped_not_fatal(conference):
    utterances, chunks = conference
    broken = list(chunks)
    broken[2] = broken[2][:20] + bytes([broken[2][20] ^ 0x10]) + broken[2][21:]
    got, reader = session.read_all(b"".join(broken))
    assert len(got) == len(utterances) - 1
    assert all(same(u, want) for (_, u), want in zip(got, utterances[:2] + utterances[3:]))
    assert reader.packets.rejected >= 1


def test_the_stream_is_under_half_a_kilobit_per_second(conference):
    utterances, chunks = conference
    seconds = sum(u.samples for u in utterances) / RATE
    bits = 8 * sum(len(c) for c in chunks)
    assert seconds > 15 and bits / seconds < 500


# ---- end to end: the decoder renders what the sender rendered -----------------------------

@pytest.mark.parametrize("text,extra", [
    ("[joy 12] Bob put my map on the car, [surprise 9] so who knew?",
     ["--seed", "5", "--expression", "anger:6"]),
    ("Dr. Who arrived at 7:30; then, nothing.", ["--rate", "220", "--pitch", "30",
                                                  "--fps", "25"]),
])
def test_decode_equals_say_frame_for_frame_and_sample_for_sample(tmp_path, capsys, text, extra):
    small = ["--size", "128x150"]
    assert main(["say", text, "--trace", str(tmp_path / "a.json"), "--wav",
                 str(tmp_path / "a.wav"), *small, *extra]) == 0
    assert main(["encode", text, "-o", str(tmp_path / "t.snhc"), *extra]) == 0
    assert main(["decode", str(tmp_path / "t.snhc"), "--trace", str(tmp_path / "b.json"),
                 "--wav", str(tmp_path / "b.wav"), "-o", str(tmp_path / "b.mp4"),
                 *small]) == 0
    a, b = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json"))
    assert a == b and len(a["frames"]) > 20
    assert (tmp_path / "a.wav").read_bytes() == (tmp_path / "b.wav").read_bytes()
    err = capsys.readouterr().err
    assert "bit/s" in err and "warning" not in err


def test_decode_joins_several_utterances_on_frame_boundaries(conference, tmp_path):
    utterances, chunks = conference
    data = b"".join(chunks[:3]) + chunks[-1]
    opts = SayOptions(targets=Targets(trace=tmp_path / "t.json"), look=Look(size=(128, 150)))
    result = pipeline.decode(data, opts)
    trace = json.loads((tmp_path / "t.json").read_text())
    frames = [math.ceil(u.samples / RATE * 30) for u in utterances[:3]]
    assert result.frame_count == len(trace["frames"]) == sum(frames)
    assert abs(trace["audio_seconds"] - sum(frames) / 30) < 1e-4
    words = [p["word"] for p in trace["phonemes"] if p["word"]]
    assert words[0] == "Good" and words[-1] == "agenda"
    starts = [p["start"] for p in trace["phonemes"]]
    assert starts == sorted(starts)


def test_decode_refuses_a_stream_for_another_face(tmp_path, capsys):
    h = Header(30, b"\0" * 8, 175, 50, "en-us", 22050)
    u = pipeline.perform("hello", SayOptions())
    w = session.StreamWriter(h)
    (tmp_path / "x.snhc").write_bytes(w.utterance(u) + w.end())
    code = main(["decode", str(tmp_path / "x.snhc"), "-o", str(tmp_path / "x.mp4")])
    err = capsys.readouterr().err
    assert code == 2 and "--face" in err and err.count("\n") == 1
    assert not (tmp_path / "x.mp4").exists()


@pytest.mark.parametrize("args,message", [
    (["decode", "{d}/junk.snhc", "-o", "{d}/o.mp4"], "no utterance"),
    (["decode", "{d}/missing.snhc", "-o", "{d}/o.mp4"], "cannot read"),
    (["decode", "{d}/junk.snhc"], "needs an output"),
    (["encode", "", "-o", "{d}/o.snhc"], "no words"),
    (["encode", "hi", "-o", "{d}/nofolder/o.snhc"], "does not exist"),
    (["encode", "hi", "-o", "{d}/o.snhc", "--seed", "99999999999"], "0-4294967295"),
])
def test_stream_commands_reject_bad_input_in_one_line(tmp_path, capsys, args, message):
    (tmp_path / "junk.snhc").write_bytes(bytes(range(256)) * 4)
    code = main([a.format(d=tmp_path) for a in args])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "o.mp4").exists() and not (tmp_path / "o.snhc").exists()


@pytest.mark.long
def test_the_bitrate_bench_runs_and_meets_its_goal(capsys):
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    import stream_bench
    results = stream_bench.main(["--no-video"])
    out = capsys.readouterr().out
    assert "goal <= 500 (met)" in out
    for r in results.values():
        assert r["seconds"] > 10 and r["bps"] <= 500
        assert abs(sum(r["parts"].values()) - r["bps"]) < 1  # the parts add up
        assert r["parts"]["phonemes"] > r["parts"]["animation"] > 0


def test_a_strict_reader_stops_at_the_first_stray_byte():
    want = packets_of(3)
    good = b"".join(p.pack() for p in want)
    reader = PacketReader(strict=True)
    got = reader.feed(good[:len(want[0].pack())] + b"junk" + good[len(want[0].pack()):])
    assert got == want[:1] and reader.broken and "stray" in reader.broken
    assert reader.feed(good) == []  # broken for good


# ---- recorded speech: its own audio beside the events (Opus) ---------------------------------

@pytest.fixture(scope="module")
def recorded():
    """A performance as a recording gives one (its timing aligned, its audio its own):
    25 s of espeak-ng's speech stands in for the recording, so the Opus audio takes two
    packets."""
    text = " ".join(["The keeper climbed the narrow stairs and lit the lamp."] * 8)
    perf = replace(pipeline.perform(text, SayOptions()), timing="alignment")
    header = Header(30.0, b"\x00" * 8, 175, 50, RECORDED, perf.sample_rate)
    writer = session.StreamWriter(header)
    return perf, writer.utterance(perf) + writer.end(), writer.cost


def test_a_recorded_utterance_brings_its_own_audio(recorded):
    perf, data, cost = recorded
    packets = PacketReader().feed(data)
    assert [p.type for p in packets] == [b"H", b"A", b"A", b"U", b"E"]
    (header, got), = session.read_all(data)[0]
    assert header.recorded and got.timing == "alignment" and got.audio is not None
    assert (got.timeline, got.gestures, got.samples, got.text) == (
        perf.timeline, perf.gestures, perf.samples, perf.text)
    assert len(got.audio) == perf.samples  # sample for sample as long
    assert envelope_match(perf.audio, got.audio) > 0.98
    bits = {part: b / perf.duration for part, b in cost.items()}
    assert 16_000 < bits["audio"] < 32_000 and sum(bits.values()) - bits["audio"] < 1000


def test_a_lost_audio_packet_leaves_silence_not_a_crash(recorded, caplog):
    perf, data, _ = recorded
    packets = PacketReader().feed(data)
    kept = b"".join(p.pack() for p in packets if p is not packets[2])  # the audio's last piece
    (_, got), = session.read_all(kept)[0]
    assert "part of an utterance's audio was lost" in caplog.text
    assert len(got.audio) == perf.samples and got.timeline == perf.timeline
    assert not got.audio[-perf.sample_rate:].any()  # its end is silent
    assert envelope_match(perf.audio[:perf.sample_rate * 5], got.audio[:perf.sample_rate * 5]) > 0.98
    # with no audio at all the utterance cannot be what was recorded: dropped
    first_gone = b"".join(p.pack() for p in packets if p is not packets[1])
    assert session.read_all(first_gone)[0] == [] and "audio without its start" in caplog.text
