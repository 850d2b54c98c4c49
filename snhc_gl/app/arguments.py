"""The command line's arguments: the parser of every command, and the options a parsed
command line asks for (`options_of`). app/cli.py runs the commands."""

from __future__ import annotations

import argparse
import difflib
import math
from pathlib import Path

from .. import __version__
from ..core import expression
from ..core.gestures import GAZE_STYLES, HEAD_STYLES
from ..core.errors import SnhcError
from ..engine.performances import GestureOptions, MAX_SEED, Voice
from ..engine.request import Look, SayOptions
from ..face.character import PREFIX, bundled
from ..outputs.sinks import OUTPUTS, Targets
from ..render.registry import RENDERERS
from ..speech import languages, synth


class _Once(argparse.Action):
    """A file option given twice is refused, not settled silently by the last one."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        given = getattr(namespace, self.dest, None)
        if given is not None and given != self.default:
            parser.error(f"{option_string} was given twice ({given}, {values}); give it once")
        setattr(namespace, self.dest, values)


class _Parser(argparse.ArgumentParser):
    def add_argument(self, *args, **kwargs):
        if kwargs.get("type") is Path and args[0].startswith("-") and "action" not in kwargs:
            kwargs["action"] = _Once  # every file option
        return super().add_argument(*args, **kwargs)

    def error(self, message: str) -> None:  # one line, exit 2, like every other user error
        if len(message) > 300:
            message = message[:300] + "..."
        if message.startswith("unrecognized arguments:"):
            for word in message.split(":", 1)[1].split():
                near = difflib.get_close_matches(word.split("=")[0], self._options(), n=1)
                if word.startswith("-") and near:
                    message += f"; did you mean {near[0]}?"
                    break
        raise SnhcError(f"{message} (see {self.prog} --help)")

    def _options(self) -> list[str]:
        """Every option string of this parser and of its commands."""
        out = []
        for action in self._actions:
            out += action.option_strings
            choices = getattr(action, "choices", None)
            for sub in choices.values() if isinstance(choices, dict) else ():
                if isinstance(sub, argparse.ArgumentParser):
                    out += sub._options()
        return out


FACE_HELP = "face model, photo or character (as say's --face; default: the bundled one)"


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--size {text!r} is not WIDTHxHEIGHT, e.g. 512x600") \
            from None
    return w, h


def _seed(text: str) -> int:
    try:
        seed = int(text)
    except ValueError:
        seed = -1
    if not 0 <= seed <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"--seed {text[:20]!r} is not a whole number "
                                         f"0-{MAX_SEED}")
    return seed


def _place(text: str | None) -> tuple[float, float, float] | None:
    if text is None:
        return None
    try:
        x, y, scale = (float(v) for v in text.split(","))
    except ValueError:
        raise SnhcError(f"--place {text!r} is not X,Y,SCALE, e.g. 640,360,0.8") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise SnhcError(f"--place {text!r}: X and Y must be numbers of pixels")
    if not 0.05 <= scale <= 20:
        raise SnhcError(f"--place scale {scale:g} is out of range; give 0.05-20")
    return x, y, scale


def _recording_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--audio", type=Path, metavar="VOICE",
                   help="recorded speech to animate (WAV, MP3, OGG, FLAC, M4A); the text, "
                        "if given, is its transcript, aligned to it; without one the phones "
                        "are recognised from the audio")


def _text_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("text", nargs="?", help="the text to speak ('-' reads stdin)")
    p.add_argument("-f", "--file", help="read the text from FILE ('-' for stdin)")
    _ssml_argument(p)


def _ssml_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--ssml", action="store_true", help="the text is SSML (a text that "
                   "begins with <speak> always is): break, prosody, emphasis, say-as, mark")


def _language_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--lang", default=languages.DEFAULT, metavar="CODE",
                   help="the language, an espeak-ng code: de, fr, es, pt-br, ru, cmn, hi, ... "
                        "(`snhc-gl languages` lists them; default en-us, read by snhc-gl's "
                        "own front end)")


def _speech_arguments(p: argparse.ArgumentParser) -> None:
    """What the face does while it speaks: the options say, encode and send share."""
    _language_argument(p)
    p.add_argument("--fps", type=float, default=30.0, help="frame rate (default 30, NTSC)")
    p.add_argument("--seed", type=_seed, default=0, help="random seed (default 0)")
    p.add_argument("--rate", type=int, default=synth.DEFAULT_RATE_WPM,
                   help=f"speaking rate in words per minute (default {synth.DEFAULT_RATE_WPM})")
    p.add_argument("--pitch", type=int, default=synth.DEFAULT_PITCH,
                   help=f"voice pitch 0-100 (default {synth.DEFAULT_PITCH})")
    _voice_argument(p)
    p.add_argument("--expression", default="neutral",
                   help="starting expression NAME[:0-15]: neutral, joy, sadness, anger, "
                        "fear, disgust, surprise, excited, tense, sarcastic (inline tags "
                        "like [joy 12] change it)")
    _expressions_argument(p)
    p.add_argument("--no-blinks", action="store_true", help="no random blinks")
    p.add_argument("--no-brows", action="store_true", help="no brow raises on stressed words")
    _motion_arguments(p)


def _expressions_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--expressions", type=Path, metavar="FILE.json",
                   help="your own expressions, added to the built-in ones or replacing them "
                        "by name (up to 16 in all)")


def _voice_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--voice", metavar="NAME",
                   help="who speaks: espeak:VARIANT (f3, m2, klatt2, whisper, ...; any "
                        "language), flite:NAME (kal, awb, rms, slt; US English), "
                        "piper:VOICE.onnx (the piper extra); default: the face's voice, else "
                        "espeak-ng's (`snhc-gl voices` lists this machine's)")


def _motion_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--tween", choices=("coarticulated", "linear"), default="coarticulated",
                   help="the mouth between phones: coarticulated (dominance blending; default) "
                        "or the paper's linear tweens (Eq. 1, Fig. 5)")
    p.add_argument("--head", choices=tuple(HEAD_STYLES), default="calm",
                   help="head motion: nods on stressed syllables, turns at phrase ends and "
                        "a slow sway (default calm)")
    p.add_argument("--gaze", choices=GAZE_STYLES, default="natural",
                   help="the eyes: none (fixed), viewer (on the viewer as the head moves), "
                        "natural (saccades, mostly to the viewer while speaking; default)")


def _face_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--face", type=Path,
                   help="face model (FACE.json), a photo (fitted on the fly and cached), or "
                        "a drawn character: a folder with its character.json, or a bundled "
                        f"one ({', '.join(PREFIX + n for n in bundled())}) (default: the "
                        "bundled portrait)")
    p.add_argument("--face-index", type=int, default=0,
                   help="with a photo of several faces: which one, 0 the largest")


def _style_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--on-twos", action="store_true",
                   help="hold each pose for two frames, as drawn animation does")
    p.add_argument("--exaggerate", type=float, default=1.0, metavar="GAIN",
                   help="scale the face's FAPs (mouth, expression, lids, brows) by GAIN, "
                        "0.25-3 (default 1; a cartoon likes 1.3-1.6)")


def _output_arguments(p: argparse.ArgumentParser) -> None:
    """Where rendered frames go: the options say, decode and receive share."""
    p.add_argument("--size", type=_size, help="output WIDTHxHEIGHT (default: the photo's)")
    p.add_argument("--renderer", choices=RENDERERS, default="gl",
                   help="gl: OpenGL through EGL (default); cpu: the paper's forward affine "
                        "mapping with NSAT hole filling; cpu-inverse: inverse mapping")
    _style_arguments(p)


def _sink_arguments(p: argparse.ArgumentParser, fields=("trace", "frames", "wav")) -> None:
    """The file outputs a command writes, from the one catalogue (sinks.OUTPUT_KINDS)."""
    for field in fields:
        kind = OUTPUTS[field]
        p.add_argument(*(["-o"] if field == "output" else []), kind.option, type=Path,
                       help=kind.help)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="snhc-gl", description="Text-driven MPEG-4 SNHC talking head.")
    parser.add_argument("--version", action="version", version=f"snhc-gl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    say = sub.add_parser("say", help="render a video of the face speaking the text")
    _text_arguments(say)
    _recording_argument(say)
    _face_arguments(say)
    say.add_argument("--background", type=Path,
                     help="a still scene to compose the talking head into (output: its size)")
    say.add_argument("--place", help="with --background: X,Y,SCALE, where the centre of the "
                                     "head goes in the scene and how much the photo is scaled")
    say.add_argument("--transparent", action="store_true",
                     help="the head alone on a transparent background, for editors and OBS: "
                          "a .webm output with alpha, RGBA --frames")
    _output_arguments(say)
    _speech_arguments(say)
    _sink_arguments(say, OUTPUTS)
    say.add_argument("--fap-fps", type=float, help="the .fap file's frame rate (default: --fps)")

    enc = sub.add_parser("encode", help="write the text (or a recording) as an SNHC parameter "
                                        "stream (.snhc): phonemes and animation, a few "
                                        "hundred bit/s (a recording's audio: Opus, 24 kbit/s)")
    _text_arguments(enc)
    _recording_argument(enc)
    enc.add_argument("-o", "--output", required=True,
                     help="the .snhc file to write ('-' for stdout)")
    _face_arguments(enc)
    _speech_arguments(enc)

    dec = sub.add_parser("decode", help="render an SNHC parameter stream (.snhc) as the "
                                        "sender would have")
    dec.add_argument("talk", metavar="STREAM", help="the .snhc file ('-' reads stdin)")
    dec.add_argument("--preview", action="store_true", help="play it in the preview window")
    _face_arguments(dec)
    _output_arguments(dec)
    _sink_arguments(dec, ("output", "trace", "frames", "wav"))

    snd = sub.add_parser("send", help="speak texts to a receiver or relay over TCP, each "
                                      "as it is ready")
    snd.add_argument("text", nargs="*", help="texts to speak, one utterance each")
    snd.add_argument("-f", "--file", help="speak each line of FILE ('-': stdin, as typed)")
    snd.add_argument("--to", required=True, help="HOST:PORT of the receiver or relay")
    snd.add_argument("--key", help="the relay's publisher key (relay --publish-key)")
    _ssml_argument(snd)
    _recording_argument(snd)
    _face_arguments(snd)
    _speech_arguments(snd)

    rcv = sub.add_parser("receive", help="render a stream from a sender (--listen) or a "
                                         "relay (--from) as it arrives")
    src = rcv.add_mutually_exclusive_group(required=True)
    src.add_argument("--listen", help="[HOST:]PORT to wait on for one sender (port 0: any; "
                                      "the one taken is printed)")
    src.add_argument("--from", dest="source", help="HOST:PORT of a relay to subscribe to")
    rcv.add_argument("-o", "--output", type=Path,
                     help="folder for the utterances: 0001.mp4, 0002.mp4, ...")
    rcv.add_argument("--preview", action="store_true", help="play them in the preview window")
    rcv.add_argument("--trace", action="store_true", help="also write 0001.json, ... traces")
    rcv.add_argument("--wav", action="store_true", help="also write 0001.wav, ... speech")
    rcv.add_argument("--once", action="store_true",
                     help="with --from: stop at the end of the first stream (by default a "
                          "relay's subscriber stays for the next publisher's)")
    _face_arguments(rcv)
    _output_arguments(rcv)

    rly = sub.add_parser("relay", help="fan one sender's stream out to many receivers")
    rly.add_argument("--listen", required=True, help="[HOST:]PORT to listen on (port 0: any)")
    rly.add_argument("--once", action="store_true",
                     help="exit when the first sender's stream has ended")
    rly.add_argument("--publish-key", metavar="KEY",
                     help="admit only publishers that give this key (send --key); without "
                          "one, only publishers on this machine")

    rd = sub.add_parser("render", help="animate the face from an MPEG-4 .fap file or a Moho "
                                       "switch .dat")
    rd.add_argument("fapfile", type=Path, help="the .fap file (version 2.1, Xface/Greta "
                    "style), or Moho switch data (.dat: Rhubarb's, Papagayo's)")
    rd.add_argument("--fps", type=float, default=24.0, help="a .dat's frame rate (default 24)")
    rd.add_argument("-o", "--output", type=Path, help="MP4 file to write")
    rd.add_argument("--audio", type=Path, help="a WAV file to mux in")
    rd.add_argument("--face", type=Path, help=FACE_HELP)
    rd.add_argument("--size", type=_size, help="output WIDTHxHEIGHT (default: the photo's)")
    rd.add_argument("--renderer", choices=RENDERERS, default="gl")
    _style_arguments(rd)
    rd.add_argument("--trace", type=Path, help="write what was drawn as JSON")
    rd.add_argument("--frames", type=Path, help="also write every frame as PNG into this folder")

    ft = sub.add_parser("fit", help="fit the face model to a photo (68-point landmarks)")
    ft.add_argument("photo", type=Path, help="a frontal photo of a face")
    ft.add_argument("-o", "--output", type=Path, help="face model to write (FACE.json)")
    ft.add_argument("--preview-png", type=Path,
                    help="draw the fitted mesh and feature points over the photo")
    ft.add_argument("--face-index", type=int, default=0,
                    help="which face when there are several, 0 the largest (default)")
    ft.add_argument("--points", type=Path,
                    help="feature points by hand instead of the landmark model: JSON of "
                         "MPEG-4 names to [x, y] pixels")
    ft.add_argument("--voice", metavar="NAME",
                    help="the voice the face speaks with (stored in FACE.json; --voice of say "
                         "overrides it)")

    sh = sub.add_parser("sheet", help="render contact sheets: visemes, expressions, a blink")
    _expressions_argument(sh)
    sh.add_argument("-o", "--output", type=Path, default=Path("."),
                    help="folder for visemes.png, expressions.png, blink.png (default: here)")
    sh.add_argument("--face", type=Path, help=FACE_HELP)

    pv = sub.add_parser("preview", help="open a window: type a line, watch the face say it")
    pv.add_argument("text", nargs="?", help="a line to speak at once")
    pv.add_argument("--face", type=Path, help=FACE_HELP)
    pv.add_argument("--expression", default="neutral", help="starting expression NAME[:0-15]")
    pv.add_argument("--seed", type=_seed, default=0, help="random seed for blinks")
    _language_argument(pv)
    _voice_argument(pv)
    _expressions_argument(pv)
    _motion_arguments(pv)
    pv.add_argument("--frames", type=int, help="run for N frames, then close (scripts, tests)")
    pv.add_argument("--screenshot", type=Path, help="with --frames: save the last frame as PNG")

    ph = sub.add_parser("phonemes", help="print each word's phonemes and visemes")
    _text_arguments(ph)
    _recording_argument(ph)
    _language_argument(ph)
    ph.add_argument("--json", action="store_true", help="print JSON instead of text")
    ph.add_argument("--no-lexicon", action="store_true",
                    help="pronounce every word by the letter-to-sound rules alone")

    sub.add_parser("languages", help="list the languages (espeak-ng's codes and names)")
    sub.add_parser("voices", help="list the voices this machine has (kind:name, languages, "
                                  "sample rate, licence)")

    sv = sub.add_parser("serve", help="the studio: a local web page for making clips")
    sv.add_argument("--host", default="127.0.0.1", help="address to listen on (default "
                    "127.0.0.1; any other needs the token)")
    sv.add_argument("--port", type=int, default=8000, help="port (default 8000)")
    sv.add_argument("--token", help="the token other addresses must give (default: made up "
                    "and printed)")
    sv.add_argument("--state", type=Path, help="folder for uploads and clips (default: "
                    "$XDG_STATE_HOME/snhc-gl/studio)")
    _engine_arguments(sv)

    bt = sub.add_parser("batch", help="render many jobs (JOBS.jsonl or .csv) on Dask: a local "
                                      "cluster of worker processes, or an existing one")
    bt.add_argument("jobs", type=Path, help="one JSON object a line (or CSV with a header): "
                                            '{"id": "intro", "text": "...", say options...}')
    bt.add_argument("-o", "--output", type=Path, required=True,
                    help="the folder for ID.mp4 (and ID.json, ...) and batch.json")
    _engine_arguments(bt)
    bt.add_argument("--dashboard", action="store_true", help="print the Dask dashboard's URL")
    return parser


def _engine_arguments(p: argparse.ArgumentParser) -> None:
    engine = p.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=int, help="worker processes of the local cluster "
                                                    "(default: one per core)")
    engine.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="submit to an existing Dask cluster's scheduler instead")


def language_of(args: argparse.Namespace) -> str:
    """The language code a command names (checked: one line naming the nearest codes)."""
    return languages.find(getattr(args, "lang", languages.DEFAULT)).code


def options_of(args: argparse.Namespace, with_outputs: bool = True) -> SayOptions:
    """The request of a parsed command line, each part from its argument group (a command
    without a group gets that part's defaults; `with_outputs` False: no output files)."""
    def arg(name, default=None):
        return getattr(args, name, default)
    parts = {}
    if hasattr(args, "rate"):
        parts["voice"] = Voice(args.rate, args.pitch, language_of(args), arg("voice"))
    if hasattr(args, "expression"):
        parts["gestures"] = GestureOptions(expression.parse(args.expression),
                                           not args.no_blinks, not args.no_brows,
                                           args.tween, args.head, args.gaze)
    parts["look"] = Look(arg("face"), arg("face_index", 0), arg("size"), arg("renderer", "gl"),
                         arg("background"), _place(arg("place")), arg("transparent", False),
                         arg("on_twos", False), arg("exaggerate", 1.0))
    if with_outputs:
        reads = ("file", "face", "background", "talk", "audio", "fapfile", "expressions")
        parts["targets"] = Targets(**{field: arg(field) for field in OUTPUTS},
                                   fap_fps=arg("fap_fps"),
                                   keep=tuple(Path(arg(n)) for n in reads
                                              if arg(n) not in (None, "-")))
    return SayOptions(arg("seed", 0), arg("fps", 30.0), **parts)
