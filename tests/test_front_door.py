"""The engine as the one door: a studio clip's files all come from its one render (the text
synthesised once), the request carries its expression library, and an option of the one
table reaches every front end that offers it, checked as the command line checks it."""

import json
from pathlib import Path

import pytest

from conftest import SENTENCE
from snhc_gl.app import batch, jobs, options, studio_jobs
from snhc_gl.app.preview import SPOKEN
from snhc_gl.engine import SayOptions, library_of, performances
from snhc_gl.stream.session import read_all


def test_a_studio_clip_is_spoken_once_and_every_file_comes_from_that_render(monkeypatch):
    calls = []
    speak = performances.speak
    monkeypatch.setattr(performances, "speak", lambda *a, **k: calls.append(a) or speak(*a, **k))
    row = studio_jobs.row_of({"text": SENTENCE, "expression": "joy", "intensity": "8",
                              "no_blinks": "true", "rate": "160"}, lambda face_id: None)
    job = jobs.job_of(row, Path("the request"))
    assert job.request.gestures.blinks is False and job.request.voice.rate_wpm == 160
    got = batch.render_job(job.text, job.request, job.outputs, {})
    assert "error" not in got, got
    assert len(calls) == 1  # video, trace, cues, marks, subtitles and stream: one synthesis
    files = got["files"]
    assert {n.partition(".")[2] for n in files} == {"mp4", "json", "cues.json", "marks.jsonl",
                                                    "vtt", "snhc"}
    trace = json.loads(files[f"{job.id}.json"])
    (header, u), = read_all(files[f"{job.id}.snhc"])[0]
    drawn = [(p["symbol"], p["start"]) for k, p in enumerate(trace["phonemes"])
             if not k or trace["phonemes"][k - 1]["end"] != p["start"]
             or trace["phonemes"][k - 1]["symbol"] != p["symbol"]]  # not a diphthong's 2nd
    assert [(p.symbol, p.start) for p in u.timeline] == drawn  # part, nor the end's pad
    marks = [json.loads(line) for line in files[f"{job.id}.marks.jsonl"].splitlines()]
    words = [m["value"] for m in marks if m["type"] == "word"]
    assert words == [w.strip(",?") for w in SENTENCE.split()]
    cues = [line for line in files[f"{job.id}.vtt"].decode().splitlines()[1:]
            if line and "-->" not in line]
    assert " ".join(cues) == SENTENCE  # the subtitles, as the text writes it
    starts = {p["word"]: p["start"] for p in reversed(trace["phonemes"]) if p["word"]}
    assert [m["time"] for m in marks if m["type"] == "word"][0] == round(1000 * starts["Bob"])
    cues = files[f"{job.id}.vtt"].decode().split("\n\n")[1:]
    assert " ".join(c.splitlines()[1] for c in cues) == SENTENCE
    last = max(p["end"] for p in trace["phonemes"] if p["word"])
    assert cues[-1].splitlines()[0].endswith(f"{int(last // 60):02d}:{last % 60:06.3f}")


def test_the_expression_library_travels_in_the_request(tmp_path):
    lib = tmp_path / "mine.json"
    lib.write_text('{"expressions": {"smug": {"faps": {"12": 240}}}}')
    opts = options.request_of(options.values_of({"expression": "smug:9"}, "x") |
                              {"expressions": lib})
    assert opts.expressions.names[-1] == "smug" and opts.gestures.expression.select == 10
    with pytest.raises(Exception, match="smug"):
        options.request_of({"expression": "smug"})  # without the file, no smug
    from snhc_gl import pipeline
    data, _ = pipeline.encode("[smug] Hi.", SayOptions(expressions=library_of(lib)), None)
    header = read_all(data)[0][0][0]
    assert "smug" in header.expressions  # the receiver draws the sender's smug


def test_the_tables_studio_and_preview_options_are_checked_as_the_command_line_checks(capsys):
    from snhc_gl.app.cli import main
    from snhc_gl.core.errors import SnhcError
    assert set(options.STUDIO) <= set(options.JOB_VALUES) and SPOKEN == options.PREVIEW
    shown = {f["name"]: f for f in options.described(options.STUDIO)}
    assert shown["no_blinks"]["kind"] == "flag" and shown["tween"]["choices"] == [
        "coarticulated", "linear"]
    assert shown["seed"]["kind"] == "number" and shown["seed"]["max"] > 0
    for name in (n for n in options.PREVIEW if not options.OPTIONS[n].flag):
        with pytest.raises(SnhcError) as form:
            options.values_of({name: "abc"}, "the form")
        assert main(["say", "Hi.", "-o", "x.mp4", f"--{name.replace('_', '-')}", "abc"]) == 2
        said = capsys.readouterr().err.strip()
        assert said == f"snhc-gl: {str(form.value).removeprefix('the form: ')}", said
