"""Long texts are spoken in parts (performances.parts) and played as one take (engine/take.py): memory
per part, not per text; one video; decode of the stream equals say exactly."""

import json
import wave

import pytest

from snhc_gl import ttp
from snhc_gl.app.cli import main
from snhc_gl.engine import performances

TEXT = ("[joy] The quick brown fox jumps over the lazy dog. Bob put my map on the car, so who "
        "knew the old blue boat would float? Five wizards box quickly in the warm night. "
        "[surprise] On the third of May the council met at seven and voted for a new library.")


@pytest.fixture
def small_parts(monkeypatch):
    monkeypatch.setattr(performances, "PART_WORDS", 8)


def test_parts_are_cut_at_sentence_ends_and_keep_every_word(small_parts):
    tokens = ttp.transcribe(TEXT)
    parts = performances.split_parts(tokens)
    assert len(parts) == 4
    words = [w.text for p in parts for w in ttp.words_of(p)]
    assert words == [w.text for w in ttp.words_of(tokens)]
    for p in parts[:-1]:  # each ends with the pause it was cut at, timed
        assert isinstance(p[-1], ttp.Pause) and p[-1].seconds == performances.CUT_PAUSE[0]
        assert len(ttp.words_of(p)) >= performances.PART_WORDS
    for p in parts[1:]:  # and the next begins with it
        assert isinstance(p[0], ttp.Pause) and p[0].long and p[0].seconds == \
            performances.CUT_PAUSE[1]
    assert isinstance(parts[-1][1], ttp.Mark)  # a tag goes with the word after it


def test_a_short_text_is_one_part_exactly_as_before():
    text = "Bob put my map on the car."
    (perf,) = list(performances.parts(text, 3))
    assert perf == performances.prepare(text, 3)


def test_each_part_starts_with_the_expression_the_last_ended_with(small_parts):
    perfs = list(performances.parts(TEXT, 0))
    assert [p.seed for p in perfs] == [0, 1, 2, 3]
    assert perfs[0].gestures.changes[0].expression.name == "joy"
    assert all(p.gestures.start.name == "joy" for p in perfs[1:3])
    assert perfs[3].gestures.start.name == "joy" and \
        perfs[3].gestures.changes[0].expression.name == "surprise"


def test_a_text_of_parts_plays_as_one_take_and_decodes_to_the_same(small_parts, tmp_path):
    small = ["--size", "128x150"]
    assert main(["say", TEXT, "--trace", str(tmp_path / "say.json"), "--wav",
                 str(tmp_path / "say.wav"), *small]) == 0
    trace = json.loads((tmp_path / "say.json").read_text())
    frames = trace["frames"]
    assert trace["frame_count"] == len(frames)
    assert [f["time"] for f in frames] == [round(k / 30, 6) for k in range(len(frames))]
    with wave.open(str(tmp_path / "say.wav")) as w:
        assert w.getnframes() / w.getframerate() == pytest.approx(len(frames) / 30, abs=1e-4)
    starts = [p["start"] for p in trace["phonemes"]]
    assert starts == sorted(starts) and trace["phonemes"][-1]["end"] <= len(frames) / 30
    assert {f["expression_select"] for f in frames} >= {1, 6}  # joy, then surprise
    assert main(["encode", TEXT, "-o", str(tmp_path / "t.snhc")]) == 0
    assert main(["decode", str(tmp_path / "t.snhc"), "--trace", str(tmp_path / "dec.json"),
                 "--wav", str(tmp_path / "dec.wav"), *small]) == 0
    assert (tmp_path / "dec.json").read_bytes() == (tmp_path / "say.json").read_bytes()
    assert (tmp_path / "dec.wav").read_bytes() == (tmp_path / "say.wav").read_bytes()
