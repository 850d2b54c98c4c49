"""The one place that wires the stages together: text -> phonemes -> speech -> keyframes ->
tweens -> vertices -> rendered frames -> sinks (MP4, PNG frames, WAV, trace)."""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from pathlib import Path

import logging

import numpy as np

from . import animate, idle, speech, ttp
from . import expression as expr
from .errors import SnhcError
from .expression import NEUTRAL, Expression
from .face import Face, default_face
from .phonetics import SILENCE, split_diphthong, viseme_of
from .render import FrameGeometry, Placement, Renderer
from .stream.codec import Header, Utterance
from .stream.session import StreamWriter, read_all
from .video import (Mp4Sink, PngSink, check_writable, read_wav, write_bytes, write_text,
                    write_wav)

MIN_SIZE, MAX_SIZE = 64, 4096
log = logging.getLogger("snhc_gl")


@dataclass(frozen=True)
class SayOptions:
    output: Path | None = None  # MP4
    face: Path | None = None  # a face model (FACE.json) or a photo with one beside it
    size: tuple[int, int] | None = None  # default: the photo's size
    fps: float = 30.0
    seed: int = 0
    rate_wpm: int = speech.DEFAULT_RATE_WPM
    pitch: int = speech.DEFAULT_PITCH
    trace: Path | None = None
    frames: Path | None = None  # folder for PNG frames
    wav: Path | None = None
    renderer: str = "gl"
    expression: Expression = NEUTRAL  # at the start; inline tags change it
    blinks: bool = True
    brows: bool = True  # brow raises on stressed words
    face_index: int = 0  # with a photo of several faces
    background: Path | None = None  # a scene to compose the head into
    place: tuple[float, float, float] | None = None  # X, Y of the head's centre, SCALE
    fap: Path | None = None  # MPEG-4 .fap export
    fap_fps: float | None = None  # its frame rate (default: the video's)
    cues: Path | None = None  # Rhubarb cues: .tsv, .json or .dat
    speech_marks: Path | None = None  # Amazon Polly speech marks: .jsonl
    visemes: Path | None = None  # Oculus/OpenXR viseme weights per frame: .csv


@dataclass(frozen=True)
class SayResult:
    frame_count: int
    audio_seconds: float
    render_seconds: float
    size: tuple[int, int]

    @property
    def real_time_factor(self) -> float:
        return self.audio_seconds / max(self.render_seconds, 1e-9)


def cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "snhc-gl" / "faces"


def fit_face(photo: Path, points: Path | None = None, face_index: int = 0) -> "fit.Fitted":
    """Fit the model to a photo (landmarks, or feature points from a JSON file): the face
    and the fit's quality."""
    from . import fit
    photo = Path(photo)
    if not photo.is_file():
        raise SnhcError(f"{photo} does not exist or is not a file")
    known = None
    if points is not None:
        try:
            raw = json.loads(Path(points).read_text(encoding="utf-8"))
            known = {str(k): np.array(v, float).reshape(2) for k, v in raw.items()}
        except (OSError, ValueError, AttributeError, TypeError) as exc:
            raise SnhcError(f"cannot read --points {points}: {exc}; give JSON of MPEG-4 "
                            'names to [x, y] pixels, e.g. {"3.5": [300, 190], ...}') from None
    return fit.fit_photo(photo, known, face_index, warn=lambda m: log.warning("%s", m))


def load_face(path: Path | None, face_index: int = 0) -> Face:
    """The bundled face; a face model (.json); or a photo, with its model beside it
    (PHOTO.face.json) or fitted now and cached by the photo's hash."""
    if path is None:
        return default_face()
    path = Path(path)
    if not path.is_file():
        raise SnhcError(f"--face {path} does not exist or is not a file")
    if path.suffix.lower() == ".json":
        return Face.load(path)
    from .face import load_photo
    load_photo(path)  # a clear error for what is not an image
    beside = path.with_suffix(".face.json")
    if beside.is_file():
        return Face.load(beside)
    import hashlib
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:20]
    from .fit import FIT_VERSION  # a fit by older fitting code is not reused
    cached = cache_dir() / f"{digest}-{face_index}-v{FIT_VERSION}.face.json"
    if cached.is_file():
        try:
            face = Face.load(cached)
            if face.photo.is_file():
                return face
        except SnhcError:
            pass  # a stale or broken cache entry: fit again
    face = fit_face(path, None, face_index).face
    try:
        cached.parent.mkdir(parents=True, exist_ok=True)
        face.save_atomic(cached)
    except OSError:
        pass  # no cache is no error
    return face


def output_size(face: Face, size: tuple[int, int] | None) -> tuple[int, int]:
    if size is None:  # the photo's own size, trimmed to even numbers for yuv420p
        w, h = face.size
        return w - w % 2, h - h % 2
    w, h = size
    for v in (w, h):
        if not MIN_SIZE <= v <= MAX_SIZE:
            raise SnhcError(f"--size {w}x{h} is out of range; each side must be "
                            f"{MIN_SIZE}-{MAX_SIZE} pixels")
    if w % 2 or h % 2:
        raise SnhcError(f"--size {w}x{h} has an odd side; H.264 (yuv420p) needs even sides")
    return w, h


RENDERERS = ("gl", "cpu", "cpu-inverse")


def make_renderer(kind: str, face: Face, size: tuple[int, int]) -> Renderer:
    """gl: moderngl (the default); cpu: the paper's forward mapping + NSAT; cpu-inverse:
    inverse mapping with bilinear sampling. The pipeline does not care which."""
    if kind == "gl":
        from .render.gl import GlRenderer
        return GlRenderer(face, size)
    if kind in ("cpu", "cpu-inverse"):
        from .render.cpu import CpuRenderer
        return CpuRenderer(face, size, "forward" if kind == "cpu" else "inverse")
    raise SnhcError(f"unknown renderer {kind!r}; use one of {', '.join(RENDERERS)}")


def composer(face: Face, scene: np.ndarray, place: tuple[float, float, float] | None):
    """A GL renderer that draws the head into `scene`: the photo scaled by SCALE with the
    head's centre (the outer ring's centroid) at X, Y (default: centred, fitting the scene)."""
    from .render.gl import GlRenderer
    h, w = scene.shape[:2]
    ring = np.array([face.point(n) for n in face.names if n.startswith("ring.")])
    centre = ring.mean(axis=0)
    if place is None:
        extent = ring.max(axis=0) - ring.min(axis=0)
        scale = 0.8 * min(w / extent[0], h / extent[1])
        x, y = w / 2, h / 2
    else:
        x, y, scale = place
    placement = Placement((w, h), scale, (x - centre[0] * scale, y - centre[1] * scale))
    return GlRenderer(face, (w, h), scene=scene, placement=placement)


def _check_outputs(opts: SayOptions) -> None:
    if not 1 <= opts.fps <= 120:
        raise SnhcError(f"--fps {opts.fps:g} is out of range; give 1-120")
    for target in (opts.output, opts.trace, opts.wav, opts.fap, opts.cues, opts.speech_marks,
                   opts.visemes):
        if target is not None:
            check_writable(Path(target))
    if opts.frames is not None:
        check_writable(Path(opts.frames) / "frame_00000.png" if Path(opts.frames).is_dir()
                       else Path(opts.frames))
    if opts.fap_fps is not None and not 1 <= opts.fap_fps <= 120:
        raise SnhcError(f"--fap-fps {opts.fap_fps:g} is out of range; give 1-120")
    for target, endings in _cue_exports(opts):
        if Path(target).suffix.lower() not in endings:
            raise SnhcError(f"{target}: this export writes {', '.join(endings)} files")


def _cue_exports(opts: SayOptions) -> list[tuple[Path, tuple[str, ...]]]:
    """The cue exports asked for, each with the file endings it writes."""
    asked = ((opts.cues, (".tsv", ".json", ".dat")), (opts.speech_marks, (".jsonl",)),
             (opts.visemes, (".csv",)))
    return [(Path(t), kinds) for t, kinds in asked if t is not None]


def _stage(opts: SayOptions):
    """The face, the output size and the renderer's maker, all checked."""
    face = load_face(opts.face, opts.face_index)
    scene = None
    if opts.background is not None:
        from .face import load_photo
        if not Path(opts.background).is_file():
            raise SnhcError(f"--background {opts.background} does not exist or is not a file")
        scene = np.asarray(load_photo(opts.background))
        if opts.size is not None:
            raise SnhcError("--size and --background do not go together: the video has the "
                            "scene's size")
        if opts.renderer != "gl":
            raise SnhcError("composing into a --background needs --renderer gl")
    elif opts.place is not None:
        raise SnhcError("--place needs --background SCENE")
    size = output_size(face, opts.size) if scene is None else \
        (scene.shape[1] - scene.shape[1] % 2, scene.shape[0] - scene.shape[0] % 2)

    def make():
        return make_renderer(opts.renderer, face, size) if scene is None else \
            composer(face, scene[:size[1], :size[0]], opts.place)
    return face, size, make


def say(text: str, opts: SayOptions,
        progress: Callable[[int, int, float, float], None] | None = None) -> SayResult:
    """Render `text` spoken by the face into the sinks `opts` names.

    Everything the user gave is checked before any work, and every output is written under
    a temporary name and renamed when complete."""
    _check_outputs(opts)
    face, size, make = _stage(opts)
    tokens, spoken, utterance = compose(text, opts)
    frames = animate.animate(utterance.timeline, spoken.duration, opts.fps, utterance.life)
    result = _render(face, size, make, frames, (spoken.samples, spoken.sample_rate),
                     spoken.duration, opts, phoneme_entries(spoken.phonemes), progress)
    if opts.fap is not None:
        from . import fapfile
        stream = fap_stream(frames, opts.fps, spoken.duration, opts.fap_fps or opts.fps)
        write_text(Path(opts.fap), fapfile.write(stream))
    if _cue_exports(opts):
        from . import exporters
        cues = cues_of(text, tokens, spoken, frames, opts)
        for target, kinds in _cue_exports(opts):
            exporters.export(cues, target, kinds)
    return result


def compose(text: str, opts: SayOptions
            ) -> tuple[tuple[ttp.Token, ...], speech.Speech, Utterance]:
    """What the face will do for `text`: its words, its speech, and all of it as the
    parameter stream carries it (phoneme timeline, expressions, blinks, brow raises)."""
    if not 0 <= opts.seed < 2 ** 32:
        raise SnhcError(f"--seed {opts.seed} is out of range; give 0-{2 ** 32 - 1}")
    tokens = ttp.transcribe(text)
    spoken = speech.synthesize(tokens, opts.rate_wpm, opts.pitch)
    life = life_of(tokens, spoken, opts)
    return tokens, spoken, Utterance(opts.seed, tokens, spoken.phonemes, life,
                                     len(spoken.samples))


def stream_header(face: Face, opts: SayOptions) -> Header:
    if not 1 <= opts.fps <= 120:
        raise SnhcError(f"--fps {opts.fps:g} is out of range; give 1-120")
    return Header(opts.fps, face.identity, opts.rate_wpm, opts.pitch, speech.VOICE,
                  speech.SAMPLE_RATE)


@dataclass(frozen=True)
class EncodeResult:
    size_bytes: int
    audio_seconds: float
    cost: dict[str, float]  # part -> bits of information

    @property
    def bits_per_second(self) -> float:
        return 8 * self.size_bytes / max(self.audio_seconds, 1e-9)


def encode(text: str, opts: SayOptions, target: Path | None) -> tuple[bytes, EncodeResult]:
    """`text` as a parameter stream (header, one utterance, end), written to `target`
    (None: only returned). Nothing is rendered; the face is named by its identity."""
    if target is not None:
        check_writable(Path(target))
    face = load_face(opts.face, opts.face_index)
    writer = StreamWriter(stream_header(face, opts))
    _, spoken, utterance = compose(text, opts)
    data = writer.utterance(utterance) + writer.end()
    if target is not None:
        write_bytes(Path(target), data)
    return data, EncodeResult(len(data), spoken.duration, writer.cost)


def check_stream_face(header: Header, face: Face, opts: SayOptions) -> None:
    """A stream may be drawn with the face it names; with another only if the user gave
    one (--face), and then with a warning."""
    if face.identity != header.face_id:
        if opts.face is None:
            raise SnhcError(f"the stream was made for face {header.face_id.hex()}, not the "
                            "bundled one; give the sender's face with --face FACE.json")
        log.warning("the stream was made for face %s; rendering it with %s (%s) instead",
                    header.face_id.hex(), opts.face, face.identity.hex())


def stream_face(header: Header, opts: SayOptions) -> tuple[Face, tuple[int, int], Callable]:
    """The face, size and renderer for a stream (check_stream_face)."""
    face, size, make = _stage(opts)
    check_stream_face(header, face, opts)
    return face, size, make


def realise(header: Header, u: Utterance, opts: SayOptions
            ) -> tuple[SayOptions, list[animate.Frame], np.ndarray]:
    """What a receiver draws and plays for one utterance: the sender's frames, by the same
    code from the same events, and the speech resynthesised from the phonemes."""
    if header.voice != speech.VOICE or header.sample_rate != speech.SAMPLE_RATE:
        raise SnhcError(f"the stream's voice {header.voice} at {header.sample_rate} Hz is "
                        f"not this snhc-gl's ({speech.VOICE} at {speech.SAMPLE_RATE} Hz)")
    opts = replace(opts, fps=header.fps, seed=u.seed, rate_wpm=header.rate_wpm,
                   pitch=header.pitch)
    spoken = speech.synthesize(u.tokens, header.rate_wpm, header.pitch)
    samples = spoken.samples
    if spoken.phonemes != u.timeline or len(samples) != u.samples:
        log.warning("the resynthesised speech differs from the sender's (another espeak-ng?);"
                    " the face follows the sender's timing")
        samples = _fit_length(samples, u.samples)
    frames = animate.animate(u.timeline, u.samples / header.sample_rate, header.fps, u.life)
    return opts, frames, samples


def render_utterance(header: Header, u: Utterance, opts: SayOptions, stage=None,
                     progress=None) -> SayResult:
    """Render one received utterance into the sinks `opts` names, as `say` would have."""
    _check_outputs(opts)
    face, size, make = stage or stream_face(header, opts)
    opts, frames, samples = realise(header, u, opts)
    return _render(face, size, make, frames, (samples, header.sample_rate),
                   u.samples / header.sample_rate, opts, phoneme_entries(u.timeline),
                   progress)


def decode(data: bytes, opts: SayOptions, progress=None) -> SayResult:
    """Render a stream: one utterance exactly as its sender would have; several one after
    another in one video, each starting on a frame."""
    got, reader = read_all(data)
    if not got:
        raise SnhcError(f"no utterance could be decoded from the stream ({len(data)} bytes, "
                        f"{reader.packets.rejected} damaged packet(s)); is it an .snhc file?")
    if len({(h.fps, h.face_id) for h, _ in got}) > 1:
        raise SnhcError("the stream changes frame rate or face midway; decode its parts "
                        "separately")
    header = got[0][0]
    _check_outputs(replace(opts, fps=header.fps))
    stage = stream_face(header, opts)
    if len(got) == 1:
        return render_utterance(header, got[0][1], opts, stage, progress)
    frames: list[animate.Frame] = []
    audio: list[np.ndarray] = []
    phonemes: list[dict] = []
    for h, u in got:
        _, part, samples = realise(h, u, opts)
        offset = len(frames) / h.fps
        # Each utterance gets the whole frames its audio needs (its last frame held), and
        # its audio is padded to them: the next one starts on a frame, nothing overlaps.
        n = max(len(part), math.ceil(u.samples / h.sample_rate * h.fps - 1e-9))
        part += [part[-1]] * (n - len(part))
        end = round((len(frames) + n) / h.fps * h.sample_rate)
        audio.append(_fit_length(samples, end - sum(len(a) for a in audio)))
        frames += [replace(f, index=len(frames) + k, time=offset + k / h.fps)
                   for k, f in enumerate(part)]
        phonemes += [{**e, "start": round(e["start"] + offset, 6),
                      "end": round(e["end"] + offset, 6)} for e in phoneme_entries(u.timeline)]
    samples = np.concatenate(audio)
    opts = replace(opts, fps=header.fps, seed=got[0][1].seed)
    return _render(*stage, frames, (samples, header.sample_rate),
                   len(samples) / header.sample_rate, opts, phonemes, progress)


def send(address: tuple[str, int], texts: Iterable[str], opts: SayOptions,
         skip_bad: bool = False) -> tuple[int, int]:
    """Speak each text to a receiver or relay as one utterance, sent as soon as it is
    ready (seeds opts.seed, +1, +2, ...). `skip_bad`: a text with nothing to say is skipped
    with a warning (typed lines) instead of ending the session. Returns (utterances,
    bytes sent)."""
    from .stream import link
    face = load_face(opts.face, opts.face_index)
    writer = StreamWriter(stream_header(face, opts))
    count = 0

    def packets():
        nonlocal count
        for i, text in enumerate(texts):
            try:
                _, _, u = compose(text, replace(opts, seed=(opts.seed + i) % 2 ** 32))
            except SnhcError as exc:
                if not skip_bad:
                    raise
                log.warning("skipped %r: %s", text[:40], exc)
                continue
            count += 1
            yield writer.utterance(u)
        yield writer.end()
    sent = link.send(address, writer.header_packet(), packets())
    return count, sent


def receive(sock, folder: Path, opts: SayOptions, trace: bool = False, wav: bool = False,
            announce: Callable[[str], None] = lambda m: None):
    """Render each utterance that arrives on `sock` into folder/0001.mp4, 0002.mp4, ...
    (with .json traces and .wav speech if asked) as soon as it is in. Numbering goes on
    after the files already in the folder, so an earlier session's are kept."""
    from .stream import link
    stages: dict[bytes, tuple] = {}
    taken = [int(p.stem) for p in Path(folder).glob("[0-9][0-9][0-9][0-9]*.mp4")
             if p.stem.isdigit()]
    count = max(taken, default=0)

    def show(header: Header, u: Utterance) -> None:
        nonlocal count
        count += 1
        name = Path(folder) / f"{count:04d}"
        o = replace(opts, output=name.with_suffix(".mp4"),
                    trace=name.with_suffix(".json") if trace else None,
                    wav=name.with_suffix(".wav") if wav else None)
        if header.face_id not in stages:
            stages[header.face_id] = stream_face(header, opts)
        result = render_utterance(header, u, o, stages[header.face_id])
        announce(f"{o.output.name}: {result.audio_seconds:.2f} s, {u.text}")
    return link.receive(sock, show)


def _fit_length(samples: np.ndarray, n: int) -> np.ndarray:
    """`samples` cut or padded with silence to n."""
    return np.concatenate([samples[:n], np.zeros(max(0, n - len(samples)), samples.dtype)])


def _render(face: Face, size, make, frames: list[animate.Frame], audio, duration: float,
            opts: SayOptions, phonemes: list[dict], progress=None) -> SayResult:
    """The frame loop every command shares: deform, render, feed the sinks, trace."""
    started = time.perf_counter()
    renderer = make()
    sinks: list = []
    trace_frames: list[dict] | None = [] if opts.trace is not None else None
    with tempfile.TemporaryDirectory() as scratch:
        try:
            if opts.output is not None:
                wav = None
                if audio is not None:
                    wav = Path(scratch) / "speech.wav"
                    write_wav(wav, *audio)
                sinks.append(Mp4Sink(Path(opts.output), size, opts.fps, wav))
            if opts.frames is not None:
                sinks.append(PngSink(Path(opts.frames)))
            for fr in frames:
                geometry = FrameGeometry.of(face, fr.faps)
                image = renderer.render_frame(geometry)
                for sink in sinks:
                    sink.write(image)
                if trace_frames is not None:
                    trace_frames.append(_trace_frame(face, renderer.placement, fr,
                                                      geometry.vertices))
                if progress is not None:
                    progress(fr.index + 1, len(frames), (fr.index + 1) / opts.fps,
                             time.perf_counter() - started)
            while sinks:
                sinks[0].close()
                sinks.pop(0)
        finally:
            for sink in sinks:
                sink.abort()
            renderer.close()
    elapsed = time.perf_counter() - started
    if opts.wav is not None and audio is not None:
        write_wav(Path(opts.wav), *audio)
    if trace_frames is not None:
        _write_json(Path(opts.trace), _trace(face, renderer.placement, opts, duration,
                                             phonemes, trace_frames))
    return SayResult(len(frames), duration, elapsed, size)


def fap_stream(frames: list[animate.Frame], fps: float, duration: float, out_fps: float):
    """The frames as an MPEG-4 FAP stream at `out_fps`: FAP 1 on MPEG-4's 15 visemes, FAP 2
    with the intensity scaled from 0-15 to 0-63, and the low-level FAPs each frame used.
    Resampling takes the nearest frame's FAP 1/2 and interpolates the low-level FAPs."""
    from .fapfile import FapFrame, FapStream
    from .phonetics import PAPER_TO_MPEG4
    # A FAP is written wherever the frame uses it, and also wherever FAP 1 or 2 would imply
    # a value the frame does not have (a reader fills unsent FAPs from them): the stream then
    # plays back exactly.
    n = animate.frame_count(duration, out_fps) if out_fps != fps else len(frames)
    out = []
    for k in range(n):
        x = k * fps / out_fps
        i = min(int(x), len(frames) - 1)
        j = min(i + 1, len(frames) - 1)
        a = x - i if out_fps != fps else 0.0
        faps = np.rint((1 - a) * frames[i].faps + a * frames[j].faps)
        near = frames[min(int(round(x)), len(frames) - 1)]
        v = near.viseme
        e = near.expression
        fap1 = (PAPER_TO_MPEG4[v.viseme_select1], PAPER_TO_MPEG4[v.viseme_select2],
                v.viseme_blend)
        fap2 = (e.select, round(e.intensity * 63 / 15), 0, 0)
        used = np.nonzero(faps)[0].tolist() + np.nonzero(implied_faps(fap1, fap2))[0].tolist()
        out.append(FapFrame(k, {n_: float(faps[n_]) for n_ in sorted(set(used)) if n_ >= 3},
                            fap1, fap2))
    return FapStream(out_fps, out)


def implied_faps(fap1, fap2) -> np.ndarray:
    """The low-level FAPs that FAP 1 (select1, select2, blend on MPEG-4's visemes) and FAP 2
    (select1, intensity1, select2, intensity2, intensities 0-63) stand for."""
    from .fap import N_FAPS, viseme_faps
    from .phonetics import MPEG4_TO_PAPER
    out = np.zeros(N_FAPS + 1)
    if fap1 is not None:
        s1, s2, blend = fap1
        table = viseme_faps()
        out += blend / 63 * table[MPEG4_TO_PAPER[s1]] + \
            (1 - blend / 63) * table[MPEG4_TO_PAPER[s2]]
    if fap2 is not None:
        e1, i1, e2, i2 = fap2
        for e, i in ((e1, i1), (e2, i2)):
            if e and i:
                out += expr.expression_faps()[e] * (i / 63)
    return out


def frames_from_fap(stream) -> tuple[list[animate.Frame], list[int]]:
    """Frames to render from a FAP stream, and the FAPs in it that a 2-D head cannot show.

    A frame's low-level FAPs are taken as they are; FAP 1 (the viseme blend) and FAP 2 (the
    expressions) fill in the FAPs the frame does not give itself, through the same viseme
    and expression definitions as speech."""
    from .face import constrain, influence_table
    from .phonetics import MPEG4_TO_PAPER
    drawable = set(influence_table()) | {44, 48, 49, 50}
    ignored: set[int] = set()
    out = []
    for k, fr in enumerate(stream.frames):
        v1 = v2 = 0
        blend = 63
        if fr.viseme is not None:
            s1, s2, blend = fr.viseme
            v1, v2 = MPEG4_TO_PAPER[s1], MPEG4_TO_PAPER[s2]
        shown = expr.NEUTRAL
        if fr.expression is not None and fr.expression[0]:
            shown = expr.Expression(fr.expression[0], round(fr.expression[1] * 15 / 63))
        faps = implied_faps(fr.viseme, fr.expression)
        for n, value in fr.values.items():
            faps[n] = value
            if n not in drawable:
                ignored.add(n)
        faps = constrain(np.rint(faps))
        vis = animate.VisemeFrame(v1, v2, blend, faps)
        out.append(animate.Frame(k, k / stream.fps, vis, shown, 0.0, 0.0, faps))
    return out, sorted(ignored)


def render_fap(path: Path, opts: SayOptions, audio_path: Path | None = None,
               progress=None) -> SayResult:
    """Animate the face from a .fap file (with its audio, if given)."""
    from . import fapfile
    from .fap import fap_table
    stream = fapfile.read(path)
    if not stream.frames:
        raise SnhcError(f"{path} has no frames to render")
    opts = replace(opts, fps=stream.fps)
    _check_outputs(opts)
    audio = None
    if audio_path is not None:
        audio = read_wav(Path(audio_path))
    face, size, make = _stage(opts)
    frames, ignored = frames_from_fap(stream)
    if ignored:
        names = ", ".join(f"{n} {fap_table()[n].name}" for n in ignored)
        log.warning("ignored FAPs a 2-D head cannot show: %s", names)
    duration = len(frames) / stream.fps
    return _render(face, size, make, frames, audio, duration, opts, [], progress)


def cues_of(text: str, tokens, spoken: speech.Speech, frames: list[animate.Frame],
            opts: SayOptions):
    from .exporters import Cues
    words = [(w.text, w.origin or w.text) for w in ttp.words_of(tokens)]
    starts: dict[int, float] = {}
    for p in spoken.phonemes:
        starts.setdefault(p.word_index, p.start)
    return Cues(text=text,
                words=[(w, o, starts.get(i, 0.0)) for i, (w, o) in enumerate(words)],
                phonemes=[(p.symbol, p.start, p.end) for p in spoken.phonemes],
                frames=[(f.time, f.viseme.viseme_select1, f.viseme.viseme_select2,
                         f.viseme.viseme_blend) for f in frames],
                fps=opts.fps, duration=spoken.duration,
                sound_file=str(opts.wav or opts.output or ""))


def life_of(tokens: tuple[ttp.Token, ...], spoken: speech.Speech, opts: SayOptions
            ) -> animate.Life:
    """The expression script (start + inline tags), blinks and brow raises of an utterance."""
    first_phoneme: dict[int, float] = {}
    for seg in spoken.phonemes:
        first_phoneme.setdefault(seg.word_index, seg.start)
    speech_end = max((p.end for p in spoken.phonemes if p.word_index >= 0), default=0.0)
    changes = []
    words_seen = 0
    for tok in tokens:
        if isinstance(tok, ttp.Mark):  # the expression starts with the next word
            when = first_phoneme.get(words_seen, speech_end)
            changes.append(expr.Change(when, tok.expression))
        elif isinstance(tok, ttp.Word):
            words_seen += 1
    content = {i for i, w in enumerate(ttp.words_of(tokens))
               if w.source != "weak form" and len(w.sounds) >= 3}
    return animate.Life(
        start=opts.expression, changes=tuple(changes),
        blinks=tuple(idle.blinks(opts.seed, spoken.duration)) if opts.blinks else (),
        brows=tuple(idle.brow_raises(opts.seed, spoken.phonemes, content)) if opts.brows
        else ())


def _trace_frame(face: Face, placement: Placement, fr: animate.Frame,
                 vertices: np.ndarray) -> dict:
    points = placement.apply(vertices)
    gap = [float(face.point(lower, points)[1] - face.point(upper, points)[1])
           for upper, lower in (("3.1", "3.3"), ("3.2", "3.4"))]
    return {
        "time": round(fr.time, 6),
        "viseme_select1": fr.viseme.viseme_select1,
        "viseme_select2": fr.viseme.viseme_select2,
        "viseme_blend": fr.viseme.viseme_blend,
        "expression_select": fr.expression.select,
        "expression_intensity": fr.expression.intensity,
        "blink": round(fr.blink, 4),
        "brow_raise": round(fr.brow, 4),
        "eyelid_gap": [round(g, 3) for g in gap],
        "points": face.feature_points(points),
    }


def phoneme_entries(timeline: tuple[speech.Timed, ...]) -> list[dict]:
    """The trace's phoneme list: diphthongs as their two parts, each with its viseme."""
    out = []
    for seg in timeline:
        if seg.symbol == SILENCE:
            out.append({"symbol": SILENCE, "viseme": 0, "start": round(seg.start, 6),
                        "end": round(seg.end, 6), "word": ""})
            continue
        parts = split_diphthong(seg.symbol, seg.start, seg.end)
        for part, start, end in parts:
            entry = {"symbol": seg.symbol, "viseme": viseme_of(part),
                     "start": round(start, 6), "end": round(end, 6), "word": seg.word,
                     "stress": seg.stress}
            if len(parts) > 1:
                entry["part"] = part
            out.append(entry)
    return out


def _trace(face: Face, placement: Placement, opts: SayOptions, duration: float,
           phonemes: list[dict], frames: list[dict]) -> dict:
    """The machine-readable truth of what was drawn (README: The trace)."""
    return {
        "fps": opts.fps,
        "size": list(placement.out_size),
        "seed": opts.seed,
        "audio_seconds": round(duration, 6),
        "frame_count": len(frames),
        "fapu": {k: round(v * placement.scale, 3) for k, v in face.fapu.as_dict().items()},
        "phonemes": phonemes,
        "frames": frames,
    }


def _write_json(path: Path, data: dict) -> None:
    write_text(path, json.dumps(data, separators=(",", ":")))


def terminal_progress() -> Callable[[int, int, float, float], None] | None:
    """A progress line on stderr (frames, x real time) when it is a terminal; else None."""
    if not sys.stderr.isatty():
        return None

    def show(done: int, total: int, video_seconds: float, elapsed: float) -> None:
        end = "\n" if done == total else ""
        print(f"\rframe {done}/{total}  {video_seconds / max(elapsed, 1e-9):.1f}x real time",
              end=end, file=sys.stderr, flush=True)
    return show
