"""The command line's arguments: the parser of every command (a request's options made from
the one table, options.py), and the request a parsed command line asks for (`options_of`).
app/cli.py runs the commands."""

from __future__ import annotations

import argparse
import difflib
from pathlib import Path

from .. import __version__
from ..core.errors import SnhcError
from ..engine import DEFAULT_LANGUAGE, LANDMARK_NAMES, OUTPUTS, SayOptions, find_language
from .options import DRAWING, FACE, OPTIONS, SCENE, SPEECH, request_of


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


def _options(p: argparse.ArgumentParser, names) -> None:
    """The options named, as the one table (options.py) defines them."""
    for name in names:
        o = OPTIONS[name]
        kw = {"dest": name, "help": o.help}
        if o.flag:
            kw["action"] = "store_true"
        else:
            kw.update(default=o.default, metavar=o.metavar,
                      type=Path if o.file else o.read, choices=o.choices or None)
        p.add_argument(o.option, **{k: v for k, v in kw.items() if v is not None})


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
    _options(say, FACE + SCENE + DRAWING + SPEECH)
    _sink_arguments(say, OUTPUTS)

    enc = sub.add_parser("encode", help="write the text (or a recording) as an SNHC parameter "
                                        "stream (.snhc): phonemes and animation, a few "
                                        "hundred bit/s (a recording's audio: Opus, 24 kbit/s)")
    _text_arguments(enc)
    _recording_argument(enc)
    enc.add_argument("-o", "--output", required=True,
                     help="the .snhc file to write ('-' for stdout)")
    _options(enc, FACE + SPEECH)

    dec = sub.add_parser("decode", help="render an SNHC parameter stream (.snhc) as the "
                                        "sender would have")
    dec.add_argument("talk", metavar="STREAM", help="the .snhc file ('-' reads stdin)")
    dec.add_argument("--preview", action="store_true", help="play it in the preview window")
    _options(dec, FACE + DRAWING)
    _sink_arguments(dec, ("output", "trace", "frames", "wav"))

    snd = sub.add_parser("send", help="speak texts to a receiver or relay over TCP, each "
                                      "as it is ready")
    snd.add_argument("text", nargs="*", help="texts to speak, one utterance each")
    snd.add_argument("-f", "--file", help="speak each line of FILE ('-': stdin, as typed)")
    snd.add_argument("--to", required=True, help="HOST:PORT of the receiver or relay")
    snd.add_argument("--key", help="the relay's publisher key (relay --publish-key)")
    _ssml_argument(snd)
    _recording_argument(snd)
    _options(snd, FACE + SPEECH)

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
    _options(rcv, FACE + DRAWING)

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
    _options(rd, DRAWING)
    rd.add_argument("--trace", type=Path, help="write what was drawn as JSON")
    rd.add_argument("--frames", type=Path, help="also write every frame as PNG into this folder")

    ft = sub.add_parser("fit", help="fit the face model to a photo (dense or 68-point landmarks)")
    ft.add_argument("photo", type=Path, help="a frontal photo of a face")
    ft.add_argument("-o", "--output", type=Path, help="face model to write (FACE.json)")
    ft.add_argument("--preview-png", type=Path,
                    help="draw the fitted mesh and feature points over the photo")
    ft.add_argument("--face-index", type=int, default=0,
                    help="which face when there are several, 0 the largest (default)")
    ft.add_argument("--points", type=Path,
                    help="feature points by hand instead of the landmark model: JSON of "
                         "MPEG-4 names to [x, y] pixels")
    ft.add_argument("--landmarks", choices=LANDMARK_NAMES,
                    help="the landmark model: mediapipe (MediaPipe's face landmarker, the "
                         "default where installed) or dlib (its 68 points)")
    ft.add_argument("--voice", metavar="NAME",
                    help="the voice the face speaks with (stored in FACE.json; --voice of say "
                         "overrides it)")

    sh = sub.add_parser("sheet", help="render contact sheets: visemes, expressions, a blink")
    _options(sh, ("expressions",))
    sh.add_argument("-o", "--output", type=Path, default=Path("."),
                    help="folder for visemes.png, expressions.png, blink.png (default: here)")
    sh.add_argument("--face", type=Path, help=FACE_HELP)

    pv = sub.add_parser("preview", help="open a window: type a line, watch the face say it")
    pv.add_argument("text", nargs="?", help="a line to speak at once")
    pv.add_argument("--face", type=Path, help=FACE_HELP)
    _options(pv, ("expression", "seed", "lang", "voice", "expressions", "tween", "head", "gaze"))
    pv.add_argument("--frames", type=int, help="run for N frames, then close (scripts, tests)")
    pv.add_argument("--screenshot", type=Path, help="with --frames: save the last frame as PNG")

    ph = sub.add_parser("phonemes", help="print each word's phonemes and visemes")
    _text_arguments(ph)
    _recording_argument(ph)
    _options(ph, ("lang",))
    ph.add_argument("--json", action="store_true", help="print JSON instead of text")
    ph.add_argument("--no-lexicon", action="store_true",
                    help="pronounce every word by the letter-to-sound rules alone")

    sub.add_parser("languages", help="list the languages (espeak-ng's codes and names)")
    vo = sub.add_parser("voices", help="list the voices this machine has (kind:name, "
                        "language, sex, sample rate, licence, where from); natural ones first")
    vo.add_argument("--sample", metavar="NAME", help="write a short sample of the voice NAME "
                    "(as --voice takes it) instead")
    vo.add_argument("-o", "--output", type=Path, help="where the sample goes (default "
                    "NAME.wav, the name's ':' as '-')")
    vo.add_argument("--lang", help="the sample's language, for a voice that speaks any "
                    "(default: US English)")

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
    return find_language(getattr(args, "lang", DEFAULT_LANGUAGE)).code


def options_of(args: argparse.Namespace, with_outputs: bool = True) -> SayOptions:
    """The request of a parsed command line (options.request_of of its values; a command
    without an option gets its default; `with_outputs` False: no output files)."""
    reads = tuple(Path(getattr(args, n)) for n in ("file", "talk", "audio", "fapfile")
                  if getattr(args, n, None) not in (None, "-"))
    return request_of(vars(args), with_outputs, reads)
