"""IPA phonemes, as espeak-ng speaks them in every language, and their visemes
(assets/ipa_visemes.tsv: one row per IPA symbol, by its articulation).

A phoneme is looked up by its base: stress marks, length, tone letters and digits, and
diacritics (combining marks, modifier letters: aspiration, palatalisation, nasalisation,
...) removed. A base not in the table whole is read symbol by symbol: vowels in a row are a
diphthong (each its own part), consonants in a row an affricate or a double articulation,
shown by the last (its release: t͡s as s, t͡ʃ as ʃ); an h after a consonant is aspiration
(espeak-ng writes Mandarin's pʰ as ph).
"""

from __future__ import annotations

import functools
import unicodedata

from .paths import asset_path

STRESS = {"ˈ": 1, "ˌ": 2}
_LETTERS = ("Ll", "Lo", "Lu")  # Unicode categories of letters (not Lm: ʰ ʲ ː)


@functools.cache
def table() -> dict[str, tuple[int, bool]]:
    """IPA symbol -> (viseme, is a vowel)."""
    out = {}
    for line in asset_path("ipa_visemes.tsv").read_text(encoding="utf-8").splitlines()[1:]:
        if line.startswith("#") or line.startswith("symbol\t"):
            continue
        symbol, viseme, kind, _ = line.split("\t", 3)
        out[symbol] = (int(viseme), kind == "vowel")
    return out


def base(phoneme: str) -> str:
    """The phoneme without stress, length, tone or diacritics: its letters (a precomposed
    letter not in the table, ã say, as its decomposed base)."""
    out = []
    for ch in phoneme:
        for c in (ch if ch in table() else unicodedata.normalize("NFD", ch)):
            if c in table() or unicodedata.category(c) in _LETTERS:
                out.append(c)
    return "".join(out)


def parts(phoneme: str) -> list[str]:
    """The base symbols the phoneme is shown as, in order: one, or a diphthong's vowels
    (a consonant run kept as its last symbol). A symbol not in the table is dropped
    (`unmapped` names them)."""
    b = base(phoneme)
    if b in table():
        return [b]
    out: list[str] = []
    for k, ch in enumerate(b):
        if ch not in table() or (ch == "h" and k and not table().get(b[k - 1], (0, 1))[1]):
            continue  # an h after a consonant is espeak-ng's ASCII aspiration (ph, tɕh)
        if out and not table()[ch][1] and not table()[out[-1]][1]:
            out[-1] = ch  # consonant after consonant: the release shows
        else:
            out.append(ch)
    return out


def unmapped(phoneme: str) -> str:
    """What of the phoneme's base has no row in the table ("" when it all does)."""
    return "".join(ch for ch in base(phoneme) if ch not in table())


def viseme(symbol: str) -> int:
    """The viseme of one base symbol (a part)."""
    return table()[symbol][0]


def is_vowel(phoneme: str) -> bool:
    return any(table()[p][1] for p in parts(phoneme))
