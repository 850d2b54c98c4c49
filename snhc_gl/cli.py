"""Command line: parses arguments, calls the pipeline, reports errors on one line (exit 2)."""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from . import __version__, expression, pipeline, speech, ttp
from .errors import SnhcError
from .phonetics import split_diphthong, viseme_of


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, like every other user error
        raise SnhcError(f"{message} (see snhc-gl {self.prog.split()[-1]} --help)")


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--size {text!r} is not WIDTHxHEIGHT, e.g. 512x600") \
            from None
    return w, h


MAX_SEED = 2 ** 32 - 1


def _seed(text: str) -> int:
    try:
        seed = int(text)
    except ValueError:
        seed = -1
    if not 0 <= seed <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"--seed {text!r} is not a whole number 0-{MAX_SEED}")
    return seed


def _place(text: str | None) -> tuple[float, float, float] | None:
    if text is None:
        return None
    try:
        x, y, scale = (float(v) for v in text.split(","))
    except ValueError:
        raise SnhcError(f"--place {text!r} is not X,Y,SCALE, e.g. 640,360,0.8") from None
    if not 0.05 <= scale <= 20:
        raise SnhcError(f"--place scale {scale:g} is out of range; give 0.05-20")
    return x, y, scale


def _read_text(args: argparse.Namespace) -> str:
    if args.file is not None:
        if args.text is not None:
            raise SnhcError("give the text either as an argument or with -f, not both")
        if args.file == "-":
            return sys.stdin.read()
        try:
            return Path(args.file).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise SnhcError(f"cannot read -f {args.file}: {exc}") from None
    if args.text == "-":
        return sys.stdin.read()
    if args.text is None:
        raise SnhcError("no text given; pass it as an argument, with -f FILE, or - for stdin")
    return args.text


def _text_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("text", nargs="?", help="the text to speak ('-' reads stdin)")
    p.add_argument("-f", "--file", help="read the text from FILE ('-' for stdin)")


def _speech_arguments(p: argparse.ArgumentParser) -> None:
    """What the face does while it speaks: the options say, encode and send share."""
    p.add_argument("--fps", type=float, default=30.0, help="frame rate (default 30, NTSC)")
    p.add_argument("--seed", type=_seed, default=0, help="random seed (default 0)")
    p.add_argument("--rate", type=int, default=speech.DEFAULT_RATE_WPM,
                   help=f"speaking rate in words per minute (default {speech.DEFAULT_RATE_WPM})")
    p.add_argument("--pitch", type=int, default=speech.DEFAULT_PITCH,
                   help=f"voice pitch 0-100 (default {speech.DEFAULT_PITCH})")
    p.add_argument("--expression", default="neutral",
                   help="starting expression NAME[:0-15]: neutral, joy, sadness, anger, "
                        "fear, disgust, surprise (inline tags like [joy 12] change it)")
    p.add_argument("--no-blinks", action="store_true", help="no random blinks")
    p.add_argument("--no-brows", action="store_true", help="no brow raises on stressed words")


def _face_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--face", type=Path,
                   help="face model (FACE.json), or a photo: fitted on the fly and cached "
                        "(default: the bundled portrait)")
    p.add_argument("--face-index", type=int, default=0,
                   help="with a photo of several faces: which one, 0 the largest")


def _output_arguments(p: argparse.ArgumentParser) -> None:
    """Where rendered frames go: the options say, decode and receive share."""
    p.add_argument("--size", type=_size, help="output WIDTHxHEIGHT (default: the photo's)")
    p.add_argument("--renderer", choices=pipeline.RENDERERS, default="gl",
                   help="gl: OpenGL through EGL (default); cpu: the paper's forward affine "
                        "mapping with NSAT hole filling; cpu-inverse: inverse mapping")


def _sink_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--trace", type=Path, help="write what was drawn, frame by frame, as JSON")
    p.add_argument("--frames", type=Path, help="also write every frame as PNG into this folder")
    p.add_argument("--wav", type=Path, help="also write the speech as a WAV file")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="snhc-gl", description="Text-driven MPEG-4 SNHC talking head.")
    parser.add_argument("--version", action="version", version=f"snhc-gl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    say = sub.add_parser("say", help="render a video of the face speaking the text")
    _text_arguments(say)
    say.add_argument("-o", "--output", type=Path, help="MP4 file to write")
    _face_arguments(say)
    say.add_argument("--background", type=Path,
                     help="a still scene to compose the talking head into (output: its size)")
    say.add_argument("--place", help="with --background: X,Y,SCALE, where the centre of the "
                                     "head goes in the scene and how much the photo is scaled")
    _output_arguments(say)
    _speech_arguments(say)
    _sink_arguments(say)
    say.add_argument("--fap", type=Path, help="also write the animation as an MPEG-4 .fap file")
    say.add_argument("--fap-fps", type=float, help="the .fap file's frame rate (default: --fps)")
    say.add_argument("--cues", type=Path,
                     help="Rhubarb Lip Sync mouth cues: OUT.tsv, OUT.json or OUT.dat (Moho)")
    say.add_argument("--speech-marks", type=Path,
                     help="Amazon Polly speech marks (word and viseme events): OUT.jsonl")
    say.add_argument("--visemes", type=Path,
                     help="per-frame weights of the 15 Oculus/OpenXR visemes: OUT.csv")

    enc = sub.add_parser("encode", help="write the text as an SNHC parameter stream (.snhc): "
                                        "phonemes and animation, a few hundred bit/s")
    _text_arguments(enc)
    enc.add_argument("-o", "--output", required=True,
                     help="the .snhc file to write ('-' for stdout)")
    _face_arguments(enc)
    _speech_arguments(enc)

    dec = sub.add_parser("decode", help="render an SNHC parameter stream (.snhc) as the "
                                        "sender would have")
    dec.add_argument("stream", help="the .snhc file ('-' reads stdin)")
    dec.add_argument("-o", "--output", type=Path, help="MP4 file to write")
    dec.add_argument("--preview", action="store_true", help="play it in the preview window")
    _face_arguments(dec)
    _output_arguments(dec)
    _sink_arguments(dec)

    snd = sub.add_parser("send", help="speak texts to a receiver or relay over TCP, each "
                                      "as it is ready")
    snd.add_argument("text", nargs="*", help="texts to speak, one utterance each")
    snd.add_argument("-f", "--file", help="speak each line of FILE ('-': stdin, as typed)")
    snd.add_argument("--to", required=True, help="HOST:PORT of the receiver or relay")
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
    _face_arguments(rcv)
    _output_arguments(rcv)

    rly = sub.add_parser("relay", help="fan one sender's stream out to many receivers")
    rly.add_argument("--listen", required=True, help="[HOST:]PORT to listen on (port 0: any)")
    rly.add_argument("--once", action="store_true",
                     help="exit when the first sender's stream has ended")

    rd = sub.add_parser("render", help="animate the face from an MPEG-4 .fap file")
    rd.add_argument("fapfile", type=Path, help="the .fap file (version 2.1, Xface/Greta style)")
    rd.add_argument("-o", "--output", type=Path, help="MP4 file to write")
    rd.add_argument("--audio", type=Path, help="a WAV file to mux in")
    rd.add_argument("--face", type=Path, help="face model or photo (default: the bundled one)")
    rd.add_argument("--size", type=_size, help="output WIDTHxHEIGHT (default: the photo's)")
    rd.add_argument("--renderer", choices=pipeline.RENDERERS, default="gl")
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

    sh = sub.add_parser("sheet", help="render contact sheets: visemes, expressions, a blink")
    sh.add_argument("-o", "--output", type=Path, default=Path("."),
                    help="folder for visemes.png, expressions.png, blink.png (default: here)")
    sh.add_argument("--face", type=Path, help="face model or photo (default: the bundled one)")

    pv = sub.add_parser("preview", help="open a window: type a line, watch the face say it")
    pv.add_argument("text", nargs="?", help="a line to speak at once")
    pv.add_argument("--face", type=Path, help="face model or photo (default: the bundled one)")
    pv.add_argument("--expression", default="neutral", help="starting expression NAME[:0-15]")
    pv.add_argument("--seed", type=_seed, default=0, help="random seed for blinks")
    pv.add_argument("--frames", type=int, help="run for N frames, then close (scripts, tests)")
    pv.add_argument("--screenshot", type=Path, help="with --frames: save the last frame as PNG")

    ph = sub.add_parser("phonemes", help="print each word's phonemes and visemes")
    _text_arguments(ph)
    ph.add_argument("--json", action="store_true", help="print JSON instead of text")
    ph.add_argument("--no-lexicon", action="store_true",
                    help="pronounce every word by the letter-to-sound rules alone")
    return parser


def _options(args: argparse.Namespace, **given) -> pipeline.SayOptions:
    """SayOptions from whichever of the shared argument groups the command has."""
    names = {"output": "output", "face": "face", "face_index": "face_index", "size": "size",
             "fps": "fps", "seed": "seed", "rate": "rate_wpm", "pitch": "pitch",
             "trace": "trace", "frames": "frames", "wav": "wav", "renderer": "renderer",
             "background": "background", "fap": "fap", "fap_fps": "fap_fps", "cues": "cues",
             "speech_marks": "speech_marks", "visemes": "visemes"}
    values = {field: getattr(args, arg) for arg, field in names.items() if hasattr(args, arg)}
    if hasattr(args, "expression"):
        values.update(expression=expression.parse(args.expression),
                      blinks=not args.no_blinks, brows=not args.no_brows)
    if getattr(args, "place", None) is not None:
        values["place"] = _place(args.place)
    values.update(given)
    return pipeline.SayOptions(**values)


def cmd_say(args: argparse.Namespace) -> int:
    text = _read_text(args)
    outputs = (args.output, args.frames, args.wav, args.trace, args.fap, args.cues,
               args.speech_marks, args.visemes)
    if all(o is None for o in outputs):
        raise SnhcError("say needs an output: -o OUT.mp4, --frames DIR, --wav, --trace, "
                        "--fap, --cues, --speech-marks or --visemes")
    result = pipeline.say(text, _options(args), progress=pipeline.terminal_progress())
    print(f"{result.frame_count} frames, {result.audio_seconds:.2f} s of speech, "
          f"{result.size[0]}x{result.size[1]}, rendered at {result.real_time_factor:.1f}x "
          f"real time", file=sys.stderr)
    return 0


def cmd_encode(args: argparse.Namespace) -> int:
    text = _read_text(args)
    to_stdout = args.output == "-"
    opts = _options(args, output=None)
    data, result = pipeline.encode(text, opts, None if to_stdout else Path(args.output))
    if to_stdout:
        sys.stdout.buffer.write(data)
        sys.stdout.buffer.flush()
    print(f"{result.size_bytes} bytes for {result.audio_seconds:.2f} s of speech: "
          f"{result.bits_per_second:.0f} bit/s", file=sys.stderr)
    return 0


def cmd_decode(args: argparse.Namespace) -> int:
    if not (args.output or args.frames or args.wav or args.trace or args.preview):
        raise SnhcError("decode needs an output: -o OUT.mp4, --frames DIR, --wav, --trace "
                        "or --preview")
    if args.stream == "-":
        data = sys.stdin.buffer.read()
    else:
        try:
            data = Path(args.stream).read_bytes()
        except OSError as exc:
            raise SnhcError(f"cannot read the stream {args.stream}: {exc.strerror}") from None
    opts = _options(args)
    if args.preview:
        from .preview import play_stream
        play_stream(data, opts)
        if not (args.output or args.frames or args.wav or args.trace):
            return 0
    result = pipeline.decode(data, opts, progress=pipeline.terminal_progress())
    print(f"{result.frame_count} frames, {result.audio_seconds:.2f} s of speech, "
          f"{result.size[0]}x{result.size[1]}, rendered at {result.real_time_factor:.1f}x "
          f"real time", file=sys.stderr)
    return 0


def _say(message: str) -> None:
    print(f"snhc-gl: {message}", file=sys.stderr, flush=True)


def cmd_send(args: argparse.Namespace) -> int:
    from .stream.link import parse_address
    address = parse_address(args.to)
    if args.file is not None and args.text:
        raise SnhcError("give the texts either as arguments or with -f, not both")
    if args.file is None:
        if not args.text:
            raise SnhcError("no text given; pass texts as arguments or -f FILE ('-': stdin)")
        for text in args.text:  # every argument is checked before anything is sent
            ttp.transcribe(text)
        texts = args.text
    else:
        texts = _lines(args.file)
    count, sent = pipeline.send(address, texts, _options(args), skip_bad=args.file is not None)
    _say(f"sent {count} utterance(s), {sent} bytes, to {address[0]}:{address[1]}")
    return 0


def _lines(name: str):
    """The non-blank lines of a file or stdin, each as soon as it is read (the file is
    opened now, so that a missing one is reported before anything is sent)."""
    try:
        fh = sys.stdin if name == "-" else open(name, encoding="utf-8")
    except OSError as exc:
        raise SnhcError(f"cannot read -f {name}: {exc.strerror}") from None

    def lines():
        with fh:
            for line in fh:
                if line.strip():
                    yield line.strip()
    return lines()


def cmd_receive(args: argparse.Namespace) -> int:
    from .stream import link
    if args.output is None and not args.preview:
        raise SnhcError("receive needs an output: -o FOLDER or --preview")
    if args.output is not None and not args.output.is_dir():
        raise SnhcError(f"-o {args.output} is not a folder; give an existing folder")
    opts = _options(args, output=None, trace=None, wav=None)
    if args.source is not None:
        sock = link.subscribe(link.parse_address(args.source))
    else:
        sock = link.accept_one(link.parse_address(args.listen),
                               lambda a: _say(f"listening on {a[0]}:{a[1]}"))
    if args.preview:
        from .preview import play_link
        got = play_link(sock, opts)
    else:
        got = pipeline.receive(sock, args.output, opts, args.trace, args.wav, _say)
    _say(f"received {got.utterances} utterance(s); {got.reason}")
    return 0 if got.reason == link.END_OF_STREAM else 1


def cmd_relay(args: argparse.Namespace) -> int:
    from .stream import link
    link.run_relay(link.parse_address(args.listen), args.once, _say)
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    if args.output is None and args.frames is None and args.trace is None:
        raise SnhcError("render needs an output: -o OUT.mp4, --frames DIR or --trace")
    opts = pipeline.SayOptions(output=args.output, face=args.face, size=args.size,
                               trace=args.trace, frames=args.frames, renderer=args.renderer,
                               blinks=False, brows=False)
    result = pipeline.render_fap(args.fapfile, opts, args.audio,
                                 progress=pipeline.terminal_progress())
    print(f"{result.frame_count} frames, {result.size[0]}x{result.size[1]}, rendered at "
          f"{result.real_time_factor:.1f}x real time", file=sys.stderr)
    return 0


def cmd_fit(args: argparse.Namespace) -> int:
    if args.output is None and args.preview_png is None:
        raise SnhcError("fit needs an output: -o FACE.json and/or --preview-png FILE.png")
    for target in (args.output, args.preview_png):
        if target is not None:
            from .video import check_writable
            check_writable(target)
    fitted = pipeline.fit_face(args.photo, args.points, args.face_index)
    print(fitted.quality.summary(), file=sys.stderr)
    if args.output is not None:
        fitted.face.save_atomic(args.output)
        print(f"wrote {args.output}", file=sys.stderr)
    if args.preview_png is not None:
        from .overlay import draw_fit
        draw_fit(fitted.face, args.preview_png, fitted.quality)
        print(f"wrote {args.preview_png}", file=sys.stderr)
    return 0


def cmd_sheet(args: argparse.Namespace) -> int:
    if not args.output.is_dir():
        raise SnhcError(f"-o {args.output} is not a folder; give an existing folder")
    from .sheet import write_sheets
    for path in write_sheets(pipeline.load_face(args.face), args.output):
        print(path)
    return 0


def cmd_preview(args: argparse.Namespace) -> int:
    if args.screenshot is not None and args.frames is None:
        raise SnhcError("--screenshot needs --frames N (the frame to save)")
    if args.frames is not None and args.frames < 1:
        raise SnhcError(f"--frames {args.frames} must be at least 1")
    if args.screenshot is not None:
        from .video import check_writable
        check_writable(args.screenshot)
    face = pipeline.load_face(args.face)
    start = expression.parse(args.expression)
    from .preview import Preview
    app = Preview(face, start, args.seed, face_source=args.face)
    try:
        if args.text:
            app.speak(args.text)
        app.run(args.frames, args.screenshot)
    finally:
        app.close()
    return 0


def cmd_phonemes(args: argparse.Namespace) -> int:
    tokens = ttp.transcribe(_read_text(args), use_lexicon=not args.no_lexicon)
    rows = []
    for tok in tokens:
        if isinstance(tok, ttp.Pause):
            rows.append({"pause": tok.mark})
            continue
        if isinstance(tok, ttp.Mark):
            rows.append({"expression": tok.expression.name,
                         "intensity": tok.expression.intensity})
            continue
        visemes = [viseme_of(part) for s in tok.sounds
                   for part, _, _ in split_diphthong(s.symbol, 0.0, 1.0)]
        row = {"word": tok.text, "source": tok.source,
               "phonemes": [s.symbol for s in tok.sounds],
               "stress": [s.stress for s in tok.sounds], "visemes": visemes}
        if tok.origin:
            row["from"] = tok.origin
        rows.append(row)
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        for r in rows:
            if "pause" in r:
                print(f"{r['pause']}")
            elif "expression" in r:
                print(f"[{r['expression']} {r['intensity']}]")
            else:
                print(f"{r['word']}\t{' '.join(r['phonemes'])}\t"
                      f"visemes {' '.join(map(str, r['visemes']))}")
    return 0


class _WarningFormat(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        return f"snhc-gl: warning: {record.getMessage()}"


def main(argv: list[str] | None = None) -> int:
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_WarningFormat())
    log = logging.getLogger("snhc_gl")
    log.addHandler(handler)
    log.propagate = False
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        commands = {"say": cmd_say, "encode": cmd_encode, "decode": cmd_decode,
                    "send": cmd_send, "receive": cmd_receive, "relay": cmd_relay,
                    "render": cmd_render, "fit": cmd_fit, "sheet": cmd_sheet,
                    "preview": cmd_preview, "phonemes": cmd_phonemes}
        return commands[args.command](args)
    except SnhcError as exc:
        print(f"snhc-gl: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("snhc-gl: interrupted", file=sys.stderr)
        return 130
    finally:
        log.removeHandler(handler)


if __name__ == "__main__":
    sys.exit(main())
