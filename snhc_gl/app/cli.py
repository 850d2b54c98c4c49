"""Command line: parses arguments, calls the engine, reports errors on one line (exit 2)."""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import os
import signal
import sys
from dataclasses import replace
from pathlib import Path

from .. import engine
from ..core.errors import SnhcError
from ..engine import (OUTPUTS, Recording, as_ssml, check_voice, library_of,
                      limits, load_face, parse_expression, transcribe)
from .arguments import build_parser, language_of, options_of
from .inputs import read_text, source_of
from .progress import terminal_progress


def cmd_say(args: argparse.Namespace) -> int:
    source = source_of(args)
    if all(getattr(args, field) is None for field in OUTPUTS):
        flags = [kind.flag for kind in OUTPUTS.values()]
        raise SnhcError(f"say needs an output: {', '.join(flags[:-1])} or {flags[-1]}")
    result = engine.say(source, options_of(args), progress=terminal_progress())
    print(f"{result.frame_count} frames, {result.audio_seconds:.2f} s of speech, "
          f"{result.size[0]}x{result.size[1]}, rendered at {result.real_time_factor:.1f}x "
          f"real time", file=sys.stderr)
    return 0


def cmd_encode(args: argparse.Namespace) -> int:
    source = source_of(args)
    to_stdout = args.output == "-"
    opts = options_of(args, with_outputs=False)
    data, result = engine.encode(source, opts, None if to_stdout else Path(args.output))
    if to_stdout:
        sys.stdout.buffer.write(data)
        sys.stdout.buffer.flush()
    audio = result.cost.get("audio", 0.0) / max(result.audio_seconds, 1e-9)
    split = (f" ({result.bits_per_second - audio:.0f} bit/s of events and packets, "
             f"{audio:.0f} of Opus audio)" if audio else "")
    print(f"{result.size_bytes} bytes for {result.audio_seconds:.2f} s of speech: "
          f"{result.bits_per_second:.0f} bit/s{split}", file=sys.stderr)
    return 0


def cmd_decode(args: argparse.Namespace) -> int:
    if not (args.output or args.frames or args.wav or args.trace or args.preview):
        raise SnhcError("decode needs an output: -o OUT.mp4, --frames DIR, --wav, --trace "
                        "or --preview")
    try:
        with (open(args.talk, "rb") if args.talk != "-"
              else contextlib.nullcontext(sys.stdin.buffer)) as f:  # stdin stays open
            data = f.read(limits.MAX_STREAM_BYTES + 1)  # read_all refuses more: never a 2 GB file
    except OSError as exc:
        raise SnhcError(f"cannot read the stream {args.talk}: {exc.strerror}") from None
    opts = options_of(args)
    if args.preview:
        from .preview import play_stream
        play_stream(data, opts)
        if not (args.output or args.frames or args.wav or args.trace):
            return 0
    result = engine.decode(data, opts, progress=terminal_progress())
    print(f"{result.frame_count} frames, {result.audio_seconds:.2f} s of speech, "
          f"{result.size[0]}x{result.size[1]}, rendered at {result.real_time_factor:.1f}x "
          f"real time", file=sys.stderr)
    return 0


def _say(message: str) -> None:
    print(f"snhc-gl: {message}", file=sys.stderr, flush=True)


def cmd_send(args: argparse.Namespace) -> int:
    address = engine.parse_address(args.to)
    if args.file is not None and args.text:
        raise SnhcError("give the texts either as arguments or with -f, not both")
    opts = options_of(args)
    if args.audio is not None:  # one recording; the texts (or the file), if any, its transcript
        transcript = (read_text(argparse.Namespace(text=None, file=args.file))
                      if args.file is not None else " ".join(args.text) or None)
        count, sent = engine.send(address, Recording(args.audio, transcript), opts,
                                    key=args.key)
    elif args.file is not None:
        as_given = as_ssml if args.ssml else str
        count, sent = engine.send(address, map(as_given, _lines(args.file)), opts,
                                    skip_bad=True, key=args.key)
    else:
        if not args.text:
            raise SnhcError("no text given; pass texts as arguments or -f FILE ('-': stdin)")
        texts = [as_ssml(t) if args.ssml else t for t in args.text]
        for text in texts:  # every argument is checked before anything is sent
            transcribe(text, opts.voice.language)
        count, sent = engine.send(address, texts, opts, key=args.key)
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
    if args.output is None and not args.preview:
        raise SnhcError("receive needs an output: -o FOLDER or --preview")
    if args.output is not None and not args.output.is_dir():
        raise SnhcError(f"-o {args.output} is not a folder; give an existing folder")
    opts = options_of(args, with_outputs=False)
    first = b""
    if args.source is not None:
        sock = engine.subscribe(engine.parse_address(args.source))
    else:
        sock, first = engine.accept_stream(engine.parse_address(args.listen),
                                         lambda a: _say(f"listening on {a[0]}:{a[1]}"))
    follow = args.source is not None and not args.once
    if args.preview:
        from .preview import play_link
        got = play_link(sock, opts, first, follow)
    else:
        got = engine.receive(sock, args.output, opts, args.trace, args.wav, _say, first,
                               follow)
    _say(f"received {got.utterances} utterance(s); {got.reason}")
    return 0 if got.reason == engine.END_OF_STREAM else 1


def cmd_relay(args: argparse.Namespace) -> int:
    engine.run_relay(engine.parse_address(args.listen), args.once, _say, key=args.publish_key)
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    if args.output is None and args.frames is None and args.trace is None:
        raise SnhcError("render needs an output: -o OUT.mp4, --frames DIR or --trace")
    opts = options_of(args)
    result = engine.render_fap(args.fapfile, opts, args.audio,
                                 progress=terminal_progress())
    print(f"{result.frame_count} frames, {result.size[0]}x{result.size[1]}, rendered at "
          f"{result.real_time_factor:.1f}x real time", file=sys.stderr)
    return 0


def cmd_fit(args: argparse.Namespace) -> int:
    if args.output is None and args.preview_png is None:
        raise SnhcError("fit needs an output: -o FACE.json and/or --preview-png FILE.png")
    for target in (args.output, args.preview_png):
        if target is not None:
            engine.check_writable(target)
    if args.voice is not None:
        check_voice(args.voice)
    fitted = engine.fit_face(args.photo, args.points, args.face_index,
                             landmarks=args.landmarks)
    print(fitted.quality.summary(), file=sys.stderr)
    if args.output is not None:
        face = fitted.face if args.voice is None else replace(fitted.face, voice=args.voice)
        face.save_atomic(args.output)
        print(f"wrote {args.output}", file=sys.stderr)
    if args.preview_png is not None:
        engine.draw_fit(fitted.face, args.preview_png, fitted.quality)
        print(f"wrote {args.preview_png}", file=sys.stderr)
    return 0


def cmd_sheet(args: argparse.Namespace) -> int:
    if not args.output.is_dir():
        raise SnhcError(f"-o {args.output} is not a folder; give an existing folder")
    library = library_of(args.expressions)
    for path in engine.write_sheets(load_face(args.face), args.output, library):
        print(path)
    return 0


def cmd_preview(args: argparse.Namespace) -> int:
    if args.screenshot is not None and args.frames is None:
        raise SnhcError("--screenshot needs --frames N (the frame to save)")
    if args.frames is not None and args.frames < 1:
        raise SnhcError(f"--frames {args.frames} must be at least 1")
    if args.screenshot is not None:
        engine.check_writable(args.screenshot)
    face = load_face(args.face)
    library = library_of(args.expressions)
    start = parse_expression(args.expression, library)
    if args.voice is not None:
        check_voice(args.voice)
        face = replace(face, voice=args.voice)  # this session's voice, the file untouched
    from .preview import Preview
    app = Preview(face, start, args.seed, face_source=args.face, language=language_of(args),
                  head=args.head, gaze=args.gaze, tween=args.tween, library=library)
    try:
        if args.text:
            app.speak(args.text)
        app.run(args.frames, args.screenshot)
    finally:
        app.close()
    return 0


def cmd_batch(args: argparse.Namespace) -> int:
    """Exit 0 only when every job succeeded (1: some failed; batch.json says which)."""
    from . import batch
    from .jobs import read_jobs
    batch.check_workers(args.workers)
    if args.scheduler is not None:
        batch.scheduler_address(args.scheduler)
    jobs = read_jobs(args.jobs)
    summary = batch.run(jobs, args.output, args.workers, args.scheduler, args.dashboard,
                        announce=_say)
    _say(f"{summary.done} rendered, {summary.skipped} unchanged, {summary.failed} failed; "
         f"{summary.video_seconds:.1f} s of video in {summary.seconds:.1f} s "
         f"({args.output / batch.RECORD})")
    return 1 if summary.failed else 0


def cmd_languages(args: argparse.Namespace) -> int:
    """Every language: code, scripts, name; the default first."""
    for lang in engine.language_table():
        print(f"{lang.code}\t{'+'.join(s.title() for s in lang.scripts)}\t{lang.name}"
              + ("\t(default; snhc-gl's own front end)" if lang.own_front_end else ""))
    return 0


def cmd_serve(args: argparse.Namespace) -> int:
    from .studio import serve
    state = args.state or Path(os.environ.get("XDG_STATE_HOME") or Path.home() / ".local" /
                               "state") / "snhc-gl" / "studio"
    serve(args.host, args.port, state, args.workers, args.scheduler, args.token,
          lambda m: print(m, file=sys.stderr, flush=True))
    return 0


def cmd_voices(args: argparse.Namespace) -> int:
    """Every voice this machine has, natural ones first, the characters and effects last
    (the name --voice takes, language, sex, rate, licence, where from); or one's sample."""
    if args.sample is not None:
        target = args.output or Path(args.sample.replace(":", "-") + ".wav")
        engine.check_writable(target)
        data, text = engine.voice_sample(args.sample, args.lang)
        engine.write_bytes(target, data)
        print(f"wrote {target}: {args.sample or 'espeak'} saying \"{text}\"", file=sys.stderr)
        return 0
    listed = sorted(engine.voice_listing(), key=lambda v: (v.more, not v.natural))
    for v in listed:
        print("\t".join([v.name, v.languages, v.sex or "-", f"{v.sample_rate} Hz",
                         ("natural" if v.natural else "more" if v.more else "synthetic"),
                         v.licence, v.source]))
    return 0


def cmd_phonemes(args: argparse.Namespace) -> int:
    code = language_of(args)
    if args.audio is not None:
        return _aligned_phonemes(args, code)
    rows = engine.phoneme_rows(read_text(args), code, lexicon=not args.no_lexicon)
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


def _aligned_phonemes(args: argparse.Namespace, language: str) -> int:
    """`phonemes --audio`: the words and phonemes of a recording with their times."""
    got = engine.aligned_words(source_of(args), language)
    if args.json:
        print(json.dumps(got, indent=1))
    else:
        for r in got["words"]:
            print(f"{r['start']:7.3f} {r['end']:7.3f}  {r['word'] or '?'}\t"
                  + " ".join(f"{p['symbol']}@{p['start']:.3f}" for p in r["phonemes"]))
    return 0


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised where the program is, so that it unwinds as Ctrl+C does:
    temporary outputs removed, ffmpeg stopped, nothing published."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _terminate(signum, frame) -> None:
    raise Terminated(signum)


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
    previous = {sig: signal.signal(sig, _terminate) for sig in (signal.SIGTERM, signal.SIGHUP)}
    try:
        args = parser.parse_args(argv)
        commands = {"say": cmd_say, "encode": cmd_encode, "decode": cmd_decode,
                    "send": cmd_send, "receive": cmd_receive, "relay": cmd_relay,
                    "render": cmd_render, "fit": cmd_fit, "sheet": cmd_sheet,
                    "preview": cmd_preview, "phonemes": cmd_phonemes,
                    "languages": cmd_languages, "voices": cmd_voices, "batch": cmd_batch,
                    "serve": cmd_serve}
        return commands[args.command](args)
    except SnhcError as exc:
        print(f"snhc-gl: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (`| head`): stop quietly, as `cat` does
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
    except OSError as exc:  # a full disk, a vanished folder: what failed, on one line
        where = f" ({exc.filename})" if exc.filename else ""
        print(f"snhc-gl: cannot go on: {exc.strerror or exc}{where}; nothing was written",
              file=sys.stderr)
        return 2
    except MemoryError:
        print("snhc-gl: out of memory; give a shorter text or a smaller input", file=sys.stderr)
        return 2
    except KeyboardInterrupt as stop:  # Ctrl+C, or a Terminated signal; `written` if any was
        signum = getattr(stop, "signum", None) or signal.SIGINT
        what = "interrupted" if signum == signal.SIGINT else \
            f"stopped by {signal.Signals(signum).name}"
        print(f"snhc-gl: {what}; {getattr(stop, 'written', 'nothing was written')}",
              file=sys.stderr)
        return 128 + signum
    finally:
        for sig, handler_before in previous.items():
            signal.signal(sig, handler_before)
        log.removeHandler(handler)


if __name__ == "__main__":
    sys.exit(main())
