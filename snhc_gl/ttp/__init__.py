"""Text to phonemes: the paper's rule-based text-to-phoneme engine (RB-TTP).

    from snhc_gl.ttp import transcribe
    tokens = transcribe("Welcome to here.")   # Words with their Table 1 sounds, and Pauses

`transcribe(text)` normalises the text (`normalise.py`: numbers, abbreviations, acronyms,
addresses, punctuation as pauses, inline expression tags), then pronounces each word: a
function word inside a phrase takes its weak form, a word in the lexicon (CMUdict, with
possessives and plurals of known words) its dictionary pronunciation, and every other word
goes through the letter-to-sound rules (`rules.py`). With `use_lexicon=False` the rules
alone pronounce every word. `scripts.py` splits a text in any script into words and
pauses for the other-language front ends.

May import: core.
"""

from __future__ import annotations

import dataclasses
import logging
import re

from ..core.errors import SnhcError
from ..core.limits import MAX_TEXT_CHARS, MAX_WORD_LETTERS, MAX_WORD_PHONEMES
from ..core.tokens import Language, Mark, Pause, Prosody, Sound, Token, Word, tidy
from . import lexicon, normalise, rules, semiotic
from .marks import mark_of

__all__ = ["Language", "Mark", "Pause", "Prosody", "Sound", "Token", "Word", "said_as",
           "spelled", "transcribe", "words_of"]

log = logging.getLogger("snhc_gl")


def transcribe(text: str, use_lexicon: bool = True, part: bool = False) -> tuple[Token, ...]:
    """Words, pauses and expression marks of a text; SnhcError if nothing can be spoken.
    With `part` (a piece of an SSML text, ssml.py), the tokens as they are: it may have no
    words, and its pauses are kept for the whole text's tidying."""
    if len(text) > MAX_TEXT_CHARS:
        raise SnhcError(f"the text has more than {MAX_TEXT_CHARS:,} characters; split it")
    known = (lambda w: lexicon.lookup(w) is not None) if use_lexicon else (lambda w: False)
    if "[" in _outside_tags(text) or "]" in _outside_tags(text):
        raise SnhcError("the text has an unmatched [ or ]; expression tags look like [joy 12]")
    norm = normalise.normalise(text, known)
    if norm.dropped:
        sample = "".join(dict.fromkeys(norm.dropped))[:10]
        log.warning("dropped %d character%s that cannot be spoken: %s", len(norm.dropped),
                    "" if len(norm.dropped) == 1 else "s", sample)
    pieces = norm.pieces
    split: list[str] = []
    tokens: list[Token] = []
    for i, piece in enumerate(pieces):
        if piece.kind == "tag":
            tokens.append(mark_of(piece.text))
        elif piece.kind == "pause":
            tokens.append(Pause(piece.text, piece.long))
        else:
            nxt = next((p for p in pieces[i + 1:] if p.kind != "tag"), None)
            words = _bounded_words(piece, nxt, use_lexicon)
            if len(words) > 1:
                split.append(piece.text)
            tokens += words
    if split:
        log.warning("read %d word%s longer than %d letters or %d phonemes in parts: %s",
                    len(split), "" if len(split) == 1 else "s", MAX_WORD_LETTERS,
                    MAX_WORD_PHONEMES, split[0][:24] + ("..." if len(split[0]) > 24 else ""))
    tokens = [t for t in tokens if not isinstance(t, Word) or t.sounds]
    if part:
        return tuple(tokens)
    if not any(isinstance(t, Word) for t in tokens):
        raise SnhcError("the text has no words to speak; give a sentence with letters in it")
    return tidy(tokens)


def said_as(text: str, interpret_as: str, fmt: str = "") -> tuple[Token, ...]:
    """A text read as one semiotic class (SSML say-as; semiotic.SAY_AS), a date's fields in
    `fmt`'s order (mdy, dmy, ymd); one warning and plain reading where it is not one."""
    t = " ".join(text.split())
    if interpret_as == "date" and fmt[:3] in ("dmy", "ymd", "ydm", "myd") and re.fullmatch(
            r"\d{1,4}[/.-]\d{1,4}[/.-]\d{1,4}", t):
        fields = dict(zip(fmt[:3], re.split(r"[/.-]", t)))
        t = f"{fields['m']}/{fields['d']}/{fields['y']}"
    if interpret_as == "address":
        return transcribe(t, part=True)
    try:
        words = semiotic.SAY_AS[interpret_as](normalise.fold(t)[0])
    except (ValueError, TypeError, KeyError, IndexError, AttributeError, StopIteration):
        log.warning("say-as %s: %r is not one; it is read as plain text", interpret_as,
                    t[:40])
        return transcribe(t, part=True)
    return transcribe(" ".join(words).replace(" ,", ","), part=True)


def spelled(text: str) -> tuple[Token, ...]:
    """The letters of a text said by their names and its digits one by one (SSML say-as
    characters or digits)."""
    pieces: list[normalise.Piece] = []
    for ch in normalise.fold(text)[0]:
        if ch.isalpha():
            pieces += normalise.spell(ch, text)
        elif ch.isdigit():
            pieces += normalise.digit_words(ch, text)
    return tuple(w for p in pieces for w in _bounded_words(p, None, True))


def words_of(tokens: tuple[Token, ...]) -> tuple[Word, ...]:
    return tuple(t for t in tokens if isinstance(t, Word))


def _outside_tags(text: str) -> str:
    return normalise.TAG.sub(" ", text)


def _bounded_words(piece: normalise.Piece, following: normalise.Piece | None,
                   use_lexicon: bool) -> list[Word]:
    """The word, or, when it is over MAX_WORD_LETTERS letters or MAX_WORD_PHONEMES phonemes
    (more than libespeak-ng can take), its halves, each bounded the same way."""
    text = piece.text
    if len(text) <= MAX_WORD_LETTERS:
        word = _word(piece, following, use_lexicon)
        if len(word.sounds) <= MAX_WORD_PHONEMES or len(text) < 2:
            return [word]
    half = len(text) // 2
    first = dataclasses.replace(piece, text=text[:half])
    second = dataclasses.replace(piece, text=text[half:])
    return (_bounded_words(first, second, use_lexicon)
            + _bounded_words(second, following, use_lexicon))


def _word(piece: normalise.Piece, following: normalise.Piece | None, use_lexicon: bool) -> Word:
    text, origin = piece.text, piece.origin
    if piece.spelled:
        return Word(text, lexicon.parse_paper(normalise.LETTER_NAMES[text]), "normaliser", origin)
    source = "normaliser" if piece.normalised else None
    if use_lexicon:
        key = text.lower()
        weak = lexicon.exceptions()
        in_phrase = following is not None and following.kind == "word"
        if in_phrase and key in weak["weak"]:
            before_vowel = key in weak["weak_before_vowel"] and _starts_with_vowel(following)
            table = "weak_before_vowel" if before_vowel else "weak"
            return Word(text, weak[table][key], source or "weak form", origin)
        sounds = lexicon.lookup(key)
        if sounds:
            return Word(text, sounds, source or "lexicon", origin)
    return Word(text, rules.letters_to_sounds(text), source or "rules", origin)


def _starts_with_vowel(piece: normalise.Piece) -> bool:
    sounds = lexicon.lookup(piece.text) or rules.letters_to_sounds(piece.text)
    return bool(sounds) and sounds[0].stress is not None
