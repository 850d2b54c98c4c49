"""Batch rendering on Dask (`dask.distributed`, the `batch` extra): thousands of `say` jobs
(jobs.py reads them) on a LocalCluster of worker processes, or on an existing cluster's
scheduler.

Each job is rendered by `say`'s own code, so its files equal `snhc-gl say`'s with the same
options. Nothing is assumed shared: the files a job reads travel with it, content-hashed
and scattered once to the cluster; the worker renders into its own scratch folder (a local
cluster's all in one private folder, removed when it closes) and sends the files back, and
the client publishes them as `say` does, as DIR/ID.mp4, DIR/ID.json, ...

DIR/batch.json records each job's status, seconds, files and error, and the digest of its
inputs (text, options, the files' contents, snhc-gl's version): a rerun skips a job whose
digest is unchanged and whose files are all there. A job that fails is reported and the
others go on; a worker that dies mid-job costs that job a retry on another worker.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

from .. import __version__
from ..core.errors import SnhcError
from ..engine import Outputs, Recording, SayOptions, say, write_bytes
from . import jobs
from .jobs import Job, RECORD

try:
    from distributed import WorkerPlugin
except ImportError:  # no batch extra: run() says so in one line
    WorkerPlugin = object

log = logging.getLogger("snhc_gl")

# ---- on a worker --------------------------------------------------------------------------

def render_job(text: str | None, request: SayOptions, outputs: dict[str, str],
               files: dict[str, tuple[str, list[tuple[str, bytes]]]], progress=None) -> dict:
    """Render one job in this process as `snhc-gl say` would: its request with the files it
    reads (face, scene, recording) and the outputs it writes placed here; the files' bytes
    back, or the error line (what went wrong is the job's, not the worker's). The text is
    the source itself, never an argument; `progress` as the engine's say's."""
    t = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="snhc-gl-job-", dir=scratch_folder()) as scratch:
        here = {key: _materialised(sha, bundle) for key, (sha, bundle) in files.items()}
        look = replace(request.look, face=here.get("face", request.look.face),
                       background=here.get("background", request.look.background))
        targets = replace(request.targets, keep=tuple(here.values()),
                          **{key: Path(scratch) / name for key, name in outputs.items()})
        source = text if "audio" not in here else Recording(here["audio"], text)
        try:
            result = say(source, replace(request, look=look, targets=targets), progress)
        except SnhcError as exc:
            return {"error": str(exc), "seconds": time.perf_counter() - t}
        got = {name: (Path(scratch) / name).read_bytes() for name in outputs.values()}
    return {"files": got, "seconds": time.perf_counter() - t,
            "audio_seconds": result.audio_seconds}


def scratch_folder() -> str:
    """Where this process keeps a job's files: its Dask worker's own folder (which the
    worker, or for a local cluster the client, removes), else the temporary folder."""
    try:
        from distributed import get_worker
        return get_worker().local_directory
    except (ImportError, ValueError):
        return tempfile.gettempdir()


_MATERIALISED: dict[str, Path] = {}  # digest -> the main file, in this process's own folder


def _materialised(sha: str, bundle: list[tuple[str, bytes]]) -> Path:
    """The bundle's files in a folder private to this process (mkdtemp: made by it, for it
    alone; written once, checked against their digest), the main one's path."""
    if sha not in _MATERIALISED:
        if jobs.digest(bundle) != sha:
            raise SnhcError("a file of the job arrived damaged (its digest differs); run the "
                            "batch again")
        folder = Path(tempfile.mkdtemp(prefix="snhc-gl-batch-", dir=scratch_folder()))
        for name, data in bundle:
            (folder / name).parent.mkdir(parents=True, exist_ok=True)  # a character's mouths/
            (folder / name).write_bytes(data)
        _MATERIALISED[sha] = folder / bundle[0][0]
    return _MATERIALISED[sha]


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
    """Render the jobs into `folder` (skipping those already made from the same inputs).
    Interrupted (Ctrl+C, SIGTERM), it stops the cluster, keeps every job written so far in
    the record and raises `Stopped`, which says how many."""
    try:
        from dask.distributed import as_completed
    except ImportError:
        raise SnhcError("batch needs Dask: pip install 'snhc-gl[batch]'") from None
    address = None if scheduler is None else scheduler_address(scheduler)
    folder = Path(folder)
    record = _read_record(folder)
    summary = Summary()
    todo, refused = [], []
    for job in jobs:
        before = record.get(job.id, {})
        if before.get("status") == "ok" and before.get("digest") == job.digest and all(
                (folder / f).is_file() for f in before.get("files", [])):
            summary.skipped += 1
        else:
            (refused if job.error else todo).append(job)
    started = time.perf_counter()
    # the folder is made once there is a cluster to render into: a scheduler that does not
    # answer leaves nothing behind
    with cluster(workers, address, dashboard) if todo else contextlib.nullcontext() as client:
        summary.startup = time.perf_counter() - started
        folder.mkdir(parents=True, exist_ok=True)
        total = len(todo) + len(refused)  # the jobs this run finishes, skipped ones not
        for job in refused:
            _finish(record, folder, job, {"error": job.error, "seconds": 0.0}, summary,
                    announce, total)
        if client is None:
            _write_record(folder, record)
            return summary
        try:
            if dashboard:
                announce(f"dashboard: {client.dashboard_link}")
            futures = {client.submit(render_job, job.text, job.request, job.outputs,
                                     scattered(client, job), key=f"snhc-{job.id}-{job.digest}",
                                     retries=1, pure=False): job for job in todo}
            for future in as_completed(futures):
                job = futures[future]
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - a worker lost twice: the job's
                    result = {"error": f"its worker failed: {type(exc).__name__}: {exc}"[:300],
                              "seconds": 0.0}
                _finish(record, folder, job, result, summary, announce, total, started)
        except KeyboardInterrupt as stop:
            raise Stopped(stop, summary.done, folder) from None
        finally:
            _write_record(folder, record)
    summary.seconds = time.perf_counter() - started
    return summary


class Stopped(KeyboardInterrupt):
    """A batch interrupted by a signal: what it wrote before it stopped."""

    def __init__(self, stop: KeyboardInterrupt, done: int, folder: Path):
        super().__init__(*stop.args)
        self.signum = getattr(stop, "signum", None)
        self.written = (f"{done} job(s) were written to {folder} (see {folder / RECORD}); the "
                        "same command again renders the rest")


def scattered(client, job: Job) -> dict:
    """The job's files on the cluster: each Bundle sent once (then its bytes let go), its
    future handed to every job that reads it."""
    out = {}
    for key, bundle in job.files.items():
        if not hasattr(bundle, "future"):
            bundle.future = client.scatter((bundle.digest, bundle.files), hash=False)
            bundle.files = None
        out[key] = bundle.future
    return out


#: Local workers allowed per core: more only queue for the same cores.
WORKERS_PER_CORE = 4
CONNECT_SECONDS = 20  # for an existing scheduler to answer


def check_workers(workers: int | None) -> None:
    most = WORKERS_PER_CORE * (os.cpu_count() or 1)
    if workers is not None and not 1 <= workers <= most:
        raise SnhcError(f"--workers {workers} is out of range; give 1-{most} "
                        f"({WORKERS_PER_CORE} per core on this machine)")


def scheduler_address(text: str) -> str:
    """A scheduler's address, checked before anything waits on it: tcp://HOST:PORT (or
    tls://), HOST:PORT for short."""
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    host, _, port = rest.rpartition(":")
    ok = scheme in ("tcp", "tls") and host and port.isdigit() and 1 <= int(port) <= 65535 \
        and "/" not in rest
    if not ok:
        raise SnhcError(f"--scheduler {text[:80]!r} is not a Dask scheduler's address; give "
                        "tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786")
    return f"{scheme}://{rest}"


@contextlib.contextmanager
def cluster(workers: int | None, address: str | None, dashboard: bool):
    """A client of a new LocalCluster (its workers' files in one private folder, removed
    when it closes), or of the scheduler at `address` (one line if it does not answer as a
    Dask scheduler within CONNECT_SECONDS)."""
    import dask
    from dask.distributed import Client, LocalCluster
    check_workers(workers)
    if address is not None:
        try:
            asyncio.run(_handshake(address))
            client = Client(address, timeout=CONNECT_SECONDS)
        except TimeoutError:
            raise SnhcError(f"no Dask scheduler answered at {address} within "
                            f"{CONNECT_SECONDS} s; is `dask scheduler` running there?") from None
        except OSError as exc:
            raise SnhcError(f"cannot reach {address}: {exc.strerror or type(exc).__name__}; "
                            "is `dask scheduler` running there?") from None
        except Exception as exc:  # noqa: BLE001 - distributed's own errors: a peer not Dask
            raise SnhcError(f"{address} did not answer as a Dask scheduler: "
                            f"{type(exc).__name__}") from None
        with client:
            yield client
        return
    scratch = tempfile.mkdtemp(prefix="snhc-gl-batch-")
    try:  # Dask's own lock files too, not in the shared temporary folder
        with dask.config.set({"temporary-directory": scratch}), \
                LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                             processes=True, dashboard_address=":0" if dashboard else None,
                             # no dashboard: the scheduler's own HTTP server (health, metrics)
                             # still starts, by default on 8787 with a warning where that is
                             # taken; a free loopback port instead, in silence
                             scheduler_kwargs=None if dashboard else {
                                 "dashboard": False, "dashboard_address": "127.0.0.1:0"},
                             silence_logs=logging.ERROR, local_directory=scratch) as cluster, \
                Client(cluster) as client:
            client.register_plugin(OneCoreEach())
            yield client
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


async def _handshake(address: str) -> None:
    """Connect to `address` and read its handshake within CONNECT_SECONDS: distributed's own
    connect bounds the TCP connect but waits for the handshake forever, so a server that
    accepts and stays silent would hang a Client, and it retries a refused port until its
    timeout where one plain TCP connect says at once that nothing listens there."""
    from distributed.comm import connect
    host, _, port = address.partition("://")[2].rpartition(":")
    _, writer = await asyncio.wait_for(asyncio.open_connection(host.strip("[]"), int(port)),
                                       CONNECT_SECONDS)
    writer.close()
    comm = await asyncio.wait_for(connect(address, timeout=CONNECT_SECONDS), CONNECT_SECONDS)
    await comm.close()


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
            announce, total: int, started: float | None = None) -> None:
    entry = {"status": "failed", "seconds": round(result.get("seconds", 0.0), 3),
             "files": [], "error": result.get("error", ""), "digest": job.digest,
             "line": job.line}
    if "files" in result:
        with Outputs() as out:  # the job's files published together, as say's are
            for name, data in result["files"].items():
                out.file(folder / name).write_bytes(data)
                entry["files"].append(name)
            out.commit()
        entry["status"], entry["error"] = "ok", ""
        summary.done += 1
        summary.video_seconds += result.get("audio_seconds", 0.0)
    else:
        summary.failed += 1
    record[job.id] = entry
    _write_record(folder, record)
    count = _count(summary, total, started)
    if sys.stderr.isatty() and not entry["error"]:  # on a terminal one line counts them
        print(f"\r{count}", end="" if summary.done + summary.failed < total else "\n",
              file=sys.stderr, flush=True)
        return
    announce(f"{job.id}: {entry['status']}" + (f" ({entry['error']})" if entry["error"]
                                              else f", {entry['seconds']:.1f} s")
             + (f" [{count}]" if started is not None else ""))


def _count(summary: Summary, total: int, started: float | None) -> str:
    """'3/20 jobs, 4.1 clips/min, ETA 250 s, 0 failed'."""
    finished = summary.done + summary.failed
    if started is None:
        return f"{finished}/{total} jobs"
    per_minute = finished / max(time.perf_counter() - started, 1e-9) * 60
    eta = (total - finished) / per_minute * 60 if per_minute else 0
    return (f"{finished}/{total} jobs, {per_minute:.1f} clips/min, ETA {eta:.0f} s, "
            f"{summary.failed} failed")


def _read_record(folder: Path) -> dict:
    try:
        return json.loads((folder / RECORD).read_text(encoding="utf-8"))["jobs"]
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def _write_record(folder: Path, record: dict) -> None:
    write_bytes(folder / RECORD, json.dumps({"version": __version__, "jobs": record},
                                            indent=1).encode())
