"""The studio's work on the same engine as `snhc-gl batch` (a local Dask cluster of worker
processes, or a given scheduler): each clip a `say` job (jobs.job_of reads its request as a
jobs line), its progress sent from the worker through a Dask queue, its files published
under a folder the server names; each photo fitted on a worker too, its bytes in and the
face's out, so no fit runs inside the server.

The whole server is bounded, not only each visit: at most MAX_QUEUED renders waiting or
running, MAX_QUEUED_SECONDS of video planned among them (planned_seconds: an upper
estimate made before any work), and no clip longer than MAX_CLIP_SECONDS (checked on the
worker as it renders, so an estimate that was wrong costs no more than that).

A job's record (clips/ID/job.json) is written as its state changes; a server that starts
again finds each finished clip, and reports one it was rendering as failed: outputs are
published only whole, so nothing half-written is ever served. A record that cannot be read
is skipped with a warning; a render whose files cannot be saved (a full disk) fails with
the reason and frees its place.
"""

from __future__ import annotations

import json
import logging
import re
import secrets
import tempfile
import threading
import time
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

from ..core.errors import SnhcError
from ..engine import CHARACTER_PREFIX, characters, draw_fit, fit_face, limits, write_bytes
from . import batch, jobs, studio_voices
from .options import STUDIO
from .studio_gate import Refused

log = logging.getLogger("snhc_gl")
MAX_ACTIVE = 3  # renders queued or running for one visitor
MAX_QUEUED = 12  # renders queued or running, all visits together
MAX_CLIP_SECONDS = 15 * 60  # of video in one clip
MAX_QUEUED_SECONDS = 90 * 60  # of video planned among the renders queued or running
PROGRESS_EVERY = 0.1  # seconds between progress messages from a worker
FIT_PRIORITY = 10  # a fit runs before the renders queued (theirs is 0)
BREAK = re.compile(r"<break\b[^>]*?time\s*=\s*[\"']\s*([\d.]+)\s*(ms|s)\b", re.IGNORECASE)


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
    planned: float = 0.0  # seconds of video, estimated when it was queued
    face: str = ""  # who speaks, as the page names them
    who: str = ""  # ... and as its gallery does (the bundled face, a character, a photo's id)
    voice: str = ""  # the voice's name ("": the default)
    burned: bool = False  # its subtitles are in the picture (the player shows none over them)


def planned_seconds(text: str, rate_wpm, recording_bytes: int = 0) -> float:
    """An upper estimate of a clip's seconds of video, before any work: its words (a digit
    counted as a word) at the slower of its rate and 80% of the default, its breaks, half a
    second after each sentence; a recording at 8 kB a second (64 kbit/s), at least."""
    if recording_bytes:
        return recording_bytes / 8000
    try:
        rate = min(max(float(rate_wpm or 175), 80.0), 140.0)
    except ValueError:
        rate = 80.0
    words = len(re.findall(r"[^\W\d_]+", text)) + len(re.findall(r"\d", text))
    breaks = sum(min(float(v) / (1000 if unit.lower() == "ms" else 1), 10.0)
                 for v, unit in BREAK.findall(text) if v.count(".") <= 1)
    return words * 60 / rate + breaks + 0.5 * len(re.findall(r"[.!?;:]", text)) + 1.0


def row_of(form, face_of) -> dict:
    """A clip's request as a jobs line's fields, from the page's form (`face_of`: the visit's
    face of an id, or None); SnhcError for a face, character or voice that is not this
    visit's or this studio's."""
    row = {k: str(form[k]) for k in STUDIO if form.get(k) not in (None, "")}
    row["expression"] = f"{form.get('expression', 'neutral')}:{form.get('intensity', 10)}"
    row.update(id=secrets.token_hex(6), trace=True, cues="json", speech_marks=True,
               subtitles=True, stream=True)  # all from the one render
    text = str(form.get("text", "")).strip()
    if len(text) > limits.MAX_STUDIO_TEXT:
        raise SnhcError(f"the text has {len(text):,} characters; the studio speaks at most "
                        f"{limits.MAX_STUDIO_TEXT:,} in one clip: split it into shorter clips")
    if text:
        row["text"] = text
    if row.get("voice") and row["voice"] not in studio_voices.names():
        raise SnhcError(f"the voice {row['voice'][:40]!r} is not one of this studio's voices")
    if form.get("face"):
        face = face_of(str(form["face"]))
        if face is None:
            raise SnhcError("that face is not this visit's; upload it again")
        row["face"] = str(face["model"])
    if form.get("character"):  # a bundled drawn character, instead of the face
        if str(form["character"]) not in characters():
            raise SnhcError(f"there is no bundled character {str(form['character'])[:40]!r}")
        row["face"] = CHARACTER_PREFIX + str(form["character"])
    return row


def render_with_progress(key: str, text, request, outputs, files) -> dict:
    """On a worker: the job rendered as `batch.render_job` does, its progress (frames done,
    in all) put on the Dask queue `key` as it goes; stopped with the job's error past
    MAX_CLIP_SECONDS of video."""
    from distributed import Queue, get_client
    queue, last = Queue(key, client=get_client()), [0.0]

    def progress(done: int, total: int, video_seconds: float, elapsed: float) -> None:
        if max(video_seconds, total / request.fps) > MAX_CLIP_SECONDS:
            raise SnhcError(f"the clip would be longer than {MAX_CLIP_SECONDS // 60} minutes; "
                            "the studio makes shorter ones (split the text)")
        now = time.monotonic()
        if done == total or now - last[0] >= PROGRESS_EVERY:
            queue.put([done, total])
            last[0] = now
    return batch.render_job(text, request, outputs, files, progress)


def fit_on_worker(data: bytes, index: int, name: str, points: dict | None = None) -> dict:
    """On a worker: a photo's bytes fitted (as `snhc-gl fit`: its warnings, a turned head
    or several faces, kept; `points`: feature points by hand, as `fit --points` takes
    them), the face's model (naming the photo `name`) and its mesh drawing back as bytes,
    with the fit's quality (its summary, and what the page says of it); or the error
    line."""
    with tempfile.TemporaryDirectory(prefix="snhc-gl-fit-", dir=batch.scratch_folder()) as here:
        photo = Path(here) / name
        photo.write_bytes(data)
        given = None
        if points is not None:
            given = Path(here) / "points.json"
            given.write_text(json.dumps(points))
        warnings: list[str] = []
        try:
            fitted = fit_face(photo, given, index, warn=warnings.append)
        except SnhcError as exc:
            return {"error": str(exc).replace(str(photo), "the photo")}
        fitted.face.save(photo.with_suffix(".face.json"))
        draw_fit(fitted.face, photo.with_suffix(".mesh.png"), fitted.quality)
        q = fitted.quality
        return {"model": photo.with_suffix(".face.json").read_bytes(),
                "mesh": photo.with_suffix(".mesh.png").read_bytes(),
                "quality": q.summary(), "pose": [q.yaw, q.tilt], "mouth": q.mouth,
                "warnings": [w.replace(str(photo), "the photo") for w in warnings]}


class Renders:
    """The clips of this server, each rendered on the Dask client's cluster, in folders
    the store lists."""

    def __init__(self, client, store):
        self.client, self.store = client, store
        self.folder = store.state / "clips"
        self.clips: dict[str, Clip] = {}
        self.lock = threading.Lock()
        known = {f.name for f in fields(Clip)}
        for folder in store.listed("clips"):
            record = folder / "job.json"
            try:
                data = limits.json_of(record.read_bytes(), str(record))
                clip = Clip(**{k: v for k, v in data.items() if k in known})
                if not isinstance(clip.id, str) or clip.id != folder.name:
                    raise TypeError
            except (OSError, SnhcError, TypeError, AttributeError):
                log.warning("skipped the clip record %s: it cannot be read", record)
                continue
            if clip.state in ("queued", "rendering"):
                clip.state, clip.error = "failed", "the studio stopped during this render"
                self._save(clip)
            self.clips[clip.id] = clip

    def _waiting(self) -> list[Clip]:
        return [c for c in self.clips.values() if c.state in ("queued", "rendering")]

    def active(self, visitor: str) -> int:
        return sum(c.visitor == visitor for c in self._waiting())

    def admit(self, planned: float) -> None:
        """Refused unless the server has room for a clip of `planned` seconds."""
        if planned > MAX_CLIP_SECONDS:
            raise SnhcError(f"the clip would be about {planned / 60:.0f} minutes long; the "
                            f"studio makes clips of up to {MAX_CLIP_SECONDS // 60} minutes "
                            "(split the text)")
        waiting = self._waiting()
        if len(waiting) >= MAX_QUEUED or \
                sum(c.planned for c in waiting) + planned > MAX_QUEUED_SECONDS:
            raise Refused(503, "the studio is busy with other clips; try again in a few "
                          "minutes")

    def of(self, visitor: str) -> list[Clip]:
        return sorted((c for c in self.clips.values() if c.visitor == visitor),
                      key=lambda c: c.created)

    def forget(self, gone) -> None:
        with self.lock:
            for key in [k for k, c in self.clips.items() if gone(c)]:
                del self.clips[key]

    def fit(self, data: bytes, index: int, name: str, points: dict | None = None) -> dict:
        """A photo fitted on the cluster (fit_on_worker), before any render waiting there (a
        visitor waits for it); SnhcError with the fit's message."""
        try:
            result = self.client.submit(fit_on_worker, data, index, name, points, pure=False,
                                        priority=FIT_PRIORITY).result()
        except Exception as exc:  # noqa: BLE001 - the worker was lost
            raise SnhcError(f"the fit failed on its worker ({type(exc).__name__}); try "
                            "again") from None
        if "error" in result:
            raise SnhcError(result["error"])
        return result

    def start(self, clip: Clip, job: jobs.Job) -> None:
        """Render the job in a thread of its own (it waits on the cluster)."""
        with self.lock:
            self.clips[clip.id] = clip
        self.store.record(self.folder / clip.id, 0)
        self._save(clip)
        threading.Thread(target=self._run, args=(clip, job), daemon=True).start()

    def _run(self, clip: Clip, job: jobs.Job) -> None:
        try:
            self._render(clip, job)
        except (Refused, SnhcError) as exc:  # the store is full
            clip.files, clip.state, clip.error = [], "failed", str(exc)
        except OSError as exc:  # its files could not be saved
            clip.files = []
            clip.state, clip.error = "failed", "the studio could not save the clip (" + (
                "its disk is full" if exc.errno == 28 else exc.strerror or "a disk error") + \
                "); try again later"
        except Exception as exc:  # noqa: BLE001 - whatever broke, the clip ends, never hangs
            clip.state, clip.error = "failed", f"the render failed ({type(exc).__name__})"
            log.exception("studio: clip %s", clip.id)
        finally:
            self._save(clip)
            self.store.record(self.folder / clip.id)

    def _render(self, clip: Clip, job: jobs.Job) -> None:
        from distributed import Queue
        key = f"snhc-studio-{clip.id}"
        queue = Queue(key, client=self.client)
        future = self.client.submit(render_with_progress, key, job.text, job.request,
                                    job.outputs, batch.scattered(self.client, job), key=key,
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
            return
        here = self.folder / clip.id
        self.store.room(sum(map(len, result["files"].values())))
        for name, data in result["files"].items():
            write_bytes(here / name, data)
        clip.files, clip.done, clip.state = list(result["files"]), clip.total, "done"

    def _save(self, clip: Clip) -> None:
        try:
            (self.folder / clip.id).mkdir(exist_ok=True)
            write_bytes(self.folder / clip.id / "job.json", json.dumps(asdict(clip)).encode())
        except OSError as exc:  # a full disk: the clip's state is still served from memory
            log.warning("cannot save the clip record %s: %s", clip.id, exc.strerror)
