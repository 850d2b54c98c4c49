"""What a front end may offer its user, and the phonemes of a text: the languages, the
voices, the expressions, the head's and the eyes' styles, the renderers and the bundled
characters, each from its one registry below the engine.

    for lang in language_table(): print(lang.code, lang.name)   # the default first
    rows = phoneme_rows("Hello world.", "en-us")                # what `phonemes` prints
"""

from __future__ import annotations

from ..core import expression
from ..core.expression_library import Library, using
from ..core.gestures import GAZE_STYLES, HEAD_STYLES
from ..core.phonetics import ipa_of, shown, split_diphthong, viseme_of
from ..face.character import PREFIX as CHARACTER_PREFIX, bundled as characters
from ..outputs.sinks import mark_entry
from ..render.framing import PRESETS as PLACES
from ..render.registry import RENDERERS
from ..speech import languages, voices
from ..speech.front_ends import front_end
from ..speech.languages import DEFAULT as DEFAULT_LANGUAGE, Language, find as find_language
from ..speech.synth import DEFAULT_PITCH, DEFAULT_RATE_WPM
from .. import ttp
from .performances import Recording, prepare
from .request import Voice

__all__ = ["CHARACTER_PREFIX", "DEFAULT_LANGUAGE", "DEFAULT_PITCH", "DEFAULT_RATE_WPM",
           "GAZE_STYLES", "HEAD_STYLES", "Language", "PLACES", "RENDERERS", "aligned_words",
           "characters", "check_voice", "expression_names", "find_language", "language_table",
           "phoneme_rows", "voice_listing", "voice_sample"]


def language_table() -> list[Language]:
    """Every language, the default first, then by code."""
    return sorted(languages.languages().values(),
                  key=lambda la: (la.code != DEFAULT_LANGUAGE, la.code))


def voice_listing():
    """Every voice this machine has (name, languages, sample rate, licence)."""
    return voices.listing()


#: What a voice's sample says, by language (others: the English one).
SAMPLE_TEXTS = {
    "en": "Good evening. Here is the news, read to you in this voice.",
    "fr": "Bonsoir. Voici les informations, lues avec cette voix.",
    "de": "Guten Abend. Hier sind die Nachrichten, gelesen mit dieser Stimme.",
    "es": "Buenas noches. Estas son las noticias, leídas con esta voz.",
    "it": "Buonasera. Ecco le notizie, lette con questa voce.",
    "pt": "Boa noite. Aqui estão as notícias, lidas com esta voz.",
    "nl": "Goedenavond. Hier is het nieuws, voorgelezen met deze stem.",
}


def voice_sample(name: str, code: str | None = None) -> tuple[bytes, str]:
    """A short WAV of the voice `name` (its own rate) reading a sample sentence in its
    language (one that speaks any: `code`'s, else US English), and the sentence."""
    import io
    from ..outputs.video import write_wav_to
    name = name or "espeak"
    check_voice(name)
    info = next((v for v in voices.listing() if v.name == name), None)
    if info is not None and info.languages != "any":
        code = info.languages.split()[0]
    lang = find_language(code or DEFAULT_LANGUAGE)
    text = SAMPLE_TEXTS.get(lang.code.split("-")[0], SAMPLE_TEXTS["en"])
    perf = prepare(text, voice=Voice(language=lang.code, name=name))
    out = io.BytesIO()
    write_wav_to(out, perf.audio, perf.sample_rate)
    return out.getvalue(), text


def check_voice(name: str) -> None:
    """SnhcError (one line) unless `name` is a voice this machine has."""
    voices.check(name)


def expression_names(library: Library | None = None) -> tuple[str, ...]:
    """The expressions by number (neutral first) in `library` (None: the built-in one)."""
    with using(library):
        return expression.names()


def phoneme_rows(text: str, code: str, lexicon: bool = True) -> list[dict]:
    """What a text is read as: a row per word (its phonemes, IPA, stress, visemes, where
    its pronunciation came from), pause, mark or prosody change."""
    lang = find_language(code)
    rows = []
    for tok in front_end(lang).sounded(text, lang, lexicon=lexicon):
        if isinstance(tok, ttp.Pause):
            rows.append({"pause": tok.mark} | ({} if tok.seconds is None else
                                               {"seconds": tok.seconds}))
        elif isinstance(tok, ttp.Mark):
            rows.append({"mark": tok.name} | ({"expression": tok.expression.name,
                                                "intensity": tok.expression.intensity}
                                               if tok.expression else
                        {k: v for k, v in (("head", tok.head), ("gaze", tok.gaze)) if v}))
        elif isinstance(tok, ttp.Prosody):
            rows.append(mark_entry(tok))
        else:
            visemes = [viseme_of(part) for s in tok.sounds
                       for part, _, _ in split_diphthong(s.symbol, 0.0, 1.0)]
            rows.append({"word": tok.text, "source": tok.source,
                         "phonemes": [shown(s.symbol) for s in tok.sounds],
                         "ipa": [ipa_of(s.symbol) for s in tok.sounds],
                         "stress": [s.stress for s in tok.sounds], "visemes": visemes}
                        | ({"from": tok.origin} if tok.origin else {}))
    return rows


def aligned_words(recording: Recording, code: str) -> dict:
    """A recording's words and phonemes with their times: {"timing", "audio_seconds",
    "words": [{"word", "start", "end", "phonemes": [{"symbol", "start", "end", "stress"}]}]}."""
    perf = prepare(recording, voice=Voice(language=code))
    words: dict[int, dict] = {}
    for p in perf.timeline:
        if p.word_index < 0:
            continue
        w = words.setdefault(p.word_index, {"word": p.word, "start": p.start, "phonemes": []})
        w["end"] = p.end
        w["phonemes"].append({"symbol": shown(p.symbol), "start": p.start, "end": p.end,
                              "stress": p.stress})
    return {"timing": perf.timing, "audio_seconds": perf.duration, "words": list(words.values())}
