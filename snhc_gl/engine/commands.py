"""The commands: say, encode, decode, send, receive, render a .fap or Moho track. Every one
is: a performance prepared from its source (performances.py), its frames sampled
(animation/animate.py), played through the one frame loop into its sinks (frame_loop.py,
outputs/sinks.py). docs/architecture.md has the map."""

from __future__ import annotations

import functools
import logging
import tempfile
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

from ..animation import sampling
from ..core.errors import SnhcError
from ..core.expression_library import using
from ..core.files import check_writable, claim_numbered, write_bytes
from ..core.performance import Performance
from .frame_loop import Played, Stage, play
from .performances import MAX_SEED, Recording, parts, prepare
from .request import (SayOptions, check_fps, check_targets, stage_of, stream_header,
                             voiced)
from .streamed import StreamTap
from .take import frames as frames_of, take_of
from ..face.model import Face
from ..face.sources import load_face
from ..outputs.sinks import Take, Targets
from ..outputs.video import read_wav
from ..stream.header import Header
from ..stream.session import StreamWriter, read_all

log = logging.getLogger("snhc_gl")


def _with_expressions(command):
    """The command run with its request's expression library in force (SayOptions.
    expressions: a tag like [smug 10] is the user's smug, drawn as their file says)."""
    @functools.wraps(command)
    def run(*args, **kwargs):
        opts = next(a for a in (*args, *kwargs.values()) if isinstance(a, SayOptions))
        with using(opts.expressions):
            return command(*args, **kwargs)
    return run


@_with_expressions
def perform(text: str, opts: SayOptions) -> Performance:
    """The performance of `text` (as one part) with the voice and gestures `opts` asks for."""
    return prepare(text, opts.seed, opts.voice, opts.gestures)


def performances_of(source: str | Recording, opts: SayOptions) -> Iterator[Performance]:
    """The performances of a text's parts (performances.parts), as `say` and `encode` speak it;
    a recording is one."""
    if isinstance(source, Recording):
        return iter([prepare(source, opts.seed, opts.voice, opts.gestures)])
    return parts(source, opts.seed, opts.voice, opts.gestures)


def _play(perfs: Iterable[Performance], fps: float, stage: Stage, targets: Targets,
          progress=None, text: str | None = None, tap: StreamTap | None = None) -> Played:
    """Play performances one after another as one take: their audio written to a scratch
    WAV as each is prepared, their frames sampled as they are drawn; `tap`: the stream of
    the same performances, written with the other outputs."""
    # what the cue exports and burned subtitles need: the text, the sound's name
    cues = bool(targets.exports()) or stage.subtitles
    if tap is not None:
        perfs = tap.through(perfs)
    with tempfile.TemporaryDirectory() as scratch:
        take, placed = take_of(perfs, fps, Path(scratch) / "speech.wav",
                               text if cues else None,
                               str(targets.wav or targets.output or "") if cues else "")
        return play(frames_of(placed, fps), stage, take, targets, progress,
                    () if tap is None else (tap.sink,))


@_with_expressions
def say(source: str | Recording, opts: SayOptions, progress=None) -> Played:
    """Render a text spoken by the face, or a recording it speaks, into the sinks `opts`
    names. Everything the user gave is checked before any work; the outputs are published
    together at the end."""
    check_fps(opts.fps)
    check_targets(opts.targets, opts.look.transparent)
    stage = stage_of(opts.look)
    opts = voiced(opts, stage.face)
    text = (source.transcript or "") if isinstance(source, Recording) else source
    tap = opts.targets.stream and StreamTap(opts.targets.stream, stage.face, opts)
    return _play(performances_of(source, opts), opts.fps, stage, opts.targets, progress, text, tap)


@dataclass(frozen=True)
class EncodeResult:
    size_bytes: int
    audio_seconds: float
    cost: dict[str, float]  # part -> bits of information

    @property
    def bits_per_second(self) -> float:
        return 8 * self.size_bytes / max(self.audio_seconds, 1e-9)


@_with_expressions
def encode(source: str | Recording, opts: SayOptions,
           target: Path | None) -> tuple[bytes, EncodeResult]:
    """A text or a recording as a parameter stream (header, one utterance per part, end),
    written to `target` (None: only returned). Nothing is rendered; the face is named by its
    identity; a recording's own audio goes in the stream (Opus)."""
    if target is not None:
        check_writable(Path(target))
    face = load_face(opts.look.face, opts.look.face_index)
    opts = voiced(opts, face)
    perfs = ([prepare(source.as_utterance(), opts.seed, opts.voice, opts.gestures)]
             if isinstance(source, Recording) else performances_of(source, opts))
    tap = StreamTap(target, face, opts)
    seconds = sum(perf.duration for perf in tap.through(perfs))
    data = tap.stream()
    if target is not None:
        write_bytes(Path(target), data)
    return data, EncodeResult(len(data), seconds, tap.writer.cost)


def check_stream_face(header: Header, face: Face, opts: SayOptions) -> None:
    """A stream may be drawn with the face it names; with another only if the user gave
    one (--face), and then with a warning."""
    if face.identity != header.face_id:
        if opts.look.face is None:
            raise SnhcError(f"the stream was made for face {header.face_id.hex()}, not the "
                            "bundled one; give the sender's face with --face FACE.json")
        log.warning("the stream was made for face %s; rendering it with %s (%s) instead",
                    header.face_id.hex(), opts.look.face, face.identity.hex())


def drawable(header: Header, face: Face, opts: SayOptions, seen: set[bytes]) -> bool:
    """Whether a received utterance may be drawn with `face` (check_stream_face, once for
    each face id, remembered in `seen`); one that may not is skipped with a warning."""
    if header.face_id not in seen:
        try:
            check_stream_face(header, face, opts)
        except SnhcError as exc:
            log.warning("skipped an utterance: %s", exc)
            return False
        seen.add(header.face_id)
    return True


def stream_stage(header: Header, opts: SayOptions) -> Stage:
    stage = stage_of(opts.look)
    check_stream_face(header, stage.face, opts)
    return stage


def render_utterance(header: Header, u: Performance, opts: SayOptions, stage=None,
                     progress=None) -> Played:
    """Render one received utterance into the sinks `opts` names, as `say` would have."""
    check_targets(opts.targets)
    stage = stage or stream_stage(header, opts)
    with using(header.library()):
        return _play([prepare((header, u))], header.fps, stage, opts.targets, progress)


def decode(data: bytes, opts: SayOptions, progress=None) -> Played:
    """Render a stream: its utterances one after another in one video, each starting on a
    frame (one utterance: exactly as its sender would have)."""
    got, reader = read_all(data)
    if not got:
        raise SnhcError(f"no utterance could be decoded from the stream ({len(data)} bytes, "
                        f"{reader.packets.rejected} damaged packet(s)); is it an .snhc file?")
    if len({(h.fps, h.face_id, h.expressions) for h, _ in got}) > 1:
        raise SnhcError("the stream changes frame rate, face or expressions midway; decode "
                        "its parts separately")
    header = got[0][0]
    check_targets(opts.targets)
    stage = stream_stage(header, opts)
    with using(header.library()):
        return _play((prepare(item) for item in got), header.fps, stage, opts.targets,
                     progress)


@_with_expressions
def send(address: tuple[str, int], texts: Iterable[str] | Recording, opts: SayOptions,
         skip_bad: bool = False, key: str | None = None) -> tuple[int, int]:
    """Speak each text to a receiver or relay (`key`: its publisher key) as one utterance
    as soon as it is ready (seeds opts.seed, +1, ...), or one recording (prepared first; its
    audio goes too). `skip_bad`: a text with nothing to say is skipped with a warning
    (typed lines). Returns (utterances, bytes sent)."""
    from ..stream import link
    face = load_face(opts.look.face, opts.look.face_index)
    opts = voiced(opts, face)
    if isinstance(texts, Recording):
        recorded = prepare(texts.as_utterance(), opts.seed, opts.voice, opts.gestures)
        writer = StreamWriter(stream_header(face, opts, recorded))
        spoken: Iterable[tuple[str, Iterable[Performance]]] = [("", [recorded])]
    else:
        writer = StreamWriter(stream_header(face, opts))
        spoken = ((text, performances_of(text, replace(opts,
                                                       seed=(opts.seed + i) % (MAX_SEED + 1))))
                  for i, text in enumerate(texts))  # each text prepared as it is reached
    count = 0

    def packets():
        nonlocal count
        for text, made in spoken:
            try:
                for perf in made:
                    count += 1
                    yield writer.utterance(perf)
            except SnhcError as exc:
                if not skip_bad:
                    raise
                log.warning("skipped %r: %s", text[:40], exc)
        yield writer.end()
    sent = link.send(address, writer.header_packet(), packets(), key)
    return count, sent


def receive(sock, folder: Path, opts: SayOptions, trace: bool = False, wav: bool = False,
            announce: Callable[[str], None] = lambda m: None, first: bytes = b"",
            follow: bool = False):
    """Render each utterance that arrives on `sock` into folder/0001.mp4, 0002.mp4, ...
    (with .json traces and .wav speech if asked) as soon as it is in. Numbering goes on
    after the files in the folder, each name claimed as it is taken (receivers sharing a
    folder never write over each other's). An utterance that cannot be drawn here (a header
    naming another face) is skipped with a warning."""
    from ..stream import link
    stage: Stage | None = None
    seen: set[bytes] = set()
    taken = [int(p.stem) for p in Path(folder).glob("[0-9][0-9][0-9][0-9]*.mp4")
             if p.stem.isdigit()]
    count = max(taken, default=0)

    def show(header: Header, u: Performance) -> None:
        nonlocal count, stage
        stage = stage or stage_of(opts.look)
        if not drawable(header, stage.face, opts, seen):
            return
        with claim_numbered(Path(folder), count, ".mp4") as (count, claimed):
            name = claimed.with_suffix("")
            o = replace(opts, targets=Targets(claimed,
                                              trace=name.with_suffix(".json") if trace else None,
                                              wav=name.with_suffix(".wav") if wav else None))
            result = render_utterance(header, u, o, stage)
        announce(f"{o.targets.output.name}: {result.audio_seconds:.2f} s, {u.text}")
    return link.receive(sock, show, first=first, follow=follow)


@_with_expressions
def render_fap(path: Path, opts: SayOptions, audio_path: Path | None = None,
               progress=None) -> Played:
    """Animate the face from a .fap file, or Moho switch data (a .dat at opts.fps), with
    its audio, if given."""
    from ..outputs import fapfile, fapframes, moho
    from ..core.fap import fap_table
    sound = read_wav(Path(audio_path)) if audio_path is not None else None  # 16-bit PCM
    stream = (moho.read(path, opts.fps, None if sound is None else len(sound[0]) / sound[1])
              if Path(path).suffix.lower() == ".dat" else fapfile.read(path))
    if not stream.frames:
        raise SnhcError(f"{path} has no frames to render")
    check_fps(stream.fps, f"the frame rate of {path}:")
    check_targets(opts.targets)
    stage = stage_of(opts.look)
    frames, ignored = fapframes.to_frames(stream)
    if ignored:
        names = ", ".join(f"{n} {fap_table()[n].name}" for n in ignored)
        log.warning("ignored FAPs a 2-D head cannot show: %s", names)
    audio = Path(audio_path) if audio_path is not None else None
    duration = sampling.time_of(len(frames), stream.fps)
    return play(frames, stage, Take(stream.fps, duration, opts.seed, audio,
                                    frame_count=len(frames)), opts.targets, progress)
