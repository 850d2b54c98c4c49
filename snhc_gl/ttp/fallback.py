"""Interim letter-to-sound fallback for words outside the lexicon.

A deliberately small greedy spelling-to-sound table; the rule-based engine (RB-TTP) of a
later issue replaces it. Every word it spells is marked `source="fallback"`.
"""

from __future__ import annotations

from ..phonetics import TABLE1
from .lexicon import parse_paper
from .types import Sound

# Longest spellings first; values are Table 1 symbols (vowels get their stress later).
_SPELLINGS = {
    "tch": "CH", "sch": "s k", "igh": "AY", "ough": "AO",
    "ch": "CH", "sh": "SH", "th": "TH", "ph": "f", "wh": "w", "ck": "k", "ng": "nx",
    "qu": "k w", "kn": "n", "wr": "r", "gh": "", "ee": "IY", "ea": "IY", "oo": "UW",
    "ou": "AW", "ow": "OW", "oi": "OY", "oy": "OY", "ai": "EY", "ay": "EY", "au": "AO",
    "aw": "AO", "ie": "IY", "ei": "EY", "ey": "IY", "er": "ER", "ir": "ER", "ur": "ER",
    "ar": "AA r", "or": "AO r",
    "a": "AE", "e": "EH", "i": "IH", "o": "AA", "u": "AH", "y": "IY",
    "b": "b", "c": "k", "d": "d", "f": "f", "g": "g", "h": "HH", "j": "JH", "k": "k",
    "l": "l", "m": "m", "n": "n", "p": "p", "q": "k", "r": "r", "s": "s", "t": "t",
    "v": "v", "w": "w", "x": "k s", "z": "z",
}
_LONGEST = max(len(k) for k in _SPELLINGS)
_VOWELS = {p.symbol for p in TABLE1 if p.is_vowel}


def spell(word: str) -> tuple[Sound, ...]:
    """Greedy longest-match spelling to sound; the first vowel is stressed, the rest not."""
    letters = "".join(ch for ch in word.lower() if ch.isalpha())
    if letters.endswith("e") and len(letters) > 2:
        letters = letters[:-1]  # silent final e
    out: list[Sound] = []
    i = 0
    while i < len(letters):
        for n in range(min(_LONGEST, len(letters) - i), 0, -1):
            chunk = letters[i:i + n]
            if chunk in _SPELLINGS:
                if chunk == "y" and i == 0:
                    out.append(Sound("y"))
                else:
                    out.extend(parse_paper(_SPELLINGS[chunk]))
                i += n
                break
        else:
            i += 1  # a letter the table does not know is skipped
    stressed = False
    result = []
    for s in out:
        if s.symbol in _VOWELS:
            s = Sound(s.symbol, 0 if stressed else 1)
            stressed = True
        result.append(s)
    return tuple(result)

