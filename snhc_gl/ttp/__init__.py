"""Text to phonemes: the front end of the paper's RB-TTP stage.

`transcribe(text)` returns words (each a tuple of Table 1 sounds with lexical stress) and
pauses from punctuation. Words come from CMUdict, function words take their weak forms
inside a phrase, and words outside the lexicon fall back to `fallback.spell`.
"""

from __future__ import annotations

import re

from .. import expression
from ..errors import SnhcError
from . import fallback, lexicon
from .types import Mark, Pause, Sound, Token, Word

__all__ = ["Mark", "Pause", "Sound", "Token", "Word", "transcribe", "words_of"]

_DIGITS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine")
# An expression tag, a word (letters, inner apostrophes), a run of digits, or a punctuation
# mark that pauses.
_TOKEN = re.compile(r"\[[^\[\]]*\]|[A-Za-z]+(?:'[A-Za-z]+)*|\d+|[.!?;:,]")
_LONG_PAUSE = ".!?"


def _tokens(text: str) -> list[str]:
    out: list[str] = []
    if "[" in _TOKEN.sub(" ", text) or "]" in _TOKEN.sub(" ", text):
        raise SnhcError("the text has an unmatched [ or ]; expression tags look like [joy 12]")
    for tok in _TOKEN.findall(text):
        if tok.isdigit():
            out.extend(_DIGITS[int(d)] for d in tok)  # interim: digit by digit
        else:
            out.append(tok)
    return out


def transcribe(text: str) -> tuple[Token, ...]:
    """Words and pauses of a text; raises SnhcError when nothing in it can be spoken."""
    raw = _tokens(text)
    tokens: list[Token] = []
    for i, tok in enumerate(raw):
        if tok.startswith("["):
            tokens.append(Mark(expression.parse(tok[1:-1])))
            continue
        if not tok[0].isalnum():
            if tokens and isinstance(tokens[-1], Word):  # no pause at the start, none doubled
                tokens.append(Pause(tok, tok in _LONG_PAUSE))
            continue
        nxt = next((r for r in raw[i + 1:] if not r.startswith("[")), None)
        tokens.append(_word(tok, nxt))
    while tokens and isinstance(tokens[-1], Pause):
        tokens.pop()
    if not any(isinstance(t, Word) for t in tokens):
        raise SnhcError("the text has no words to speak; give a sentence with letters in it")
    return tuple(tokens)


def words_of(tokens: tuple[Token, ...]) -> tuple[Word, ...]:
    return tuple(t for t in tokens if isinstance(t, Word))


def _word(tok: str, following: str | None) -> Word:
    key = tok.lower()
    weak = lexicon.exceptions()
    in_phrase = following is not None and following[0].isalnum()
    if in_phrase and key in weak["weak"]:
        before_vowel = key in weak["weak_before_vowel"] and _starts_with_vowel(following)
        table = "weak_before_vowel" if before_vowel else "weak"
        return Word(tok, weak[table][key], "weak form")
    sounds = lexicon.lookup(key)
    if sounds:
        return Word(tok, sounds, "lexicon")
    return Word(tok, fallback.spell(tok), "fallback")


def _starts_with_vowel(word: str) -> bool:
    sounds = lexicon.lookup(word) or fallback.spell(word)
    return bool(sounds) and sounds[0].stress is not None
