"""Who speaks: the one registry of voice kinds, and a voice's name (`--voice`, FACE.json's
`voice`, a stream's header) to the voice.

* `espeak:VARIANT` (`espeak:f3`, `espeak:klatt2`, `espeak:whisper`): espeak-ng's own variants
  (espeakng-loader's `voices/!v`), in every language; `espeak` or "" is its default voice.
  The phonemes are timed by espeak-ng's events (synth.py, espeak_reads.py).
* `flite:NAME` (kal, kal16, awb, rms, slt): the `flite` program, US English; the face shows
  flite's own phonemes at its own segment times (flite.py).
* `piper:PATH.onnx` or `piper:NAME` (a voice file in the voices folder, VOICES_ENV or
  $XDG_DATA_HOME/snhc-gl/voices): a Piper neural voice, with the `piper` extra; it is given
  the phonemes the face shows and says how long each took (piper_voice.py).

Every kind speaks the same tokens (words, pauses; SSML breaks are made exact afterwards by
synth.timed_pauses for all of them) and gives a Speech whose timeline is its own clock.
"""

from __future__ import annotations

import difflib
import functools
import logging
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import espeakng_loader

from ..core.errors import SnhcError
from .languages import Language

log = logging.getLogger("snhc_gl")
VOICES_ENV = "SNHC_GL_VOICES"


@dataclass(frozen=True)
class VoiceInfo:
    """One voice as `snhc-gl voices` lists it."""

    name: str  # kind:name, as --voice takes it
    languages: str  # "any" or espeak-ng codes
    sample_rate: int
    licence: str


@functools.cache
def espeak_variants() -> tuple[str, ...]:
    folder = Path(espeakng_loader.get_data_path()) / "voices" / "!v"
    return tuple(sorted(p.name for p in folder.iterdir() if p.is_file()))


def kind_of(name: str) -> tuple[str, str]:
    """(kind, the rest) of a voice's name; "" and "espeak" are espeak-ng's default voice."""
    kind, _, rest = name.strip().partition(":")
    kind = kind.lower() or "espeak"
    if kind not in KINDS:
        raise SnhcError(f"no voice kind {kind[:20]!r}; give espeak:VARIANT, flite:NAME or "
                        "piper:PATH.onnx (snhc-gl voices lists this machine's)")
    return kind, rest.strip()


def check(name: str, lang: Language | None = None) -> None:
    """SnhcError (one line: what to do) unless the voice exists here and speaks `lang`
    (None: any language it has)."""
    kind, rest = kind_of(name)
    KINDS[kind].check(rest, lang)


def speak(name: str, reader, tokens: tuple, lang: Language, rate_wpm: int, pitch: int):
    """(tokens with the sounds spoken, Speech) of the tokens in the voice `name`; `reader`
    is the language's front end (espeak-ng's voices speak through it)."""
    kind, rest = kind_of(name)
    KINDS[kind].check(rest, lang)
    return KINDS[kind].speak(rest, reader, tokens, lang, rate_wpm, pitch)


def sample_rate(name: str) -> int:
    kind, rest = kind_of(name)
    return KINDS[kind].sample_rate(rest)


def canonical(name: str) -> str:
    """The name a stream carries: "" for espeak-ng's default voice, else kind:name with a
    Piper voice by its file's name (the receiver finds it in its own voices folder)."""
    kind, rest = kind_of(name)
    if kind == "espeak" and not rest:
        return ""
    if kind == "piper":
        rest = Path(rest).name.removesuffix(".onnx")
    return f"{kind}:{rest}"


def listing() -> list[VoiceInfo]:
    return [v for kind in KINDS.values() for v in kind.listing()]


class _Espeak:
    licence = "GPL-3.0-or-later (espeak-ng)"

    def check(self, variant: str, lang: Language) -> None:
        if variant and variant not in espeak_variants():
            near = difflib.get_close_matches(variant, espeak_variants(), n=4)
            raise SnhcError(f"espeak-ng has no voice variant {variant[:40]!r}"
                            + (f"; the nearest: {', '.join(near)}" if near else "")
                            + " (snhc-gl voices lists them)")

    def speak(self, variant, reader, tokens, lang, rate_wpm, pitch):
        return reader.speak_espeak(tokens, lang, rate_wpm, pitch, variant)

    def sample_rate(self, variant: str) -> int:
        from .synth import SAMPLE_RATE
        return SAMPLE_RATE

    def listing(self) -> list[VoiceInfo]:
        return [VoiceInfo("espeak" + (f":{v}" if v else ""), "any", self.sample_rate(v),
                          self.licence) for v in ("",) + espeak_variants()]


class _Flite:
    licence = "BSD-style (CMU flite)"
    names = ("kal", "kal16", "awb", "rms", "slt")

    def check(self, name: str, lang: Language) -> None:
        if shutil.which("flite") is None:
            raise SnhcError("flite voices need the flite program; install it (Debian and "
                            "Ubuntu: apt install flite) or choose an espeak voice")
        if name not in self.names:
            raise SnhcError(f"flite has no voice {name[:40]!r}; it has {', '.join(self.names)}")
        if lang is not None and not lang.own_front_end:
            raise SnhcError(f"the voice flite:{name} speaks US English only, not {lang.name} "
                            f"({lang.code}); choose an espeak voice for it")

    def speak(self, name, reader, tokens, lang, rate_wpm, pitch):
        from . import flite
        _no_pitch_or_prosody("flite", tokens, pitch)
        return flite.speak(tokens, name, rate_wpm, pitch)

    def sample_rate(self, name: str) -> int:
        return 8000 if name == "kal" else 16000

    def listing(self) -> list[VoiceInfo]:
        if shutil.which("flite") is None:
            return []
        return [VoiceInfo(f"flite:{n}", "en-us", self.sample_rate(n), self.licence)
                for n in self.names]


class _Piper:
    licence = "the voice file's own (its MODEL_CARD); the engine piper-tts is GPL-3.0"

    def check(self, name: str, lang: Language) -> None:
        from . import piper_voice
        voice = piper_voice.load(self.path(name))
        if lang is not None and voice.language != lang.code:
            raise SnhcError(f"the voice piper:{Path(name).name} speaks {voice.language}, not "
                            f"{lang.name} ({lang.code}); give --lang {voice.language}")

    def speak(self, name, reader, tokens, lang, rate_wpm, pitch):
        from . import piper_voice
        _no_pitch_or_prosody("Piper", tokens, pitch)
        try:
            return piper_voice.speak(tokens, lang, self.path(name), rate_wpm, pitch)
        except piper_voice.Untimed as said:  # timed as a recording of the tokens is
            from ..recorded.dtw import resample
            from .synth import Speech
            log.warning("the voice %s gives no phoneme times; they are found by alignment",
                        name)
            duration = len(said.audio) / said.rate
            tokens, timeline, _ = reader.time_recording(
                tokens, resample(said.audio, said.rate).astype("int16"), duration, lang,
                rate_wpm, pitch, f"the voice {name}'s speech")
            return tokens, Speech(said.audio, said.rate, timeline)

    def sample_rate(self, name: str) -> int:
        from . import piper_voice
        return piper_voice.load(self.path(name)).sample_rate

    @staticmethod
    def folder() -> Path:
        if os.environ.get(VOICES_ENV):
            return Path(os.environ[VOICES_ENV])
        data = os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share"
        return Path(data) / "snhc-gl" / "voices"

    def path(self, name: str) -> Path:
        """A voice file's path: as given, or the voices folder's NAME.onnx."""
        if not name:
            raise SnhcError("give the Piper voice's file: --voice piper:PATH.onnx")
        given = Path(name).expanduser()
        if given.suffix == ".onnx" or given.parent != Path("."):
            return given
        return self.folder() / f"{name}.onnx"

    def listing(self) -> list[VoiceInfo]:
        from . import piper_voice
        if not piper_voice.available() or not self.folder().is_dir():
            return []
        out = []
        for path in sorted(self.folder().glob("*.onnx")):
            try:
                v = piper_voice.load(path)
            except SnhcError:
                continue
            out.append(VoiceInfo(f"piper:{path.stem}", v.language, v.sample_rate, self.licence))
        return out


def _no_pitch_or_prosody(kind: str, tokens, pitch: int) -> None:
    """One warning where a voice kind is asked for what it cannot do."""
    from ..core.tokens import Prosody
    from .synth import DEFAULT_PITCH
    if pitch != DEFAULT_PITCH or any(isinstance(t, Prosody) and t != Prosody() for t in tokens):
        log.warning("%s voices take no --pitch and no SSML prosody; they are ignored", kind)


KINDS = {"espeak": _Espeak(), "flite": _Flite(), "piper": _Piper()}
