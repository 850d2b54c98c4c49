"""What a command is asked, by what it is about: the voice (prepare.Voice), the gestures
(prepare.GestureOptions), where the outputs go (sinks.Targets) and what draws them (`Stage`,
from the face, size, renderer and scene). `SayOptions` is the whole request as the CLI
fills it; each stage is handed only the part it reads, and the checks here run before any
work, so a bad option costs nothing."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import speech
from .errors import SnhcError
from .expression import NEUTRAL, Expression
from .face import Face, load_photo
from .faces import load_face
from .play import Stage
from .prepare import GestureOptions, Voice
from .render.registry import RENDERERS, composer
from .sinks import Targets
from .video import check_writable

MIN_SIZE, MAX_SIZE = 64, 4096


@dataclass(frozen=True)
class SayOptions:
    """What a command was asked, as the CLI fills it; the stages get the parts they read
    (`voice`, `gestures`, `targets`)."""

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

    def voice(self) -> Voice:
        return Voice(self.rate_wpm, self.pitch)

    def gestures(self) -> GestureOptions:
        return GestureOptions(self.expression, self.blinks, self.brows)

    def targets(self) -> Targets:
        return Targets(self.output, self.frames, self.wav, self.trace, self.fap, self.fap_fps,
                       self.cues, self.speech_marks, self.visemes)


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


def check_fps(fps: float, flag: str = "--fps") -> None:
    if not 1 <= fps <= 120:
        raise SnhcError(f"{flag} {fps:g} is out of range; give 1-120")


def check_outputs(opts: SayOptions) -> None:
    check_fps(opts.fps)
    targets = opts.targets()
    for target in (targets.output, targets.trace, targets.wav, targets.fap, targets.cues,
                   targets.speech_marks, targets.visemes):
        if target is not None:
            check_writable(Path(target))
    if targets.frames is not None:
        frames = Path(targets.frames)
        check_writable(frames / "frame_00000.png" if frames.is_dir() else frames)
    if targets.fap_fps is not None:
        check_fps(targets.fap_fps, "--fap-fps")
    for target, endings in targets.exports():
        if target.suffix.lower() not in endings:
            raise SnhcError(f"{target}: this export writes {', '.join(endings)} files")


def stage_of(opts: SayOptions) -> Stage:
    """The face, the output size and the renderer's maker, all checked."""
    face = load_face(opts.face, opts.face_index)
    if opts.renderer not in RENDERERS:
        raise SnhcError(f"unknown renderer {opts.renderer!r}; use one of {', '.join(RENDERERS)}")
    if opts.background is None:
        if opts.place is not None:
            raise SnhcError("--place needs --background SCENE")
        size = output_size(face, opts.size)
        return Stage(face, size, lambda: RENDERERS[opts.renderer](face, size))
    if not Path(opts.background).is_file():
        raise SnhcError(f"--background {opts.background} does not exist or is not a file")
    scene = np.asarray(load_photo(opts.background))
    if opts.size is not None:
        raise SnhcError("--size and --background do not go together: the video has the "
                        "scene's size")
    if opts.renderer != "gl":
        raise SnhcError("composing into a --background needs --renderer gl")
    size = (scene.shape[1] - scene.shape[1] % 2, scene.shape[0] - scene.shape[0] % 2)
    return Stage(face, size, lambda: composer(face, scene[:size[1], :size[0]], opts.place))
