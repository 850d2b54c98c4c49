"""What a command is asked, by what it is about: the voice (`Voice`), the gestures
(`GestureOptions`), what draws the frames (`Look`: face, size, renderer, scene), where the
outputs go (`Targets`, defined with the sinks that read it, outputs/sinks.py) and the
expressions, with the seed and the frame rate: `SayOptions`, the one request type of every
command, which every front end makes through the one table (app/options.request_of). Each
stage is handed only the part it reads; the checks here run before any work, so a bad
option costs nothing.

    opts = SayOptions(voice=Voice(rate_wpm=150), look=Look(renderer="cpu"))
    check_request(opts)   # SnhcError, one line, for a bad frame rate or voice
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..core import expression
from ..core.errors import SnhcError
from ..core.expression_library import Library, builtin, current, using, with_file, with_text
from ..core.files import check_writable
from ..core.limits import MAX_FPS, MAX_GAIN, MAX_SIDE, MIN_FPS, MIN_GAIN, MIN_SIDE
from ..core.performance import Performance
from ..face.model import Face
from ..face.pictures import load_photo
from ..face.sources import load_face
from ..outputs.sinks import OUTPUTS, Targets
from ..outputs.video import container_of
from ..render.backdrop import LoopedVideo, is_video
from ..render.registry import RENDERERS, composer, matted
from ..speech import languages, synth, voices
from ..stream.header import RECORDED, Header
from .frame_loop import Stage



@dataclass(frozen=True)
class Voice:
    """How the synthetic voice speaks."""

    rate_wpm: int = synth.DEFAULT_RATE_WPM
    pitch: int = synth.DEFAULT_PITCH
    language: str = languages.DEFAULT  # espeak-ng's code; US English: the own front end
    name: str | None = None  # speech/voices.py's (None or "": the face's, else the default)


@dataclass(frozen=True)
class GestureOptions:
    """What the face does besides speaking."""

    expression: expression.Expression = expression.NEUTRAL  # at the start; inline tags change it
    blinks: bool = True
    brows: bool = True  # brow raises on stressed words
    tween: str = "coarticulated"  # or the paper's "linear" (Eq. 1)
    head: str = "calm"  # core/gestures.HEAD_STYLES: none, calm, lively
    gaze: str = "natural"  # core/gestures.GAZE_STYLES: none, viewer, natural


@dataclass(frozen=True)
class Look:
    """What draws the frames."""

    face: Path | None = None  # a face model (FACE.json) or a photo; None: the bundled face
    face_index: int = 0  # with a photo of several faces
    size: tuple[int, int] | None = None  # default: the photo's size
    renderer: str = "gl"
    background: Path | None = None  # a scene to compose the head into
    place: tuple[float, float, float] | str | None = None  # X, Y, SCALE or a preset (framing)
    transparent: bool = False  # the head alone, matted, on nothing (alpha in the frames)
    on_twos: bool = False  # each pose held two frames
    gain: float = 1.0  # the face's FAPs exaggerated (or calmed) by this factor
    caption: str | None = None  # a lower third, "Name | Title" (render/captions.py)
    burn_subtitles: bool = False  # the spoken words drawn over the frames
    light_match: bool = True  # a composed person's colour balance nudged toward the scene's


@dataclass(frozen=True)
class SayOptions:
    """What a command is asked, by what each part is about; each stage is handed the part
    it reads."""

    seed: int = 0  # blinks and brow raises
    fps: float = 30.0
    voice: Voice = Voice()
    gestures: GestureOptions = GestureOptions()
    look: Look = Look()
    targets: Targets = Targets()
    expressions: Library | None = None  # the user's expression library; None: the built-in


def voiced(opts: SayOptions, face: Face) -> SayOptions:
    """The request with its voice named: --voice, else the face's own (FACE.json); where
    neither names one, the language's default (voices.resolve: natural where installed)."""
    if opts.voice.name is not None:
        return opts
    return replace(opts, voice=replace(opts.voice, name=face.voice))


def stream_header(face: Face, opts: SayOptions, recorded: Performance | None = None) -> Header:
    """The header of a stream of text spoken by the request's voice, or of a `recorded`
    performance (its audio goes in the stream, at its own rate)."""
    check_fps(opts.fps)
    library = "" if current() == builtin() else current().as_json()  # the user's, if any
    if recorded is not None:
        return Header(opts.fps, face.identity, opts.voice.rate_wpm, opts.voice.pitch,
                      RECORDED, recorded.sample_rate, "", library)
    lang = languages.find(opts.voice.language)
    name = voices.resolve(opts.voice.name, lang)
    return Header(opts.fps, face.identity, opts.voice.rate_wpm, opts.voice.pitch,
                  lang.code, voices.sample_rate(name),
                  voices.canonical(name), library)


def output_size(face: Face, size: tuple[int, int] | None) -> tuple[int, int]:
    if size is None:  # the photo's own size, trimmed to even numbers for yuv420p
        w, h = face.size
        return w - w % 2, h - h % 2
    w, h = size
    for v in (w, h):
        if not MIN_SIDE <= v <= MAX_SIDE:
            raise SnhcError(f"--size {w}x{h} is out of range; each side must be "
                            f"{MIN_SIDE}-{MAX_SIDE} pixels")
    if w % 2 or h % 2:
        raise SnhcError(f"--size {w}x{h} has an odd side; H.264 (yuv420p) needs even sides")
    return w, h


def parse_expression(text: str, library: Library | None = None) -> expression.Expression:
    """An expression NAME[:0-15] of `library` (None: the built-in one); SnhcError if none."""
    with using(library):
        return expression.parse(text)


def library_of(given: Path | bytes | None, where: str = "") -> Library | None:
    """The expression library a user's file makes (a path, or its bytes named `where`);
    None for none: the built-in one."""
    if given is None:
        return None
    if isinstance(given, bytes):
        return with_text(given, f"the expressions {where}")
    return with_file(Path(given))


def check_request(opts: SayOptions) -> None:
    """The request's frame rate and voice checked now, as the engine checks them before
    it speaks (a front end that keeps a request between lines: the preview)."""
    check_fps(opts.fps)
    synth.check_voice(opts.voice.rate_wpm, opts.voice.pitch)


def check_fps(fps: float, flag: str = "--fps") -> None:
    if not MIN_FPS <= fps <= MAX_FPS:
        raise SnhcError(f"{flag} {fps:g} is out of range; give {MIN_FPS}-{MAX_FPS}")


def check_targets(targets: Targets, alpha: bool = False) -> None:
    """Every output can be written, in a format its option writes (`alpha`: one that keeps
    the frames' matte)."""
    for field in OUTPUTS:  # every file output; the frames' folder below
        target = getattr(targets, field)
        if target is not None and field != "frames":
            check_writable(Path(target))
    if targets.output is not None:
        container_of(targets.output, alpha)
    if targets.frames is not None:
        frames = Path(targets.frames)
        check_writable(frames / "frame_00000.png" if frames.is_dir() else frames)
    if targets.fap_fps is not None:
        check_fps(targets.fap_fps, "--fap-fps")
    for target, endings in targets.exports():
        if target.suffix.lower() not in endings:
            raise SnhcError(f"{target}: this export writes {', '.join(endings)} files")


def stage_of(look: Look) -> Stage:
    """The face, the output size, the renderer's maker and the style, all checked."""
    if not MIN_GAIN <= look.gain <= MAX_GAIN:
        raise SnhcError(f"--exaggerate {look.gain:g} is out of range; give "
                        f"{MIN_GAIN:g}-{MAX_GAIN:g}")
    style = {"on_twos": look.on_twos, "gain": look.gain, "caption": look.caption,
             "subtitles": look.burn_subtitles}
    face = load_face(look.face, look.face_index)
    if look.renderer not in RENDERERS:
        raise SnhcError(f"unknown renderer {look.renderer!r}; use one of {', '.join(RENDERERS)}")
    if look.transparent:
        if look.background is not None or look.renderer != "gl":
            raise SnhcError("--transparent draws the head onto nothing with --renderer gl; "
                            "it goes with neither --background nor another renderer")
        size = output_size(face, look.size)
        return Stage(face, size, lambda: matted(face, size), alpha=True, **style)
    if look.background is None:
        if look.place is not None:
            raise SnhcError("--place needs --background SCENE")
        size = output_size(face, look.size)
        return Stage(face, size, lambda: RENDERERS[look.renderer](face, size), **style)
    if not Path(look.background).is_file():
        raise SnhcError(f"--background {look.background} does not exist or is not a file")
    clip = LoopedVideo(look.background) if is_video(look.background) else None
    still = np.asarray(load_photo(look.background)) if clip is None else None
    if look.size is not None:
        raise SnhcError("--size and --background do not go together: the video has the "
                        "scene's size")
    if look.renderer != "gl":
        raise SnhcError("composing into a --background needs --renderer gl")
    w, h = clip.size if clip is not None else (still.shape[1], still.shape[0])
    size = (w - w % 2, h - h % 2)

    def make():  # a video's frames come as it plays: its first lights the person
        scene = still if clip is None else clip.at(0.0)
        return composer(face, np.ascontiguousarray(scene[:size[1], :size[0]]), look.place,
                        look.light_match)
    return Stage(face, size, make, backdrop=clip, **style)
