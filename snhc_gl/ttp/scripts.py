"""Text in any script, for the languages espeak-ng's own front end reads (languages.py):
words, pauses and expression tags, before espeak-ng says how the words sound.

A word is a run of letters, marks and digits of the language's scripts (an apostrophe or a
hyphen inside it kept); numbers stay digits, for espeak-ng reads them in its language.
Punctuation of any script becomes a pause (long after a full stop, ?, !, 。, ।, ؟; short
after a comma, ;, :, 、, ،). Letters of other scripts are dropped, counted for one warning.
Scripts written without spaces (Han, kana, Thai, Myanmar) are cut into words of at most
RUN_LETTERS characters; any other word over MAX_WORD_LETTERS is cut in halves. The words
have no sounds yet: speech.espeak_reads.speak_in gives them the phonemes espeak-ng spoke.
"""

from __future__ import annotations

import logging
import unicodedata

from ..core.errors import SnhcError
from ..core.limits import MAX_TEXT_CHARS, MAX_WORD_LETTERS
from ..core.tokens import Pause, Token, Word, tidy
from . import normalise
from .marks import mark_of

LONG_PAUSES = set(".!?…。！？؟।॥።")
SHORT_PAUSES = set(",;:、，；：،؛፣")
INSIDE = set("'’-‐")  # kept inside a word
UNSPACED = ("CJK", "HIRAGANA", "KATAKANA", "THAI", "MYANMAR", "LAO", "KHMER")
RUN_LETTERS = 8

log = logging.getLogger("snhc_gl")


def script_of(ch: str) -> str:
    """The Unicode script of a letter or mark, as the first word of its name (LATIN,
    CYRILLIC, CJK, ...); "" for what has no name."""
    return unicodedata.name(ch, "").split(" ", 1)[0]


def transcribe_in(text: str, scripts: tuple[str, ...], part: bool = False) -> tuple[Token, ...]:
    """Words (no sounds yet), pauses and marks of a text in a language written in
    `scripts`; SnhcError if it has nothing to speak. `part`: as ttp.transcribe's."""
    if len(text) > MAX_TEXT_CHARS:
        raise SnhcError(f"the text has more than {MAX_TEXT_CHARS:,} characters; split it")
    outside = normalise.TAG.sub(" ", text)
    if "[" in outside or "]" in outside:
        raise SnhcError("the text has an unmatched [ or ]; expression tags look like [joy 12]")
    tokens: list[Token] = []
    dropped: list[str] = []
    at = 0
    for m in list(normalise.TAG.finditer(text)) + [None]:
        tokens += _plain(text[at:m.start() if m else len(text)], scripts, dropped)
        if m is not None:
            tokens.append(mark_of(m.group()[1:-1]))
            at = m.end()
    out = tokens if part else tidy(tokens)
    sample = "".join(dict.fromkeys(dropped))[:10]
    if not part and not any(isinstance(t, Word) for t in out):
        raise SnhcError("the text has no words to speak in this language"
                        + (f" (not in its script: {sample})" if dropped else "")
                        + "; give a sentence in its script")
    if dropped:
        log.warning("dropped %d character%s this language's script does not have: %s",
                    len(dropped), "" if len(dropped) == 1 else "s", sample)
    return tuple(out)


def _plain(text: str, scripts: tuple[str, ...], dropped: list[str]) -> list[Token]:
    """The words and pauses of text with no tags."""
    out: list[Token] = []
    word = ""

    def end_word() -> None:
        nonlocal word
        w = word.strip("".join(INSIDE))
        if w:
            out.extend(Word(piece, (), "espeak") for piece in _bounded(w))
        word = ""
    for ch in unicodedata.normalize("NFC", text):
        kind = unicodedata.category(ch)
        if kind[0] in "LM" or kind == "Nd":
            if kind == "Nd" or script_of(ch) in scripts or (kind[0] == "M" and word):
                word += ch
                continue
            dropped.append(ch)
            end_word()
        elif ch in INSIDE and word:
            word += ch
        elif ch in LONG_PAUSES or ch in SHORT_PAUSES:
            end_word()
            out.append(Pause(ch, ch in LONG_PAUSES))
        else:
            end_word()
    end_word()
    return out


def _bounded(word: str) -> list[str]:
    """A word as pieces espeak-ng can take: runs of unspaced scripts in RUN_LETTERS, other
    words over MAX_WORD_LETTERS in halves."""
    if any(script_of(ch) in UNSPACED for ch in word):
        return [word[i:i + RUN_LETTERS] for i in range(0, len(word), RUN_LETTERS)]
    if len(word) <= MAX_WORD_LETTERS:
        return [word]
    half = len(word) // 2
    return _bounded(word[:half]) + _bounded(word[half:])
