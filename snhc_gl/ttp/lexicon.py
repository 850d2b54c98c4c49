"""Pronunciations from the CMU Pronouncing Dictionary, in the paper's Table 1 symbols."""

from __future__ import annotations

import functools
import gzip
import json

from ..core.paths import asset_path
from ..core.phonetics import PHONEMES
from ..core.tokens import Sound

#: CMUdict's ARPAbet -> Table 1. Unstressed AH (AH0) is the schwa AX; NG is `nx`.
ARPABET_TO_PAPER = {
    "AA": "AA", "AE": "AE", "AH": "AH", "AO": "AO", "AW": "AW", "AY": "AY", "EH": "EH",
    "ER": "ER", "EY": "EY", "IH": "IH", "IY": "IY", "OW": "OW", "OY": "OY", "UH": "UH",
    "UW": "UW", "B": "b", "CH": "CH", "D": "d", "DH": "DH", "F": "f", "G": "g", "HH": "HH",
    "JH": "JH", "K": "k", "L": "l", "M": "m", "N": "n", "NG": "nx", "P": "p", "R": "r",
    "S": "s", "SH": "SH", "T": "t", "TH": "TH", "V": "v", "W": "w", "Y": "y", "Z": "z",
    "ZH": "ZH",
}


def sound_from_arpabet(token: str) -> Sound:
    """'AH0' -> Sound('AX', 0); 'EH1' -> Sound('EH', 1); 'NG' -> Sound('nx')."""
    base, digit = token.rstrip("012"), token[len(token.rstrip("012")):]
    stress = int(digit) if digit else None
    if base == "AH" and stress == 0:
        return Sound("AX", 0)
    return Sound(ARPABET_TO_PAPER[base], stress)


def parse_paper(spelling: str) -> tuple[Sound, ...]:
    """'t UH0' -> (Sound('t'), Sound('UH', 0)): Table 1 symbols, vowels with a stress digit."""
    sounds = []
    for tok in spelling.split():
        base = tok.rstrip("012")
        if base not in PHONEMES:
            raise ValueError(f"{tok!r} is not a Table 1 phoneme")
        sounds.append(Sound(base, int(tok[len(base):]) if tok != base else None))
    return tuple(sounds)


@functools.cache
def _cmudict_text() -> bytes:
    """The whole dictionary, one `word PH ON ES` line each (about 3.6 MB, read once)."""
    with gzip.open(asset_path("cmudict/cmudict.dict.gz"), "rb") as fh:
        return b"\n" + fh.read()


@functools.cache
def _cmudict_entry(word: str) -> tuple[Sound, ...] | None:
    # Searching the text is faster than parsing all 135k lines when an utterance needs
    # a few dozen words. Variants (`word(2)`) are skipped: the first entry is the main one.
    text = _cmudict_text()
    key = b"\n" + word.encode("utf-8") + b" "
    at = text.find(key)
    if at < 0:
        return None
    line = text[at + len(key):text.find(b"\n", at + 1)].decode("utf-8")
    phones = line.split("#", 1)[0].split()
    return tuple(sound_from_arpabet(p) for p in phones)


@functools.cache
def exceptions() -> dict[str, dict[str, tuple[Sound, ...]]]:
    """The project's own list on top of CMUdict: weak forms of function words."""
    data = json.loads(asset_path("lexicon_exceptions.json").read_text(encoding="utf-8"))
    return {table: {w: parse_paper(p) for w, p in data[table].items()}
            for table in ("weak", "weak_before_vowel")}


_VOICELESS = {"p", "t", "k", "f", "TH"}
_SIBILANT = {"s", "z", "SH", "ZH", "CH", "JH"}


def lookup(word: str) -> tuple[Sound, ...] | None:
    """CMUdict pronunciation of a word (case-insensitive), or None. A possessive or plural
    of a known word that CMUdict lacks is the word plus /s/, /z/ or /IH z/, as its last
    sound asks."""
    w = word.lower()
    found = _cmudict_entry(w)
    if found or len(w) < 3:
        return found
    for suffix, base_cut in (("'s", 2), ("s'", 2), ("'", 1), ("es", 2), ("s", 1)):
        if w.endswith(suffix):
            base = _cmudict_entry(w[:-base_cut])
            if base and (suffix != "es" or base[-1].symbol in _SIBILANT):
                return base + _plural_ending(base[-1].symbol)
    return None


def _plural_ending(last: str) -> tuple[Sound, ...]:
    if last in _SIBILANT:
        return (Sound("IH", 0), Sound("z"))
    return (Sound("s"),) if last in _VOICELESS else (Sound("z"),)
