"""The one table of a request's options: each once, with its reader (type and range, from
core/limits), default, help and which commands offer it. The command line's parser is made
from it (arguments.py); a batch job's line and the studio's form are read through the same
readers (`values_of`) and every front end makes its request with `request_of`, so a value
means the same and is refused in the same words wherever it is given, and no front end
builds another's argv.

    values = values_of({"rate": "150", "head": "lively"}, "the request")
    request = request_of(values)   # a SayOptions, as `say --rate 150 --head lively` makes
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from ..core.errors import SnhcError
from ..engine import (CHARACTER_PREFIX, DEFAULT_LANGUAGE, DEFAULT_PITCH, DEFAULT_RATE_WPM,
                      GAZE_STYLES, HEAD_STYLES, OUTPUTS, PLACES, RENDERERS, GestureOptions,
                      Library,
                      Look, SayOptions, Targets, Voice, characters, find_language, library_of,
                      limits, parse_expression)


@dataclass(frozen=True)
class Option:
    """One option: `name` is its key everywhere (--name-with-dashes on the command line, a
    job's key, a form's field)."""

    name: str
    help: str
    default: object = None
    read: Callable[[str], object] | None = None  # text -> value (SnhcError naming it)
    choices: tuple[str, ...] = ()
    flag: bool = False
    file: bool = False  # a file the run reads (never one of its outputs)
    metavar: str | None = None
    offered: tuple[str, ...] = ()  # besides the commands' groups: "studio", "preview"

    @property
    def option(self) -> str:
        return "--" + self.name.replace("_", "-")

    def value(self, given) -> object:
        """A value as a job line or a form gives it (text, a number, true/false)."""
        if self.flag:
            return true(given)
        text = str(given)
        if self.choices and text not in self.choices:
            raise SnhcError(f"{self.option} {text[:40]!r} is not one of "
                            f"{', '.join(self.choices)}")
        if self.file:
            return Path(text)
        return self.read(text) if self.read else text


def true(value) -> bool:
    """Whether a job line's or a form's value means yes: true, 1 or yes (any case)."""
    return value is True or str(value).lower() in ("true", "1", "yes")


def _number(name: str, low: float | None = None, high: float | None = None,
            whole: bool = False):
    """A reader of a number in [low, high] (None: any; the engine checks its range where it
    depends on more than the number); `whole`: written as a whole number (2e3 is not)."""
    flag = f"--{name.replace('_', '-')}"

    def read(text: str):
        if whole and not re.fullmatch(r"\s*[+-]?\d{1,20}\s*", str(text)):
            raise SnhcError(f"{flag} {str(text)[:20]!r} is not a whole number")
        return limits.number(text, flag, -math.inf if low is None else low,
                             math.inf if high is None else high, whole)
    read.range = (low, high, whole)  # what a form's number field may offer
    return read


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise SnhcError(f"--size {text[:40]!r} is not WIDTHxHEIGHT, e.g. 512x600") from None
    return w, h


def _seed(text: str) -> int:
    try:
        return _number("seed", 0, limits.MAX_SEED, whole=True)(text)
    except SnhcError:
        raise SnhcError(f"--seed {text[:20]!r} is not a whole number 0-{limits.MAX_SEED}") \
            from None


_seed.range = (0, limits.MAX_SEED, True)


def _caption(text: str) -> str:
    text = " ".join(str(text).split())
    if not text or len(text) > 120:
        raise SnhcError("--caption needs a name (and a title after |) of at most 120 "
                        'characters, e.g. "Jane Doe | Reporter"')
    return text


def _place(text: str) -> tuple[float, float, float] | str:
    if text.strip().lower() in PLACES:
        return text.strip().lower()
    try:
        x, y, scale = (float(v) for v in text.split(","))
    except ValueError:
        raise SnhcError(f"--place {text[:40]!r} is not one of {', '.join(PLACES)} or X,Y,SCALE, "
                        "e.g. 640,360,0.8") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise SnhcError(f"--place {text[:40]!r}: X and Y must be numbers of pixels")
    if not 0.05 <= scale <= 20:
        raise SnhcError(f"--place scale {scale:g} is out of range; give 0.05-20")
    return x, y, scale


OPTIONS = {o.name: o for o in (
    Option("lang", "the language, an espeak-ng code: de, fr, es, pt-br, ru, cmn, hi, ... "
           "(`snhc-gl languages` lists them; default en-us, read by snhc-gl's own front "
           "end)", DEFAULT_LANGUAGE, metavar="CODE", offered=("studio",)),
    Option("fps", "frame rate (default 30, NTSC)", 30.0,
           _number("fps", limits.MIN_FPS, limits.MAX_FPS), offered=("preview",)),
    Option("seed", "random seed (default 0)", 0, _seed, offered=("studio",)),
    Option("rate", f"speaking rate in words per minute (default {DEFAULT_RATE_WPM})",
           DEFAULT_RATE_WPM, _number("rate", whole=True), offered=("studio", "preview")),
    Option("pitch", f"voice pitch 0-100 (default {DEFAULT_PITCH})", DEFAULT_PITCH,
           _number("pitch", whole=True), offered=("studio", "preview")),
    Option("voice", "who speaks: espeak:VARIANT (f3, m2, klatt2, whisper, ...; any "
           "language), flite:NAME (kal, awb, rms, slt; US English), piper:VOICE.onnx (the "
           "piper extra); default: the face's voice, else espeak-ng's (`snhc-gl voices` "
           "lists this machine's)", metavar="NAME", offered=("studio",)),
    Option("expression", "starting expression NAME[:0-15]: neutral, joy, sadness, anger, "
           "fear, disgust, surprise, excited, tense, sarcastic (inline tags like [joy 12] "
           "change it)", "neutral"),
    Option("expressions", "your own expressions, added to the built-in ones or replacing "
           "them by name (up to 16 in all)", file=True, metavar="FILE.json"),
    Option("no_blinks", "no random blinks", False, flag=True, offered=("studio", "preview")),
    Option("no_brows", "no brow raises on stressed words", False, flag=True,
           offered=("studio", "preview")),
    Option("tween", "the mouth between phones: coarticulated (dominance blending; default) "
           "or the paper's linear tweens (Eq. 1, Fig. 5)", "coarticulated",
           choices=("coarticulated", "linear"), offered=("studio",)),
    Option("head", "head motion: nods on stressed syllables, turns at phrase ends and a slow "
           "sway (default calm)", "calm", choices=tuple(HEAD_STYLES), offered=("studio",)),
    Option("gaze", "the eyes: none (fixed), viewer (on the viewer as the head moves), natural "
           "(saccades, mostly to the viewer while speaking; default)", "natural",
           choices=tuple(GAZE_STYLES), offered=("studio",)),
    Option("face", "face model (FACE.json), a photo (fitted on the fly and cached), or a "
           "drawn character: a folder with its character.json, or a bundled one ("
           + ", ".join(CHARACTER_PREFIX + n for n in characters())
           + ") (default: the bundled portrait)",
           file=True),
    Option("face_index", "with a photo of several faces: which one, 0 the largest", 0,
           _number("face_index", 0, 99, whole=True)),
    Option("size", "output WIDTHxHEIGHT (default: the photo's)", None, _size),
    Option("renderer", "gl: OpenGL through EGL (default); cpu: the paper's forward affine "
           "mapping with NSAT hole filling; cpu-inverse: inverse mapping", "gl",
           choices=tuple(RENDERERS)),
    Option("on_twos", "hold each pose for two frames, as drawn animation does", False,
           flag=True, offered=("studio",)),
    Option("exaggerate", "scale the face's FAPs (mouth, expression, lids, brows) by GAIN, "
           "0.25-3 (default 1; a cartoon likes 1.3-1.6)", 1.0,
           _number("exaggerate"), metavar="GAIN", offered=("studio",)),
    Option("background", "a still scene to compose the talking head into (output: its size)",
           file=True),
    Option("place", "with --background: left, right, centre (the default) or full, framing "
           "head and shoulders as a newsroom does; or X,Y,SCALE, where the centre of the head "
           "goes in the scene and how much the photo is scaled", None, _place,
           offered=("studio",)),
    Option("transparent", "the head alone on a transparent background, for editors and OBS: "
           "a .webm output with alpha, RGBA --frames", False, flag=True, offered=("studio",)),
    Option("fap_fps", "the .fap file's frame rate (default: --fps)", None,
           _number("fap_fps")),
    Option("quality", "the video encoder's trade: draft (about 2x as fast, 3-5x the file), "
           "normal, best (+1.5 dB, 4x the encoding time); MP4, MOV, MKV", "normal",
           choices=("draft", "normal", "best"), offered=("studio",)),
    Option("caption", 'a lower third over the video\'s first seconds: "Name | Title"', None,
           _caption, metavar="TEXT", offered=("studio",)),
    Option("no_light_match", "with --background: keep the person's own colours (by default "
           "their balance is nudged toward the scene's)", False, flag=True),
    Option("burn_subtitles", "draw the spoken words over the video as subtitles (--subtitles "
           "FILE writes them to a file)", False, flag=True, offered=("studio",)),
)}

#: The options of each kind of command, by group.
SPEECH = ("lang", "fps", "seed", "rate", "pitch", "voice", "expression", "expressions",
          "no_blinks", "no_brows", "tween", "head", "gaze")
FACE = ("face", "face_index")
STYLE = ("on_twos", "exaggerate")
DRAWING = ("size", "renderer") + STYLE
SCENE = ("background", "place", "transparent", "fap_fps", "no_light_match", "caption",
         "burn_subtitles", "quality")
#: The options the studio's form offers (its page lays out what it knows and lists the
#: rest), and those a typed `/NAME VALUE` line of the preview sets.
STUDIO = tuple(n for n, o in OPTIONS.items() if "studio" in o.offered)
PREVIEW = tuple(n for n, o in OPTIONS.items() if "preview" in o.offered)
#: What a batch job (and the studio's form) may give: say's options but its files, which
#: travel with the job (jobs.FILES).
JOB_VALUES = tuple(n for n in SPEECH + FACE + DRAWING + SCENE if not OPTIONS[n].file)


def described(names) -> list[dict]:
    """The options named as a form shows them: name, label, help, default, and what kind
    of field takes them (a choice, a yes/no, a number in a range, a text)."""
    out = []
    for name in names:
        o = OPTIONS[name]
        ranged = getattr(o.read, "range", None)
        kind = ("flag" if o.flag else "choice" if o.choices else
                "number" if ranged else "text")
        field = {"name": name, "label": name.replace("_", " ").capitalize(), "help": o.help,
                 "default": o.default, "kind": kind, "choices": list(o.choices)}
        if kind == "number":
            low, high, whole = ranged
            field.update({k: v for k, v in (("min", low), ("max", high)) if v is not None},
                         step=1 if whole else "any")
        out.append(field)
    return out


def values_of(given: Mapping[str, object], where: str) -> dict[str, object]:
    """The values of the options `given` names (a job line, a form), read as the command
    line reads them; SnhcError "WHERE: ..." for a bad one."""
    try:
        return {name: OPTIONS[name].value(v) for name, v in given.items() if name in OPTIONS}
    except SnhcError as exc:
        raise SnhcError(f"{where}: {exc}") from None


def request_of(values: Mapping[str, object], with_outputs: bool = True,
               reads: tuple[Path, ...] = (), library: Library | None = None) -> SayOptions:
    """The request the values ask for (each missing one at its default); `with_outputs`:
    with the output files the values name (Targets' fields), `reads` the files the run
    reads besides its options' (no output may replace one); `library`: the expressions,
    where they are not the file the values name (a batch job's, sent as bytes)."""
    def v(name):
        got = values.get(name)
        return OPTIONS[name].default if got is None else got
    library = library or library_of(values.get("expressions"))
    voice = Voice(v("rate"), v("pitch"), find_language(v("lang")).code, values.get("voice"))
    gestures = GestureOptions(parse_expression(v("expression"), library), not v("no_blinks"),
                              not v("no_brows"), v("tween"), v("head"), v("gaze"))
    look = Look(values.get("face"), v("face_index"), values.get("size"), v("renderer"),
                values.get("background"), values.get("place"), v("transparent"),
                v("on_twos"), v("exaggerate"), values.get("caption"), v("burn_subtitles"),
                not v("no_light_match"))
    parts = {"voice": voice, "gestures": gestures, "look": look}
    if with_outputs:
        keep = reads + tuple(Path(values[n]) for n in OPTIONS
                             if OPTIONS[n].file and values.get(n) not in (None, "-"))
        parts["targets"] = Targets(**{f: values.get(f) for f in OUTPUTS},
                                   fap_fps=values.get("fap_fps"), quality=v("quality"),
                                   keep=keep)
    return SayOptions(v("seed"), v("fps"), **parts, expressions=library)
