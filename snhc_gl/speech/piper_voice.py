"""A Piper neural voice (piper-tts, the `piper` extra): a voice file (`.onnx` with its
`.onnx.json`) speaks the phonemes it is given and says how many samples each took.

It is given exactly the phonemes the face shows, so that the lips follow its own clock: in
US English the words' Table 1 phonemes (RB-TTP's, as espeak-ng is given them) written in
the espeak-ng IPA Piper's voices are trained on (ESPEAK_IPA); in any other language each
word's IPA from Piper's own espeak-ng phonemizer, a base symbol with its modifiers one
phoneme. Stress marks go before the vowel, a space after each word, a pause's punctuation
between phrases. The per-symbol sample counts (`include_alignments`) sum to the audio; a
voice file exported without them raises Untimed with its audio, which the forced aligner
that times recordings then times (voices.py).

Piper's voices draw noise at every synthesis; both noise scales are 0 here, so the same
phonemes give the same samples (a stream's receiver says them again sample for sample).
Rate is the length scale; Piper takes no pitch and no SSML prosody (a warning says so).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import logging
import unicodedata
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..core import ipa
from ..core.errors import SnhcError
from ..core.files import write_bytes
from ..core.limits import SAMPLE_RATES, json_of, number
from ..core.paths import cache_folder
from ..core.performance import Timed, on_grid
from ..core.phonetics import SILENCE, TABLE1_IPA, ipa_symbol, is_vowel
from ..core.tokens import Pause, Sound, Token, Word, with_sounds
from . import languages
from .synth import DEFAULT_RATE_WPM, Speech, punctuation

log = logging.getLogger("snhc_gl")

#: Table 1 symbol -> espeak-ng's en-us IPA (what Piper's English voices were trained on):
#: TABLE1_IPA with espeak-ng's long vowels, and its unstressed forms of ER and IY.
ESPEAK_IPA = {**TABLE1_IPA, "IY": "iː", "UW": "uː", "AA": "ɑː", "AO": "ɔː", "ER": "ɜː"}
UNSTRESSED = {"ER": "ɚ", "IY": "i"}
STRESS_MARK = {1: "ˈ", 2: "ˌ"}


@dataclass(frozen=True)
class Loaded:
    voice: object  # piper.PiperVoice
    language: str  # espeak-ng's code
    sample_rate: int


def available() -> bool:
    return importlib.util.find_spec("piper") is not None


@functools.cache
def load(path: Path) -> Loaded:
    """The voice in a file (once a process); SnhcError saying what is wrong with it."""
    if not available():
        raise SnhcError("Piper voices need the piper extra: pip install 'snhc-gl[piper]'")
    if not path.is_file():
        raise SnhcError(f"the voice file {path} does not exist")
    config = path.with_name(path.name + ".json")
    try:
        settings = json_of(config.read_bytes(), config.name)
        code = settings["espeak"]["voice"]
        rate = settings["audio"]["sample_rate"]
        settings["phoneme_id_map"]["_"]
    except (OSError, SnhcError, KeyError, TypeError):
        raise SnhcError(f"{path} is not a Piper voice: a voice is a .onnx file with its "
                        f".onnx.json beside it ({config.name} is missing or not one)") from None
    rate = number(rate, f"{config.name}: its sample rate", *SAMPLE_RATES, whole=True)
    from piper import PiperVoice
    timed = _with_alignments(path)
    try:
        voice = PiperVoice.load(timed, config, include_alignments=timed == path)
    except Exception as exc:  # onnxruntime's own errors, whatever the file held
        raise SnhcError(f"{path} is not a Piper voice ({type(exc).__name__})") from None
    return Loaded(voice, languages.find(code).code, rate)


def _with_alignments(path: Path) -> Path:
    """The voice file with its per-phoneme sample counts as an output (piper's
    add_alignment_output), patched once and kept in cache_folder("piper") under a name of its
    contents' hash (patching takes about 1.4 s a load, hashing 0.1 s; loading the patched
    file 0.7 s); `path` itself where it cannot be (Piper then patches it in memory)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    cached = cache_folder("piper") / f"{path.stem}-{digest.hexdigest()[:16]}.onnx"
    if cached.is_file():
        return cached
    try:
        import onnx
        from piper.patch_voice_with_alignment import add_alignment_output
        model = onnx.load(str(path))
        add_alignment_output(model)
        cached.parent.mkdir(parents=True, exist_ok=True)
        write_bytes(cached, model.SerializeToString())
        return cached
    except Exception:  # no onnx, no such output, not a model, a cache not writable
        return path


class Untimed(Exception):
    """The voice gave no per-phoneme times: its audio (for the aligner to time)."""

    def __init__(self, audio: np.ndarray, rate: int = 0):
        super().__init__("no alignments")
        self.audio, self.rate = audio, rate


@dataclass
class _Unit:
    """One phoneme (or a pause) and the symbols Piper is given for it."""

    symbol: str
    stress: int | None
    word: int  # -1: a pause
    chars: list[str]


def speak(tokens: tuple[Token, ...], lang: languages.Language, path: Path, rate_wpm: int,
          pitch: int) -> tuple[tuple[Token, ...], Speech]:
    v = load(path)
    units = _units(tokens, lang, v.voice)
    known = v.voice.config.phoneme_id_map
    for u in units:
        u.chars = [c for c in u.chars if c in known]
    from piper import SynthesisConfig
    settings = SynthesisConfig(noise_scale=0.0, noise_w_scale=0.0, normalize_audio=False,
                               length_scale=(v.voice.config.length_scale or 1.0)
                               * DEFAULT_RATE_WPM / rate_wpm)
    pieces, spans = [], []  # each sentence's audio; (unit or None: silence, samples)
    timed = True
    for sentence in _sentences(units):
        try:
            audio, counts = _said(v.voice, sentence, settings, path)
        except Untimed as exc:  # a voice file exported without its alignments
            audio, counts, timed = exc.audio, [], False
        pieces.append(audio)
        spans += counts
    audio = np.concatenate(pieces)
    peak = float(np.abs(audio).max()) or 1.0  # one gain for all: loudness moves the jaw
    samples = np.round(np.clip(audio / peak, -1, 1) * 32767).astype(np.int16)
    rate = v.sample_rate
    if not timed:
        raise Untimed(samples, rate)
    timeline: list[Timed] = []
    words = [t for t in tokens if isinstance(t, Word)]
    sounds: list[list[Sound]] = [[] for _ in words]
    at = 0
    for u, n in spans:
        start, at = at / rate, at + n
        if u is None or u.word < 0:
            timeline.append(Timed(SILENCE, start, at / rate))
        elif n:
            timeline.append(Timed(u.symbol, start, at / rate, words[u.word].text, u.stress,
                                  u.word))
            sounds[u.word].append(Sound(u.symbol, u.stress))
    duration = len(samples) / rate
    merged: list[Timed] = []
    for seg in timeline:
        if seg.end <= seg.start:
            continue
        if merged and seg.symbol == SILENCE and merged[-1].symbol == SILENCE:
            merged[-1] = replace(merged[-1], end=seg.end)
        else:
            merged.append(seg)
    return with_sounds(tokens, sounds), Speech(samples, rate,
                                               on_grid(tuple(merged), duration))


def _sentences(units: list[_Unit]) -> list[list[_Unit]]:
    """The units cut after each sentence's end: Piper speaks a sentence at a time (its
    memory grows with the length of what it is given)."""
    out: list[list[_Unit]] = [[]]
    for u in units:
        out[-1].append(u)
        if u.word < 0 and u.chars and u.chars[0] in ".?!":
            out.append([])
    return [s for s in out if s]


def _said(voice, units: list[_Unit], settings, path: Path):
    """A sentence's audio (float) and the samples of its lead, each unit and its tail."""
    chars = [c for u in units for c in u.chars]
    ids = voice.phonemes_to_ids(chars)
    said = voice.phoneme_ids_to_audio(ids, settings, include_alignments=True)
    audio, per_id = said if isinstance(said, tuple) else (said, None)
    if per_id is None or len(per_id) != 2 * len(chars) + 3:  # BOS, pad, each and a pad, EOS
        raise Untimed(audio)
    counts = [int(per_id[2 + 2 * k] + per_id[3 + 2 * k]) for k in range(len(chars))]
    spans, k = [(None, int(per_id[0] + per_id[1]))], 0
    for u in units:
        spans.append((u, sum(counts[k:k + len(u.chars)])))
        k += len(u.chars)
    return audio, spans + [(None, int(per_id[-1]))]


def _units(tokens: tuple[Token, ...], lang: languages.Language, voice) -> list[_Unit]:
    units: list[_Unit] = []
    w = 0
    for tok in tokens:
        if isinstance(tok, Word):
            units += _english(tok, w) if lang.own_front_end else _phonemized(tok, w, voice)
            units[-1].chars.append(" ")
            w += 1
        elif isinstance(tok, Pause) and units:
            units.append(_Unit(SILENCE, None, -1, [punctuation(tok), " "]))
    if units and units[-1].word >= 0:
        units.append(_Unit(SILENCE, None, -1, ["."]))
    return units


def _english(word: Word, w: int) -> list[_Unit]:
    out = []
    for s in word.sounds:
        spelled = UNSTRESSED.get(s.symbol, ESPEAK_IPA[s.symbol]) if s.stress == 0 else \
            ESPEAK_IPA[s.symbol]
        out.append(_Unit(s.symbol, s.stress, w, [STRESS_MARK.get(s.stress, "")] + list(spelled)
                         if s.stress in STRESS_MARK else list(spelled)))
    return out


def _phonemized(word: Word, w: int, voice) -> list[_Unit]:
    """A word's phonemes from Piper's espeak-ng: a base symbol and its modifiers one unit,
    a stress mark going with the next."""
    chars = [c for sentence in voice.phonemize(word.text) for c in sentence]
    out: list[_Unit] = []
    mark = None
    for c in chars:
        if c in ipa.STRESS:
            mark = c
        elif c.isspace() or unicodedata.category(c)[0] == "P":
            continue
        elif not ipa.base(c):  # a modifier (length, a tone, a diacritic): its phoneme's
            if out:
                out[-1].chars.append(c)
        else:
            out.append(_Unit("", ipa.STRESS.get(mark), w, ([mark] if mark else []) + [c]))
            mark = None
    for u in out:
        spelled = "".join(c for c in u.chars if c not in ipa.STRESS)
        u.symbol = ipa_symbol(spelled)
        u.stress = (u.stress or 0) if is_vowel(u.symbol) else None
    return out
