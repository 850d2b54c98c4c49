"""The command line: usage, and bad input as one clear line with exit status 2."""

import json
import subprocess
import sys

import numpy as np
import pytest

from snhc_gl.app.cli import main


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


BAD = [
    (["say", "", "-o", "{d}/o.mp4"], "no words"),
    (["say", "   \n", "-o", "{d}/o.mp4"], "no words"),
    (["say", "hello", "-o", "{d}/o.mp4", "--face", "{d}/missing.png"], "does not exist"),
    (["say", "hello", "-o", "{d}/o.mp4", "--face", "{d}/notimage.png"], "not a readable image"),
    (["say", "hello", "-o", "{d}/o.mp4", "--face", "{d}/broken.json"], "face model"),
    (["say", "hello", "-o", "{d}/nofolder/o.mp4"], "does not exist"),
    (["say", "hello", "-o", "{d}"], "is a folder"),
    (["say", "hello", "-o", "{d}/o.mp4", "--size", "32x32"], "out of range"),
    (["say", "hello", "-o", "{d}/o.mp4", "--size", "5000x600"], "out of range"),
    (["say", "hello", "-o", "{d}/o.mp4", "--size", "big"], "WIDTHxHEIGHT"),
    (["say", "hello", "-o", "{d}/o.mp4", "--size", "101x100"], "odd"),
    (["say", "hello", "-o", "{d}/o.mp4", "--fps", "0"], "out of range"),
    (["say", "hello", "-o", "{d}/o.mp4", "--fps", "121"], "out of range"),
    (["say", "hello", "-o", "{d}/o.mp4", "--rate", "5"], "out of range"),
    (["say", "hello", "-o", "{d}/o.mp4", "--seed", "-3"], "0-4294967295"),
    (["say", "hello", "-o", "{d}/o.mp4", "--seed", "2e3"], "whole number"),
    (["say", "hello"], "needs an output"),
    (["say", "-f", "{d}/missing.txt", "-o", "{d}/o.mp4"], "cannot read"),
    (["say", "hello", "-o", "{d}/o.mp4", "--bogus"], "unrecognized"),
    (["phonemes", "..."], "no words"),
]


@pytest.mark.parametrize("args,message", BAD)
def test_bad_input_is_one_line_exit_2_and_no_output(tmp_path, capsys, args, message):
    (tmp_path / "notimage.png").write_text("this is not a picture")
    (tmp_path / "broken.json").write_text('{"vertices": []}')
    code, out, err = run(capsys, *[a.format(d=tmp_path) for a in args])
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("snhc-gl: ") and message in err
    assert "Traceback" not in err
    assert not (tmp_path / "o.mp4").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp left


def test_a_failed_run_keeps_the_users_file(tmp_path, capsys):
    out = tmp_path / "keep.mp4"
    out.write_bytes(b"precious")
    code, _, _ = run(capsys, "say", "hello", "-o", str(out), "--fps", "500")
    assert code == 2 and out.read_bytes() == b"precious"
    code, _, _ = run(capsys, "say", "   ", "-o", str(out))
    assert code == 2 and out.read_bytes() == b"precious"


def test_console_script_reports_without_traceback(tmp_path):
    r = subprocess.run([sys.executable, "-m", "snhc_gl.app.cli", "say", "", "-o",
                        str(tmp_path / "x.mp4")], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == ["snhc-gl: the text has no words to speak; give "
                                             "a sentence with letters in it"]


def test_phonemes_prints_words_phonemes_and_visemes(capsys):
    code, out, _ = run(capsys, "phonemes", "Welcome to here")
    assert code == 0
    assert out.splitlines() == ["Welcome\tw EH l k AX m\tvisemes 9 11 8 5 16 1",
                                "to\tt UH\tvisemes 4 14",
                                "here\tHH IY r\tvisemes 11 12 9"]


def test_phonemes_json_splits_diphthongs_into_their_visemes(capsys):
    code, out, _ = run(capsys, "phonemes", "--json", "my toy")
    rows = json.loads(out)
    assert rows[0]["phonemes"] == ["m", "AY"] and rows[0]["visemes"] == [1, 10, 12]
    assert rows[1]["phonemes"] == ["t", "OY"] and rows[1]["visemes"] == [4, 18, 12]
    assert rows[0]["stress"] == [None, 1] and rows[0]["source"] == "lexicon"


def test_text_from_stdin_and_file(tmp_path, capsys, monkeypatch):
    import io
    monkeypatch.setattr(sys, "stdin", io.StringIO("Welcome to here"))
    code, out, _ = run(capsys, "phonemes", "-")
    assert code == 0 and out.startswith("Welcome\t")
    f = tmp_path / "t.txt"
    f.write_text("to here")
    code, out, _ = run(capsys, "phonemes", "-f", str(f))
    assert code == 0 and out.startswith("to\t")


def test_say_writes_mp4_trace_wav_and_frames(tmp_path, capsys):
    code, _, err = run(capsys, "say", "Hi there", "-o", str(tmp_path / "a.mp4"), "--trace",
                       str(tmp_path / "a.json"), "--wav", str(tmp_path / "a.wav"),
                       "--frames", str(tmp_path / "fr"))
    assert code == 0 and "x real time" in err
    trace = json.loads((tmp_path / "a.json").read_text())
    assert len(list((tmp_path / "fr").glob("frame_*.png"))) == trace["frame_count"]
    assert (tmp_path / "a.mp4").stat().st_size > 1000 and (tmp_path / "a.wav").exists()
    assert (tmp_path / "a.mp4").stat().st_mode & 0o044  # readable like any new file


@pytest.mark.parametrize("args,message", [
    (["say", "hi", "-o", "{d}/o.mp4", "--expression", "happy"], "unknown expression"),
    (["say", "hi", "-o", "{d}/o.mp4", "--expression", "joy:16"], "out of range"),
    (["say", "[joy 20] hi", "-o", "{d}/o.mp4"], "out of range"),
    (["say", "[grumpy] hi", "-o", "{d}/o.mp4"], "unknown expression"),
    (["say", "[joy hi", "-o", "{d}/o.mp4"], "unmatched"),
    (["say", "[joy]", "-o", "{d}/o.mp4"], "no words"),
    (["sheet", "-o", "{d}/nofolder"], "not a folder"),
])
def test_bad_expressions_and_tags(tmp_path, capsys, args, message):
    code, _, err = run(capsys, *[a.format(d=tmp_path) for a in args])
    assert code == 2 and message in err and err.count("\n") == 1
    assert not (tmp_path / "o.mp4").exists()


@pytest.mark.long
def test_sheet_writes_three_labelled_contact_sheets(tmp_path, capsys):
    from PIL import Image
    code, out, _ = run(capsys, "sheet", "-o", str(tmp_path))
    assert code == 0
    names = sorted(p.name for p in tmp_path.glob("*.png"))
    assert names == ["blink.png", "expressions.png", "visemes.png"]
    vis = np.asarray(Image.open(tmp_path / "visemes.png").convert("L"), float)
    # 19 cells in 5 columns: 4 rows; each cell differs from the neutral cell (0)
    rows, cols = 4, 5
    h, w = vis.shape[0] // rows, vis.shape[1] // cols
    cells = [vis[r * h + 20:(r + 1) * h, c * w:(c + 1) * w] for r in range(rows)
             for c in range(cols)][:19]
    for k in range(1, 19):
        assert np.abs(cells[k] - cells[0]).mean() > 1.0, f"viseme {k} looks neutral"
    ex = Image.open(tmp_path / "expressions.png")
    assert ex.width == 6 * 200 and ex.height > 3 * 150  # 6 expressions x 3 intensities


def test_a_sink_that_cannot_open_leaves_no_other_output_behind(tmp_path, capsys):
    (tmp_path / "frames").mkdir()
    (tmp_path / "frames" / "mine.png").write_bytes(b"a file of the user's")
    assert main(["say", "Hello there.", "-o", str(tmp_path / "o.mp4"), "--trace",
                 str(tmp_path / "t.json"), "--frames", str(tmp_path / "frames")]) == 2
    assert "not empty" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames"]  # no MP4, no temporaries
    assert [p.name for p in (tmp_path / "frames").iterdir()] == ["mine.png"]
