"""`snhc-gl serve`: the studio, a local web page (Starlette on uvicorn, the `studio` extra)
for making clips without a terminal. The page is static (app/page/: HTML, CSS and plain
JavaScript, nothing fetched from elsewhere); it talks to this server's JSON API:

* GET /api/options: languages, expressions, voices (grouped, studio_voices.py), head and
  gaze styles, the bundled drawn characters, and every option the form offers
  (options.STUDIO, as options.described says them: the page lays out those it knows and
  lists the rest); GET /api/voices/sample?name=NAME: a short WAV of a voice;
* POST /api/faces (a photo; where no face is found in it, the six points the page has the
  visitor click, studio_pictures.CLICKS): fitted on the batch engine, kept for the visit;
  its mesh drawn over it, its thumbnail, and what the page says of the fit; GET
  /api/gallery: the faces to choose from (the bundled face, the characters, the visit's
  photos), GET /api/thumbs/NAME: a bundled one's thumbnail;
* POST /api/clips (the request as a jobs line's fields; a recording, an expressions file
  and a background picture, cut to the clip's shape, optional): a render job on the batch
  engine (studio_jobs.py); GET /api/clips: this
  visit's; GET /api/clips/ID/events: its progress as server-sent events; GET
  /files/ID/NAME: its files (MP4, trace, cues, speech marks, subtitles, the .snhc stream:
  all written by the one render, from one performance).

Safe by default, against the user's other web pages too (studio_gate.py: Host, Origin, a
signed session per visit, bounded bodies and connections): it listens on loopback; on any
other address, or wherever --token is given, every request needs the token. Uploads are
checked from their first bytes and bounded, stored under names the server makes and listed
in its manifest (studio_store.py), which alone is ever counted, served or expired. The
whole server is bounded as well as each visit: renders queued, seconds of video planned,
fits at once, faces kept, progress streams, bytes stored. Errors are the CLI's one-line
messages with no path in them, said in a page user's words where the CLI's are a
programmer's (studio_words.PLAIN: no job id, no remedy only a terminal has), the engine's
own line beside it for the page's details fold and in the server's log.
"""

from __future__ import annotations

import asyncio
import json
import logging
import secrets
import time
from pathlib import Path

from ..core.errors import SnhcError
from ..engine import (GAZE_STYLES, Face, HEAD_STYLES, characters, expression_names,
                      language_table, limits, write_sheets)
from .options import STUDIO, described
from . import studio_jobs, studio_pictures as pictures, studio_voices
from .studio_gate import (MAX_CONNECTIONS, SAFE_METHODS, Gate, Refused, loopback,
                          slow_protocol)
from .studio_jobs import Clip, Renders
from .studio_store import AUDIO_MAGIC, IMAGE_MAGIC, JSON_MAGIC, Store, suffix_of, upload_of
from .studio_words import detail, download_name, plain, shown

log = logging.getLogger("snhc_gl")
PAGE = Path(__file__).parent / "page"
MAX_FACES = 8  # photos a visitor keeps fitted
MAX_ALL_FACES = 64  # photos the studio keeps fitted, all visits together
MAX_FITS = 2  # photos being fitted at once, all visits together
MAX_SHEETS = 1  # faces' contact sheets being drawn at once
MAX_STREAMS = 32  # progress streams open at once, all visits together
FORM = {"max_files": 4, "max_fields": 32, "max_part_size": 2 * limits.MAX_STUDIO_TEXT}


def make_app(state: Path, client, gate: Gate):
    """The Starlette app: clips and uploads under `state` (its manifest), renders and fits
    on `client`'s cluster, every request through `gate`."""
    from starlette.applications import Starlette
    from starlette.exceptions import HTTPException
    from starlette.requests import Request
    from starlette.responses import FileResponse, JSONResponse, Response, StreamingResponse
    from starlette.routing import Mount, Route
    from starlette.staticfiles import StaticFiles

    store = Store(state)
    uploads = state / "uploads"
    renders = Renders(client, store)
    samples = studio_voices.Samples()
    faces: dict[str, dict] = {}  # face id -> {"visitor", "model", "photo", ...}
    busy = {"fits": 0, "sheets": asyncio.Semaphore(MAX_SHEETS), "streams": 0}
    swept = [0.0]  # when expired files were last looked for

    def expire() -> None:
        """The manifest's entries older than a day removed, and forgotten (looked for at
        most once a minute, not on every request)."""
        now = time.time()
        if now - swept[0] < 60:
            return
        swept[0] = now
        store.expire(now)
        renders.forget(lambda clip: not store.owns(store.state / "clips" / clip.id))
        for key in [k for k, f in faces.items() if not store.owns(f["model"])]:
            del faces[key]

    def visitor_of(request: Request) -> str:
        return request.scope["snhc_visitor"]

    def error(message: str, status: int = 400, **more) -> JSONResponse:
        """The message in the page's words, the engine's own (no path) for its details."""
        said, technical = plain(message), detail(message)
        if status < 500 and technical != said:
            log.info("studio: %s", message)
        return JSONResponse({"error": said, "detail": "" if technical == said else technical,
                             **more}, status)

    async def guard(scope, receive, send, app):
        request = Request(scope, receive)
        try:
            scope["snhc_visitor"] = gate.visitor(request)
            if request.method not in SAFE_METHODS:
                gate.admit_body(request)
        except Refused as no:
            await error(str(no), no.status)(scope, receive, send)
            return
        expire()
        if request.method in SAFE_METHODS:
            await app(scope, receive, send)
            return
        async with gate.bodies:  # a body too large or too slow: Refused, in `refused`
            await app(scope, gate.bounded(receive), send)

    async def refused(request: Request, no) -> Response:
        """A Refused request, or Starlette's own (a form with too many fields or files)."""
        if isinstance(no, Refused):
            return error(str(no), no.status)
        return error(no.detail, no.status_code)

    async def page(request: Request) -> Response:
        response = FileResponse(PAGE / "index.html")
        if not visitor_of(request):
            gate.set_cookie(response, gate.new_visit())
        return response

    async def options(request: Request) -> Response:
        langs = language_table()
        langs = langs[:1] + sorted(langs[1:], key=lambda la: la.name)
        return JSONResponse({
            "languages": [[la.code, la.name] for la in langs],
            "expressions": list(expression_names()), "head": list(HEAD_STYLES),
            "gaze": list(GAZE_STYLES), "voices": studio_voices.menu(),
            "characters": characters(),
            "fields": described(STUDIO)})

    async def add_face(request: Request) -> Response:
        visitor = visitor_of(request)
        if sum(f["visitor"] == visitor for f in faces.values()) >= MAX_FACES:
            return error(f"this visit already has {MAX_FACES} faces; reload the page to "
                         "start again", 429)
        try:
            form = await request.form(**FORM)
            index = limits.number(str(form.get("index", 0)), "the face number", 0, 99,
                                  whole=True)
            data = await upload_of(form, "photo", IMAGE_MAGIC, "a photo (PNG, JPEG, GIF, "
                                   "WebP or BMP)")
            points = pictures.clicked_points(str(form["points"])) if form.get("points") \
                else None
        except SnhcError as exc:
            return error(str(exc))
        if len(faces) >= MAX_ALL_FACES or busy["fits"] >= MAX_FITS:
            return error("the studio is busy fitting other photos; try again in a minute", 503)
        busy["fits"] += 1
        try:
            store.room(3 * len(data))
            photo = store.new("uploads", suffix_of(data))
            made = (photo, photo.with_suffix(".face.json"), photo.with_suffix(".mesh.png"),
                    photo.with_suffix(".thumb.jpg"))
            try:
                fitted = await asyncio.to_thread(renders.fit, data, index, photo.name, points)
                for path, what in zip(made, (data, fitted["model"], fitted["mesh"],
                                             pictures.thumbnail(data))):
                    store.write(path, what)
            except BaseException:
                for path in made:  # a photo that was refused is not kept
                    store.remove(path)
                raise
        except SnhcError as exc:  # no face found: the page offers placing points by clicking
            return error(str(exc), **({"points": pictures.CLICKS}
                                      if str(exc).startswith("no face found") else {}))
        finally:
            busy["fits"] -= 1
        mine = sum(f["visitor"] == visitor for f in faces.values())
        faces[photo.stem] = {"visitor": visitor, "model": made[1], "mesh": made[2],
                             "thumb": made[3], "label": f"Your photo {mine + 1}"}
        return JSONResponse({"face": photo.stem, "quality": fitted["quality"],
                             "sentence": pictures.sentence(fitted, points is not None),
                             "warnings": [plain(w) for w in fitted["warnings"]],
                             "mesh": f"/uploads/{photo.stem}.mesh.png"})  # (gallery: the rest)

    def face_of(visitor: str, face_id: str) -> dict | None:
        """The visit's face of that id (None: no such face, or another visit's)."""
        face = faces.get(face_id)
        return face if face is not None and face["visitor"] == visitor else None

    async def picture(request: Request) -> Response:
        """A visit's face's mesh drawing (ID.mesh.png) or thumbnail (ID.thumb.jpg)."""
        face_id, _, kind = request.path_params["name"].partition(".")
        face = face_of(visitor_of(request), face_id)
        kinds = {"mesh.png": "mesh", "thumb.jpg": "thumb"}
        if face is None or kind not in kinds:
            return error("no such face", 404)
        return FileResponse(face[kinds[kind]])

    async def gallery(request: Request) -> Response:
        """The faces to choose from: the bundled ones, then this visit's photos."""
        visitor = visitor_of(request)
        return JSONResponse(pictures.gallery() + [
            {"id": face_id, "label": f["label"], "kind": "photo",
             "thumb": f"/uploads/{face_id}.thumb.jpg"}
            for face_id, f in faces.items() if f["visitor"] == visitor])

    async def thumb(request: Request) -> Response:
        try:
            data = await asyncio.to_thread(pictures.bundled_thumbnail,
                                           request.path_params["name"])
        except KeyError:
            return error("no such face", 404)
        return Response(data, media_type="image/jpeg",
                        headers={"Cache-Control": "private, max-age=3600"})

    async def sheets(request: Request) -> Response:
        """The face's contact sheets (visemes, expressions, a blink), made when first asked
        (one face's at a time)."""
        face_id = request.path_params["face"]
        face = face_of(visitor_of(request), face_id)
        if face is None:
            return error("no such face", 404)
        folder = uploads / f"{face_id}.sheets"
        async with busy["sheets"]:
            if not folder.is_dir():
                store.room(4 * 2 ** 20)
                await asyncio.to_thread(_sheets, face["model"], folder, store)
        kind = request.path_params.get("kind")
        if kind is None:
            return JSONResponse([f"/api/faces/{face_id}/sheets/{p.name}"
                                 for p in sorted(folder.glob("*.png"))])
        if kind not in [p.name for p in folder.glob("*.png")]:
            return error("no such sheet", 404)
        return FileResponse(folder / kind)

    async def add_clip(request: Request) -> Response:
        visitor = visitor_of(request)
        if renders.active(visitor) >= studio_jobs.MAX_ACTIVE:
            return error(f"this visit has {studio_jobs.MAX_ACTIVE} renders waiting; let one "
                         "finish first", 429)
        try:
            form = await request.form(**FORM)
            row = studio_jobs.row_of(form, lambda face_id: face_of(visitor, face_id))
            files = {}
            for key, magic, what in (("audio", AUDIO_MAGIC, "a recording (WAV, MP3, OGG, "
                                      "FLAC, M4A)"),
                                     ("expressions", JSON_MAGIC, "an expressions file (JSON)"),
                                     ("background", IMAGE_MAGIC, "a background picture (PNG, "
                                      "JPEG, GIF, WebP or BMP)")):
                if getattr(form.get(key), "filename", ""):
                    files[key] = await upload_of(form, key, magic, what)
            aspect = str(form.get("aspect", ""))
            if "background" in files:  # the scene cut to the aspect: the video has its size
                files["background"] = await asyncio.to_thread(
                    pictures.framed, files["background"], aspect)
            elif aspect:  # the photo letterboxed into a frame of that shape
                row["size"] = "x".join(map(str, pictures.frame_size(aspect)))
            planned = studio_jobs.planned_seconds(row.get("text", ""), row.get("rate"),
                                                  len(files.get("audio", b"")))
            renders.admit(planned)
            store.room(sum(map(len, files.values())) + 2 ** 20)
            for key, data in files.items():
                row[key] = str(store.write(store.new("uploads", suffix_of(data)), data))
            job = studio_jobs.jobs.job_of(row, Path("the request"))
        except SnhcError as exc:
            return error(str(exc))
        if job.error:
            return error(job.error)
        character, photo = str(form.get("character", "")), str(form.get("face", ""))
        chosen = face_of(visitor, photo)
        clip = Clip(job.id, visitor, row.get("text", ""), planned=planned,
                    face=pictures.character_label(character) if character else (
                        chosen["label"] if chosen else pictures.BUNDLED_LABEL),
                    who=character or (photo if chosen else pictures.BUNDLED),
                    voice=row.get("voice", ""),
                    burned=bool(job.request.look.burn_subtitles))
        renders.start(clip, job)
        return JSONResponse({"clip": clip.id})

    async def list_clips(request: Request) -> Response:
        return JSONResponse([shown(c) for c in renders.of(visitor_of(request))])

    async def events(request: Request) -> Response:
        clip = renders.clips.get(request.path_params["clip"])
        if clip is None or clip.visitor != visitor_of(request):
            return error("no such clip", 404)
        if busy["streams"] >= MAX_STREAMS:
            return error("too many pages are following clips; close some tabs", 503)

        async def stream():
            last = None
            while True:
                now = json.dumps(shown(clip))
                if now != last:
                    yield f"data: {now}\n\n"
                    last = now
                if clip.state in ("done", "failed"):
                    return
                await asyncio.sleep(0.1)

        class Followed(StreamingResponse):  # counted from now until its last byte
            async def __call__(self, scope, receive, send):
                try:
                    await super().__call__(scope, receive, send)
                finally:
                    busy["streams"] -= 1
        busy["streams"] += 1
        return Followed(stream(), media_type="text/event-stream",
                        headers={"Cache-Control": "no-store"})

    async def voice_sample(request: Request) -> Response:
        try:
            data = await samples.wav(request.query_params.get("name", "")[:100])
        except SnhcError as exc:
            return error(str(exc), 404)
        return Response(data, media_type="audio/wav",
                        headers={"Cache-Control": "private, max-age=3600"})

    async def file(request: Request) -> Response:
        clip = renders.clips.get(request.path_params["clip"])
        name = request.path_params["name"]
        if clip is None or clip.visitor != visitor_of(request) or name not in clip.files:
            return error("no such file", 404)
        return FileResponse(state / "clips" / clip.id / name,
                            filename=download_name(clip, name))

    routes = [Route("/", page), Route("/api/options", options),
              Route("/api/faces", add_face, methods=["POST"]),
              Route("/uploads/{name}", picture), Route("/api/gallery", gallery),
              Route("/api/thumbs/{name}", thumb), Route("/api/faces/{face}/sheets", sheets),
              Route("/api/faces/{face}/sheets/{kind}", sheets),
              Route("/api/clips", add_clip, methods=["POST"]),
              Route("/api/clips", list_clips), Route("/api/clips/{clip}/events", events),
              Route("/api/voices/sample", voice_sample),
              Route("/files/{clip}/{name}", file),
              Mount("/page", StaticFiles(directory=PAGE))]
    inner = Starlette(routes=routes, exception_handlers={Refused: refused,
                                                              HTTPException: refused})

    async def app(scope, receive, send):
        if scope["type"] == "http":
            await guard(scope, receive, send, inner)
        elif scope["type"] == "lifespan":
            await inner(scope, receive, send)
    return app


def _sheets(model: Path, folder: Path, store: Store) -> None:
    """The face's sheets drawn in a folder of their own, then renamed into place whole."""
    import shutil
    import tempfile
    made = Path(tempfile.mkdtemp(prefix=folder.name + ".", dir=folder.parent))
    try:
        write_sheets(Face.load(model), made)
        made.rename(folder)
    finally:
        shutil.rmtree(made, ignore_errors=True)  # renamed: nothing is left there
    store.record(folder)


def serve(host: str, port: int, state: Path, workers: int | None, scheduler: str | None,
          token: str | None, announce=print) -> None:
    """Run the studio until interrupted."""
    try:
        import uvicorn
    except ImportError:
        raise SnhcError("serve needs the studio extra: pip install 'snhc-gl[studio]'") from None
    if not loopback(host) and token is None:
        token = secrets.token_urlsafe(18)
    address = None if scheduler is None else studio_jobs.batch.scheduler_address(scheduler)
    state = Path(state)
    state.mkdir(parents=True, exist_ok=True)
    with studio_jobs.batch.cluster(workers, address, False) as client:
        app = make_app(state, client, Gate(state, host, port, token))
        where = f"http://{host}:{port}/" + (f"?token={token}" if token is not None else "")
        announce(f"snhc-gl studio: {where}" + ("" if token is None else
                                              "  (the token is required)"))
        uvicorn.run(app, host=host, port=port, log_level="warning", http=slow_protocol(),
                    limit_concurrency=MAX_CONNECTIONS, timeout_keep_alive=5,
                    h11_max_incomplete_event_size=16 * 1024, lifespan="off")
