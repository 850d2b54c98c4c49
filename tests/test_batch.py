"""Batch rendering on Dask: a LocalCluster batch equals the same `say` calls, a bad job
fails alone, a rerun skips what is done and redoes what changed, a scheduler and two
workers started as their own processes render without the client's files, a killed
worker's job is retried, and malformed job lines are one line naming the line."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from conftest import dask_cluster  # noqa: E402
from snhc_gl.app import batch  # noqa: E402
from snhc_gl.app.cli import main  # noqa: E402
from snhc_gl.app.jobs import read_jobs  # noqa: E402

pytestmark = pytest.mark.cluster

ASSETS = Path(__file__).resolve().parents[1] / "assets"
SMALL = "128x150"


def _frames(mp4: Path) -> bytes:
    """The video's frames, decoded."""
    import imageio_ffmpeg
    return subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(mp4),
                           "-f", "rawvideo", "-"], capture_output=True, check=True).stdout


def _jobs(path: Path, rows) -> Path:
    path.write_text("".join(json.dumps(r, ensure_ascii=False) + "\n" for r in rows),
                    encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A job folder with a face model and its photo beside the jobs."""
    d = tmp_path_factory.mktemp("jobs")
    for name in ("grace_hopper.face.json", "grace_hopper.jpg"):
        shutil.copy(ASSETS / name, d / name)
    return d


ROWS = [
    {"id": "hello", "text": "Hello there, my friend.", "trace": True, "size": SMALL},
    {"id": "guten", "text": "Guten Morgen.", "lang": "de", "trace": True, "wav": True,
     "size": SMALL, "seed": 3},
    {"id": "face", "text": "[joy] Bob put my map on the car.", "face": "grace_hopper.face.json",
     "trace": True, "cues": "json", "size": SMALL, "no_blinks": True},
    {"id": "mute", "text": "!!! ???", "trace": True, "size": SMALL},  # nothing to speak
]


@pytest.fixture(scope="module")
def local_batch(folder, tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    code = main(["batch", str(_jobs(folder / "jobs.jsonl", ROWS)), "-o", str(out),
                 "--workers", "2"])
    return code, out


def test_a_local_cluster_batch_equals_say_and_a_bad_job_fails_alone(local_batch, folder,
                                                                    tmp_path):
    code, out = local_batch
    assert code == 1  # one job failed
    record = json.loads((out / "batch.json").read_text())["jobs"]
    assert {k: v["status"] for k, v in record.items()} == {
        "hello": "ok", "guten": "ok", "face": "ok", "mute": "failed"}
    assert "no words to speak" in record["mute"]["error"] and record["mute"]["line"] == 4
    assert sorted(record["guten"]["files"]) == ["guten.json", "guten.mp4", "guten.wav"]
    for row in ROWS[:3]:
        argv = ["say", row["text"], "--size", SMALL, "--trace", str(tmp_path / "t.json"),
                "-o", str(tmp_path / "v.mp4")]
        argv += ["--lang", row["lang"], "--seed", "3", "--wav", str(tmp_path / "s.wav")] \
            if "lang" in row else []
        argv += ["--face", str(folder / row["face"]), "--no-blinks"] if "face" in row else []
        assert main(argv) == 0
        assert (out / f"{row['id']}.json").read_bytes() == (tmp_path / "t.json").read_bytes()
        assert _frames(out / f"{row['id']}.mp4") == _frames(tmp_path / "v.mp4")
    assert (out / "guten.wav").read_bytes() == (tmp_path / "s.wav").read_bytes()
    assert not list(out.glob(".*.part")) and not (out / "mute.mp4").exists()


def test_a_rerun_skips_finished_jobs_and_redoes_a_changed_one(local_batch, folder, capsys):
    _, out = local_batch
    before = {p.name: p.stat().st_mtime_ns for p in out.glob("*.mp4")}
    rows = [dict(r) for r in ROWS[:3]]
    rows[0]["text"] = "Hello again, my friend."
    assert main(["batch", str(_jobs(folder / "jobs2.jsonl", rows)), "-o", str(out),
                 "--workers", "1"]) == 0
    after = {p.name: p.stat().st_mtime_ns for p in out.glob("*.mp4")}
    assert after["hello.mp4"] != before["hello.mp4"]  # changed: rendered again
    assert after["guten.mp4"] == before["guten.mp4"] and after["face.mp4"] == before["face.mp4"]
    assert "1 rendered, 2 unchanged, 0 failed" in capsys.readouterr().err
    # the face's photo changed: its job is made again
    (folder / "grace_hopper.jpg").write_bytes((folder / "grace_hopper.jpg").read_bytes()
                                              + b"\0")
    jobs = read_jobs(folder / "jobs2.jsonl")
    record = json.loads((out / "batch.json").read_text())["jobs"]
    assert [j.id for j in jobs if j.digest != record[j.id]["digest"]] == ["face"]


@pytest.mark.parametrize("lines,message", [
    (['{"id": "a", "text": "Hi."}', '{"id": "b", "text": "Hi."'], "line 2: not JSON"),
    (['["a", "Hi."]'], "line 1: a job is a JSON object"),
    (['{"text": "Hi."}'], "line 1: every job needs an id"),
    (['{"id": "a/../b", "text": "Hi."}'], "line 1: every job needs an id"),
    (['{"id": "a", "text": "Hi."}', "", '{"id": "a", "text": "Ho."}'], "line 3: the id 'a'"),
    (['{"id": "a", "text": "Hi.", "colour": "red"}'], "line 1: unknown option 'colour'"),
    (['{"id": "a"}'], "line 1: the job a has no text"),
])
def test_malformed_job_lines_give_their_line_number(tmp_path, lines, message):
    jobs = tmp_path / "jobs.jsonl"
    jobs.write_text("\n".join(lines) + "\n")
    r = subprocess.run([sys.executable, "-m", "snhc_gl.app.cli", "batch", str(jobs), "-o",
                        str(tmp_path / "out")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and message in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "out").exists()


def test_a_csv_with_a_header_row_is_read_as_jobs(tmp_path):
    (tmp_path / "jobs.csv").write_text('id,text,lang,trace,seed\nintro,"Hello, world.",,true,'
                                       '4\nbonjour,Bonjour.,fr,,\n', encoding="utf-8")
    jobs = read_jobs(tmp_path / "jobs.csv")
    assert [(j.id, j.line, j.text) for j in jobs] == [("intro", 2, "Hello, world."),
                                                      ("bonjour", 3, "Bonjour.")]
    assert jobs[0].values == {"seed": "4"} and jobs[0].request.seed == 4
    assert jobs[0].outputs == {"output": "intro.mp4", "trace": "intro.json"}
    assert jobs[1].values == {"lang": "fr"} and not jobs[0].error and not jobs[1].error
    assert jobs[1].request.voice.language == "fr-fr"  # espeak-ng's code for it


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two workers, each its own process with its own scratch folder."""
    with dask_cluster(tmp_path, 2) as got:
        yield got


def test_a_scheduler_and_two_workers_render_without_the_clients_files(cluster, folder,
                                                                      tmp_path):
    address, _, scratch = cluster
    own = tmp_path / "client"
    own.mkdir()
    for name in ("grace_hopper.face.json", "grace_hopper.jpg"):
        shutil.copy(ASSETS / name, own / name)
    rows = [dict(ROWS[2], id=f"clip{k}", seed=k) for k in range(3)]
    jobs = read_jobs(_jobs(own / "jobs.jsonl", rows))
    for name in ("grace_hopper.face.json", "grace_hopper.jpg"):
        (own / name).unlink()  # the workers can only have the face from the jobs
    summary = batch.run(jobs, tmp_path / "out", scheduler=address, announce=lambda m: None)
    assert (summary.done, summary.failed) == (3, 0)
    assert all((tmp_path / "out" / f"clip{k}.mp4").stat().st_size > 1000 for k in range(3))
    # the face travelled once to each worker that used it, into its own scratch folder
    assert any(list(s.rglob("snhc-gl-batch-*/grace_hopper.jpg")) for s in scratch)


def test_a_killed_workers_job_is_retried_on_another(cluster, tmp_path):
    address, procs, scratch = cluster
    rows = [{"id": f"long{k}", "text": "This sentence is long enough to be killed in the "
             "middle of being rendered, which is the point of it.", "size": SMALL,
             "seed": k} for k in range(4)]
    jobs = read_jobs(_jobs(tmp_path / "jobs.jsonl", rows))
    import threading
    result = {}
    t = threading.Thread(target=lambda: result.setdefault("s", batch.run(
        jobs, tmp_path / "out", scheduler=address, announce=lambda m: None)))
    t.start()
    deadline = time.time() + 60
    while not list(scratch[0].rglob("snhc-gl-job-*")):  # worker 0 is rendering a job
        assert time.time() < deadline, "worker 0 never started a job"
        time.sleep(0.02)
    procs[1].send_signal(signal.SIGKILL)  # procs[1] is worker 0
    t.join(180)
    summary = result["s"]
    assert (summary.done, summary.failed) == (4, 0)
    record = json.loads((tmp_path / "out" / "batch.json").read_text())["jobs"]
    assert all(v["status"] == "ok" for v in record.values()) and len(record) == 4


@pytest.mark.parametrize("sig,code,said", [(signal.SIGINT, 130, "interrupted"),
                                            (signal.SIGTERM, 143, "stopped by SIGTERM")])
def test_a_stopped_batch_says_what_it_wrote_and_leaves_nothing_behind(tmp_path, sig, code,
                                                                      said):
    rows = [{"id": f"c{k}", "text": "A sentence that takes a moment to render.", "seed": k,
             "size": SMALL} for k in range(8)]
    jobs = _jobs(tmp_path / "jobs.jsonl", rows)
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    p = subprocess.Popen([sys.executable, "-m", "snhc_gl.app.cli", "batch", str(jobs), "-o",
                          str(tmp_path / "out"), "--workers", "1"], stderr=subprocess.PIPE,
                         text=True, env={**os.environ, "TMPDIR": str(scratch)})
    first = p.stderr.readline()
    while first and ": ok" not in first:  # past any warning of Dask's
        first = p.stderr.readline()
    assert "[1/8 jobs" in first and "ETA" in first  # one job done, counted on a pipe too
    p.send_signal(sig)
    err = p.communicate(timeout=60)[1]
    assert p.returncode == code and "Traceback" not in err
    out = tmp_path / "out"
    record = json.loads((out / "batch.json").read_text())["jobs"]
    assert 1 <= len(record) < 8 and all(v["status"] == "ok" for v in record.values())
    assert sorted(p.name for p in out.glob("*.mp4")) == sorted(f"{k}.mp4" for k in record)
    assert not list(out.glob(".*.part"))
    last = err.strip().splitlines()[-1]
    assert said in last and f"{len(record)} job(s) were written" in last, err
    assert not list(scratch.iterdir())  # no job folders, scratch audio or Dask lock files


def test_a_transparent_job_writes_webm_with_alpha(tmp_path):
    job, = read_jobs(_jobs(tmp_path / "jobs.jsonl", [
        {"id": "head", "text": "Hi.", "transparent": True, "size": SMALL, "trace": True}]))
    assert job.names == ["head.webm", "head.json"] and not job.error
    got = batch.render_job(job.text, job.request, job.outputs, {})
    assert got["files"]["head.webm"][:4] == b"\x1a\x45\xdf\xa3"  # Matroska/WebM's EBML


def test_a_job_line_chooses_the_head_the_eyes_and_the_tween(tmp_path):
    (tmp_path / "jobs.jsonl").write_text(
        '{"id": "a", "text": "Hi.", "head": "lively", "gaze": "viewer", "tween": "linear"}\n'
        '{"id": "b", "text": "Hi.", "head": "wild"}\n', encoding="utf-8")
    a, b = read_jobs(tmp_path / "jobs.jsonl")
    g = a.request.gestures
    assert (g.head, g.gaze, g.tween) == ("lively", "viewer", "linear") and not a.error
    assert b.error and "--head" in b.error


def test_a_character_travels_with_its_job(tmp_path):
    from snhc_gl.core.paths import asset_path
    shutil.copytree(asset_path("characters/otto"), tmp_path / "mine")
    own, bundled = read_jobs(_jobs(tmp_path / "jobs.jsonl", [
        {"id": "own", "text": "Bob eats.", "face": "mine", "trace": True, "size": SMALL},
        {"id": "bundled", "text": "Bob eats.", "face": "character:otto", "trace": True,
         "size": SMALL}]))
    assert not own.error and not bundled.error
    names = [n for n, _ in own.files["face"].files]
    assert names[0] == "character.json" and "otto.png" in names and "mouths/D.png" in names
    assert "face" not in bundled.files  # every worker has the bundled ones
    got = batch.render_job(own.text, own.request, own.outputs,
                           {"face": (own.files["face"].digest, own.files["face"].files)})
    other = batch.render_job(bundled.text, bundled.request, bundled.outputs, {})
    shapes = [[f["mouth_shape"] for f in json.loads(r["files"][f"{i}.json"])["frames"]]
              for r, i in ((got, "own"), (other, "bundled"))]
    assert shapes[0] == shapes[1] and "A" in shapes[0]
