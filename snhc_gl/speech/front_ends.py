"""The front ends, one per kind of language, behind one interface: a text's words, their
sounds and speech, and a recording's phonemes timed. `front_end(language)` is the one place
where the kind is decided; prepare, the CLI's checks and `phonemes` all ask it.

* US English: snhc-gl's own front end (ttp: RB-TTP's Table 1 phonemes), espeak-ng speaking
  those phonemes (synth.py), a recording force-aligned by pocketsphinx (recognise.py,
  alignment.py) or its phones recognised when there is no transcript.
* Every other language: espeak-ng's own front end (ttp/scripts.py splits the text, espeak-ng
  speaks it and times its IPA phonemes, espeak_reads.py), a recording timed by warping that
  rendering onto it (dtw.py); a transcript is needed.
"""

from __future__ import annotations

import logging
from typing import Protocol

import numpy as np

from .. import ttp
from ..core.performance import Timed
from ..core.errors import SnhcError
from ..core.tokens import Language, tidy
from ..ttp import scripts, ssml
from . import espeak_reads, language_guess, languages, synth, voices

log = logging.getLogger("snhc_gl")

Tokens = tuple[ttp.Token, ...]


class FrontEnd(Protocol):
    recognises: bool  # whether a recording's phones can be found with no transcript

    def transcribe(self, text: str, lang: languages.Language) -> Tokens:
        """The words, pauses, marks and prosody of a text or an SSML text; SnhcError if it
        has no words to speak."""

    def speak(self, tokens: Tokens, lang: languages.Language, rate_wpm: int,
              pitch: int, voice: str = "") -> tuple[Tokens, synth.Speech]:
        """The tokens with their sounds, and their speech in the voice (voices.py)."""

    def sounded(self, text: str, lang: languages.Language, lexicon: bool = True) -> Tokens:
        """The tokens of a text with the sounds they are spoken with (`phonemes`)."""

    def time_recording(self, transcript: Tokens | None, audio16k: np.ndarray, duration: float,
                       lang: languages.Language, rate_wpm: int, pitch: int, where: str
                       ) -> tuple[Tokens, tuple[Timed, ...], str]:
        """(tokens, timeline, timing) of a recording (`audio16k`: mono 16 kHz) of the
        transcribed transcript, or of what is heard where there is none; `where` names
        the recording."""


class _Reader:
    """What every front end shares: an SSML text (ttp/ssml.py) read piece by piece, each
    piece's text by the front end of the language it is in (`_plain`, `_spelled`); where
    the language changes, a Language token."""

    def transcribe(self, text, lang):
        if not ssml.is_ssml(text):
            language_guess.warn_if_other(text, lang)
            return self._plain(text, lang, False)
        tokens: list[ttp.Token] = []
        current = lang
        for piece in ssml.read(text).pieces:
            if isinstance(piece, ssml.Switch):
                now = lang if piece.code is None else _language(piece.code, current)
                if now.code != current.code:
                    tokens.append(Language(now.code))
                    current = now
            elif isinstance(piece, str):
                tokens += front_end(current)._plain(piece, current, True)
            elif isinstance(piece, ssml.Spelled):
                tokens += front_end(current)._spelled(piece.text, current)
            elif isinstance(piece, ssml.SayAs):
                tokens += front_end(current)._said_as(piece, current)
            else:
                tokens.append(piece)
        if not any(isinstance(t, ttp.Word) for t in tokens):
            raise SnhcError("the SSML has no words to speak; give a sentence inside <speak>")
        return tidy(tokens)

    def in_one_language(self, text, lang):
        """transcribe's tokens, which must stay in `lang` (`phonemes`)."""
        tokens = self.transcribe(text, lang)
        if any(isinstance(t, Language) for t in tokens):
            raise SnhcError("phonemes reads a text in one language; give its language with "
                            "--lang (an SSML xml:lang cannot switch it)")
        return tokens

    def speak(self, tokens, lang, rate_wpm, pitch, voice=""):
        tokens, speech = voices.speak(voice, self, tokens, lang, rate_wpm, pitch)
        return tokens, synth.timed_pauses(speech, tokens)


def _language(code: str, current: languages.Language) -> languages.Language:
    """The language an SSML xml:lang names: the one in force where it names its language
    without a region (`en` in US English), else languages.find's."""
    if "-" not in code and code.lower() == current.code.split("-")[0]:
        return current
    try:
        return languages.find(code)
    except SnhcError as exc:
        raise SnhcError(f'the SSML\'s xml:lang="{code[:40]}": {exc}') from None


class OwnEnglish(_Reader):
    recognises = True

    def _plain(self, text, lang, part):
        return ttp.transcribe(text, part=part)

    def _spelled(self, text, lang):
        return ttp.spelled(text)

    def _said_as(self, piece, lang):
        return ttp.said_as(piece.text, piece.interpret_as, piece.format)

    def speak_espeak(self, tokens, lang, rate_wpm, pitch, variant):
        return tokens, synth.synthesize(tokens, rate_wpm, pitch, variant)

    def sounded(self, text, lang, lexicon=True):
        return self.in_one_language(text, lang) if ssml.is_ssml(text) else \
            ttp.transcribe(text, use_lexicon=lexicon)

    def time_recording(self, transcript, audio16k, duration, lang, rate_wpm, pitch, where):
        from ..recorded import alignment, recognise
        tokens = transcript
        heard = recognise.Heard(audio16k)
        if tokens is not None:
            try:
                phones = alignment.aligned_phones(list(ttp.words_of(tokens)), heard)
                return tokens, recognise.timeline(phones, duration), "alignment"
            except recognise.AlignmentFailed:
                log.warning("the transcript could not be aligned to %s; its phonemes were "
                            "recognised from the audio alone instead", where)
        words, phones = recognise.recognised_words(heard)
        return tuple(words), recognise.timeline(phones, duration), "recognition"


class Espeak(_Reader):
    recognises = False

    def _plain(self, text, lang, part):
        return scripts.transcribe_in(text, lang.scripts, part=part)

    def _spelled(self, text, lang):
        return scripts.transcribe_in(" ".join(text), lang.scripts, part=True)

    def _said_as(self, piece, lang):  # espeak-ng reads it as it reads text
        return self._plain(piece.text, lang, True)

    def speak_espeak(self, tokens, lang, rate_wpm, pitch, variant):
        return espeak_reads.speak_in(tokens, lang, rate_wpm, pitch, variant)

    def sounded(self, text, lang, lexicon=True):
        return self.speak(self.in_one_language(text, lang), lang, synth.DEFAULT_RATE_WPM,
                          synth.DEFAULT_PITCH)[0]

    def time_recording(self, transcript, audio16k, duration, lang, rate_wpm, pitch, where):
        from ..recorded import dtw, recognise
        tokens, spoken = self.speak(transcript, lang, rate_wpm, pitch)
        timeline = recognise.timeline(dtw.align(spoken.phonemes, spoken.samples,
                                                spoken.sample_rate, audio16k), duration)
        return tokens, timeline, "alignment"


OWN, ESPEAK = OwnEnglish(), Espeak()


def front_end(lang: languages.Language) -> FrontEnd:
    """The front end that reads `lang`: snhc-gl's own for US English, espeak-ng's else."""
    return OWN if lang.own_front_end else ESPEAK
