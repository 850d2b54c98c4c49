"""The studio's renders: jobs on the same engine as `snhc-gl batch` (a local Dask cluster of
worker processes, or a given scheduler), each a `say` job (jobs.job_of reads its request as
a jobs line), its progress sent from the worker through a Dask queue, its files published
under a folder the server names.

A job's record (clips/ID/job.json) is written as its state changes; a server that starts
again finds each finished clip, and reports one it was rendering as failed: outputs are
published only whole, so nothing half-written is ever served.
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..core.files import write_bytes
from . import batch, jobs

MAX_ACTIVE = 3  # renders queued or running for one visitor
PROGRESS_EVERY = 0.1  # seconds between progress messages from a worker


@dataclass
class Clip:
    id: str
    visitor: str
    text: str
    state: str = "queued"  # queued, rendering, done, failed
    done: int = 0
    total: int = 0
    error: str = ""
    files: list[str] = field(default_factory=list)
    created: float = field(default_factory=time.time)


def render_with_progress(key: str, text, request, outputs, files) -> dict:
    """On a worker: the job rendered as `batch.render_job` does, its progress (frames done,
    in all) put on the Dask queue `key` as it goes."""
    from distributed import Queue, get_client
    queue, last = Queue(key, client=get_client()), [0.0]

    def progress(done: int, total: int, video_seconds: float, elapsed: float) -> None:
        now = time.monotonic()
        if done == total or now - last[0] >= PROGRESS_EVERY:
            queue.put([done, total])
            last[0] = now
    return batch.render_job(text, request, outputs, files, progress)


class Renders:
    """The clips of this server, each rendered on the Dask client's cluster."""

    def __init__(self, client, folder: Path):
        self.client, self.folder = client, folder
        self.clips: dict[str, Clip] = {}
        self.lock = threading.Lock()
        for record in sorted(folder.glob("*/job.json")):
            clip = Clip(**json.loads(record.read_text(encoding="utf-8")))
            if clip.state in ("queued", "rendering"):
                clip.state, clip.error = "failed", "the studio stopped during this render"
                self._save(clip)
            self.clips[clip.id] = clip

    def active(self, visitor: str) -> int:
        return sum(c.visitor == visitor and c.state in ("queued", "rendering")
                   for c in self.clips.values())

    def of(self, visitor: str) -> list[Clip]:
        return sorted((c for c in self.clips.values() if c.visitor == visitor),
                      key=lambda c: c.created)

    def start(self, clip: Clip, job: jobs.Job, after=None) -> None:
        """Render the job in a thread of its own (it waits on the cluster); `after(clip,
        folder)` adds what the server makes from the files (subtitles, the stream)."""
        with self.lock:
            self.clips[clip.id] = clip
        self._save(clip)
        threading.Thread(target=self._run, args=(clip, job, after), daemon=True).start()

    def _run(self, clip: Clip, job: jobs.Job, after) -> None:
        from distributed import Queue
        key = f"snhc-studio-{clip.id}"
        queue = Queue(key, client=self.client)
        future = self.client.submit(render_with_progress, key, job.text, job.request,
                                    job.outputs, batch._scattered(self.client, job), key=key,
                                    retries=1, pure=False)
        while not future.done():
            news = queue.get(batch=True)  # what has come, without waiting
            if news:
                clip.done, clip.total = news[-1]
                clip.state = "rendering"
            time.sleep(PROGRESS_EVERY)
        try:
            result = future.result()
        except Exception as exc:  # noqa: BLE001 - the worker was lost twice
            result = {"error": f"its worker failed: {type(exc).__name__}"}
        if "error" in result:
            clip.state, clip.error = "failed", result["error"]
        else:
            here = self.folder / clip.id
            for name, data in result["files"].items():
                write_bytes(here / name, data)
            clip.files = list(result["files"])
            if after is not None:
                clip.files += after(clip, here)
            clip.done, clip.state = clip.total, "done"
        self._save(clip)

    def _save(self, clip: Clip) -> None:
        (self.folder / clip.id).mkdir(exist_ok=True)
        write_bytes(self.folder / clip.id / "job.json", json.dumps(asdict(clip)).encode())
