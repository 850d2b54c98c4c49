"""Batch rendering on Dask (`dask.distributed`, the `batch` extra): thousands of `say` jobs
on a LocalCluster of worker processes, or on an existing cluster's scheduler.

A job is a line of JOBS.jsonl (or a row of a CSV with a header): an `id`, the `text` (or
an `audio` recording, the text its transcript), any `say` option by its long name, and the
outputs wanted besides the MP4 (`"trace": true`, `"wav"`, `"fap"`, `"cues": "tsv"`, ...).
Each job is parsed by `say`'s own parser and rendered by `say`'s own code, so its files
equal `snhc-gl say`'s with the same options. Nothing is assumed shared: the files a job
reads (face, photo, scene, recording) travel with it, content-hashed and scattered once to
the cluster; the worker renders into its own scratch folder and sends the files back, and
the client writes them (atomically) as DIR/ID.mp4, DIR/ID.json, ...

DIR/batch.json records each job's status, seconds, files and error, and the digest of its
inputs (text, options, the files' contents, snhc-gl's version): a rerun skips a job whose
digest is unchanged and whose files are all there. A job that fails is reported and the
others go on; a worker that dies mid-job costs that job a retry on another worker.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import logging
import os
import re
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import __version__
from .errors import SnhcError

try:
    from distributed import WorkerPlugin
except ImportError:  # no batch extra: run() says so in one line
    WorkerPlugin = object

log = logging.getLogger("snhc_gl")

#: Outputs besides the MP4: job key -> (say option, the file it makes, from the job's id).
OUTPUTS = {
    "trace": ("--trace", "{id}.json"), "wav": ("--wav", "{id}.wav"),
    "fap": ("--fap", "{id}.fap"), "speech_marks": ("--speech-marks", "{id}.marks.jsonl"),
    "visemes": ("--visemes", "{id}.visemes.csv"),
}
CUE_FORMATS = ("tsv", "json", "dat")  # "cues": one of these (true: tsv) -> ID.cues.EXT
#: Job keys whose value is a file the job reads (it travels with the job).
FILES = ("face", "background", "audio")
#: Job keys given to `say` as they are: --KEY VALUE (flags: --KEY when true).
VALUES = ("expression", "seed", "fps", "size", "rate", "pitch", "renderer", "place", "lang",
          "face_index", "fap_fps")
FLAGS = ("no_blinks", "no_brows")
ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")
RECORD = "batch.json"


@dataclass
class Job:
    id: str
    line: int
    text: str | None
    options: list[str]  # say's options, files by their content hash: --face {sha256}
    files: dict[str, tuple[str, list[tuple[str, bytes]]]] = field(default_factory=dict)
    outputs: dict[str, str] = field(default_factory=dict)  # say option -> DIR file name
    error: str = ""  # found before rendering (a missing face, a bad option)

    @property
    def digest(self) -> str:
        h = hashlib.sha256(json.dumps([self.text, self.options, sorted(self.outputs.items()),
                                       sorted((k, d) for k, (d, _) in self.files.items()),
                                       __version__]).encode())
        return h.hexdigest()[:24]


def read_jobs(path: Path) -> list[Job]:
    """The jobs of a JOBS.jsonl or .csv; SnhcError naming the line of a malformed one."""
    path = Path(path)
    try:
        raw = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SnhcError(f"cannot read the jobs {path}: {getattr(exc, 'strerror', exc)}") \
            from None
    if path.suffix.lower() == ".csv":
        rows = [(n + 2, {k: v for k, v in row.items() if v not in (None, "")})
                for n, row in enumerate(csv.DictReader(io.StringIO(raw)))]
    else:
        rows = []
        for n, line in enumerate(raw.splitlines(), 1):
            if not line.strip():
                continue
            try:
                rows.append((n, json.loads(line)))
            except ValueError as exc:
                raise SnhcError(f"{path} line {n}: not JSON ({exc.msg}); give one object a "
                                'line, e.g. {"id": "intro", "text": "Hello."}') from None
    jobs, seen = [], set()
    for n, row in rows:
        job = _job(row, n, path)
        if job.id in seen:
            raise SnhcError(f"{path} line {n}: the id {job.id!r} is taken by an earlier job")
        seen.add(job.id)
        jobs.append(job)
    if not jobs:
        raise SnhcError(f"{path} has no jobs")
    return jobs


def _job(row, n: int, path: Path) -> Job:
    where = f"{path} line {n}"
    if not isinstance(row, dict):
        raise SnhcError(f"{where}: a job is a JSON object, not {type(row).__name__}")
    row = {str(k).replace("-", "_"): v for k, v in row.items()}
    ident = str(row.pop("id", ""))
    if not ID.fullmatch(ident):
        raise SnhcError(f"{where}: every job needs an id of letters, digits, . _ - "
                        f"(it names its files), not {ident!r}")
    text = row.pop("text", None)
    if text is None and "audio" not in row:
        raise SnhcError(f"{where}: the job {ident} has no text (or audio) to speak")
    unknown = sorted(set(row) - set(OUTPUTS) - {"cues"} - set(FILES) - set(VALUES) - set(FLAGS))
    if unknown:
        raise SnhcError(f"{where}: unknown option {unknown[0]!r}; give say's long names "
                        f"(face, expression, seed, fps, size, lang, ...; trace, wav, cues)")
    job = Job(ident, n, None if text is None else str(text), [])
    for key in VALUES:
        if key in row:
            job.options += [f"--{key.replace('_', '-')}", str(row[key])]
    for key in FLAGS:
        if _true(row.get(key)):
            job.options.append(f"--{key.replace('_', '-')}")
    for key, (option, name) in OUTPUTS.items():
        if _true(row.get(key)):
            job.outputs[option] = name.format(id=ident)
    if row.get("cues") not in (None, False, "", "false", "0", "no"):
        fmt = "tsv" if _true(row["cues"]) else str(row["cues"]).lower()
        if fmt not in CUE_FORMATS:
            raise SnhcError(f"{where}: cues is one of {', '.join(CUE_FORMATS)} (or true)")
        job.outputs["--cues"] = f"{ident}.cues.{fmt}"
    for key in FILES:
        if key in row:
            try:
                job.files[key] = _bundle(path.parent / str(row[key]), key)
            except SnhcError as exc:
                job.error = str(exc)
    if not job.error:  # say's parser checks the options now: a bad one fails only its job
        from .arguments import build_parser, options_of
        try:
            options_of(build_parser().parse_args(["say", "-", *job.options]))
        except SnhcError as exc:
            job.error = str(exc)
    return job


def _true(value) -> bool:
    return value is True or str(value).lower() in ("true", "1", "yes")


def _bundle(path: Path, key: str) -> tuple[str, list[tuple[str, bytes]]]:
    """A file a job reads, with what it needs beside it (a face model's photo, a photo's
    model): (content hash, [(name, bytes), ...], the main file first)."""
    if not path.is_file():
        raise SnhcError(f"the {key} {path} does not exist or is not a file")
    files = [(path.name, path.read_bytes())]
    if key == "face" and path.suffix.lower() == ".json":
        try:
            model = json.loads(files[0][1])
            photo = Path(model["photo"])
        except (ValueError, KeyError, TypeError):
            raise SnhcError(f"the face {path} is not a face model (FACE.json)") from None
        photo = photo if photo.is_absolute() else path.parent / photo
        if not photo.is_file():
            raise SnhcError(f"the face {path} names the photo {photo}, which is missing")
        model["photo"] = photo.name
        files = [(path.name, json.dumps(model).encode()), (photo.name, photo.read_bytes())]
    elif key == "face" and path.with_suffix(".face.json").is_file():
        beside = path.with_suffix(".face.json")
        files.append((beside.name, beside.read_bytes()))
    h = hashlib.sha256()
    for name, data in files:
        h.update(name.encode() + b"\0" + hashlib.sha256(data).digest())
    return h.hexdigest()[:24], files


# ---- on a worker --------------------------------------------------------------------------

def render_job(text: str | None, options: list[str], outputs: dict[str, str],
               files: dict[str, tuple[str, list[tuple[str, bytes]]]]) -> dict:
    """Render one job in this process as `snhc-gl say` would; its files' bytes back, or
    the error line (what went wrong is the job's, not the worker's)."""
    from .arguments import build_parser, options_of, source_of
    from . import pipeline
    t = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="snhc-gl-job-") as scratch:
        argv = ["say"] + ([text] if text is not None else [])
        for key, (digest, bundle) in files.items():
            argv += [f"--{key}", str(_materialised(digest, bundle))]
        argv += options + ["-o", str(Path(scratch) / "out.mp4")]
        for option, name in outputs.items():
            argv += [option, str(Path(scratch) / name)]
        try:
            args = build_parser().parse_args(argv)
            result = pipeline.say(source_of(args), options_of(args))
        except SnhcError as exc:
            return {"error": str(exc), "seconds": time.perf_counter() - t}
        except SystemExit:  # argparse said what was wrong on stderr
            return {"error": f"bad option in {' '.join(options)}",
                    "seconds": time.perf_counter() - t}
        got = {name: (Path(scratch) / name).read_bytes() for name in outputs.values()}
        got["out.mp4"] = (Path(scratch) / "out.mp4").read_bytes()
    return {"files": got, "seconds": time.perf_counter() - t,
            "audio_seconds": result.audio_seconds}


def _materialised(digest: str, bundle: list[tuple[str, bytes]]) -> Path:
    """The bundle's files in this worker's cache (written once per worker), the main one's
    path."""
    folder = Path(tempfile.gettempdir()) / f"snhc-gl-batch-{os.getuid()}" / digest
    if not folder.is_dir():
        part = folder.with_name(f"{digest}.{os.getpid()}.part")
        part.mkdir(parents=True, exist_ok=True)
        for name, data in bundle:
            (part / name).write_bytes(data)
        try:
            part.rename(folder)
        except OSError:  # another process of this worker machine was first
            shutil.rmtree(part, ignore_errors=True)
    return folder / bundle[0][0]


# ---- the client ---------------------------------------------------------------------------

@dataclass
class Summary:
    done: int = 0
    skipped: int = 0
    failed: int = 0
    seconds: float = 0.0  # wall time, the cluster's start included
    startup: float = 0.0  # of which starting (or reaching) the cluster
    video_seconds: float = 0.0


def run(jobs: list[Job], folder: Path, workers: int | None = None,
        scheduler: str | None = None, dashboard: bool = False, announce=print) -> Summary:
    """Render the jobs into `folder` (skipping those already made from the same inputs)."""
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise SnhcError("batch needs Dask: pip install 'snhc-gl[batch]'") from None
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    record = _read_record(folder)
    summary = Summary()
    todo = []
    for job in jobs:
        before = record.get(job.id, {})
        if before.get("status") == "ok" and before.get("digest") == job.digest and all(
                (folder / f).is_file() for f in before.get("files", [])):
            summary.skipped += 1
            continue
        if job.error:
            _finish(record, folder, job, {"error": job.error, "seconds": 0.0}, summary,
                    announce)
            continue
        todo.append(job)
    if not todo:
        _write_record(folder, record)
        return summary
    started = time.perf_counter()
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=":0" if dashboard else None,
                               silence_logs=logging.ERROR)
    client = Client(cluster or scheduler)
    if cluster is not None:
        client.register_plugin(OneCoreEach())
    summary.startup = time.perf_counter() - started
    try:
        if dashboard:
            announce(f"dashboard: {client.dashboard_link}")
        shared = {}
        for job in todo:  # each file once: scattered, then handed to every job that reads it
            for key, (digest, bundle) in job.files.items():
                if digest not in shared:
                    shared[digest] = client.scatter((digest, bundle), hash=False)
        futures = {client.submit(render_job, job.text, job.options, job.outputs,
                                 {k: shared[d] for k, (d, _) in job.files.items()},
                                 key=f"snhc-{job.id}-{job.digest}", retries=1, pure=False): job
                   for job in todo}
        for future in as_completed(futures):
            job = futures[future]
            try:
                result = future.result()
            except Exception as exc:  # noqa: BLE001 - a worker lost twice: the job's failure
                result = {"error": f"its worker failed: {type(exc).__name__}: {exc}"[:300],
                          "seconds": 0.0}
            _finish(record, folder, job, result, summary, announce)
            _progress(summary, len(todo), started, announce)
    finally:
        _write_record(folder, record)
        client.close()
        if cluster is not None:
            cluster.close()
    summary.seconds = time.perf_counter() - started
    return summary


class OneCoreEach(WorkerPlugin):
    """A local worker pinned to a core of its own (worker k: the k-th CPU this process may
    use, round robin): libx264 and Mesa's rasteriser draw on one thread per CPU they see,
    so unpinned, one worker already keeps most cores busy and a second has little left; the
    pixels and frames are the same either way."""

    name = "snhc-gl-one-core-each"

    def setup(self, worker) -> None:
        cpus = sorted(os.sched_getaffinity(0))
        try:
            k = int(worker.name)
        except (TypeError, ValueError):
            return
        for thread in os.listdir("/proc/self/task"):  # every thread; new ones inherit it
            os.sched_setaffinity(int(thread), {cpus[k % len(cpus)]})


def _finish(record: dict, folder: Path, job: Job, result: dict, summary: Summary,
            announce) -> None:
    entry = {"status": "failed", "seconds": round(result.get("seconds", 0.0), 3),
             "files": [], "error": result.get("error", ""), "digest": job.digest,
             "line": job.line}
    if "files" in result:
        names = {"out.mp4": f"{job.id}.mp4"}
        for name, data in result["files"].items():
            _write_atomically(folder / names.get(name, name), data)
            entry["files"].append(names.get(name, name))
        entry["status"], entry["error"] = "ok", ""
        summary.done += 1
        summary.video_seconds += result.get("audio_seconds", 0.0)
    else:
        summary.failed += 1
    record[job.id] = entry
    _write_record(folder, record)
    if entry["error"] or not sys.stderr.isatty():  # on a terminal the bar counts the rest
        announce(f"{job.id}: {entry['status']}" + (f" ({entry['error']})" if entry["error"]
                                                  else f", {entry['seconds']:.1f} s"))


def _progress(summary: Summary, total: int, started: float, announce) -> None:
    if not sys.stderr.isatty():
        return
    finished = summary.done + summary.failed
    per_minute = finished / max(time.perf_counter() - started, 1e-9) * 60
    eta = (total - finished) / per_minute * 60 if per_minute else 0
    print(f"\r{finished}/{total} jobs, {per_minute:.1f} clips/min, ETA {eta:.0f} s, "
          f"{summary.failed} failed", end="" if finished < total else "\n", file=sys.stderr,
          flush=True)


def _write_atomically(path: Path, data: bytes) -> None:
    part = path.with_name(f".{path.name}.part")
    part.write_bytes(data)
    os.replace(part, path)


def _read_record(folder: Path) -> dict:
    try:
        return json.loads((folder / RECORD).read_text(encoding="utf-8"))["jobs"]
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def _write_record(folder: Path, record: dict) -> None:
    _write_atomically(folder / RECORD, json.dumps({"version": __version__, "jobs": record},
                                                  indent=1).encode())
