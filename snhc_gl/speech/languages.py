"""The languages snhc-gl speaks: every voice espeak-ng ships (one per language or variety),
named by its language code. US English (`en-us`, the default) goes through the project's
own front end (ttp/: RB-TTP, lexicon, normaliser); every other language through espeak-ng's
own front end for it (speech.espeak_reads).

Each language also has the scripts its text is written in (`SCRIPTS`: Unicode script names
as the first word of a letter's Unicode name); letters of other scripts are dropped with
a warning (ttp/scripts.py). Digits and punctuation belong to every language.
"""

from __future__ import annotations

import difflib
import functools
from dataclasses import dataclass

from ..core.errors import SnhcError
from . import espeak

DEFAULT = "en-us"

#: Scripts of the languages not written in Latin letters (the rest: LATIN). Names are the
#: first word of Unicode's character names (CJK: the Han ideographs).
SCRIPTS: dict[str, tuple[str, ...]] = {
    "am": ("ETHIOPIC",), "ti": ("ETHIOPIC",),
    "ar": ("ARABIC",), "fa": ("ARABIC",), "ur": ("ARABIC",), "sd": ("ARABIC",),
    "ug": ("ARABIC",),
    "he": ("HEBREW",),
    "as": ("BENGALI",), "bn": ("BENGALI",), "bpy": ("BENGALI",),
    "hi": ("DEVANAGARI",), "mr": ("DEVANAGARI",), "ne": ("DEVANAGARI",),
    "kok": ("DEVANAGARI",),
    "gu": ("GUJARATI",), "pa": ("GURMUKHI",), "or": ("ORIYA",), "si": ("SINHALA",),
    "ta": ("TAMIL",), "te": ("TELUGU",), "kn": ("KANNADA",), "ml": ("MALAYALAM",),
    "ba": ("CYRILLIC",), "be": ("CYRILLIC",), "bg": ("CYRILLIC",), "cv": ("CYRILLIC",),
    "kk": ("CYRILLIC",), "ky": ("CYRILLIC",), "mk": ("CYRILLIC",), "nog": ("CYRILLIC",),
    "ru": ("CYRILLIC",), "ru-cl": ("CYRILLIC",), "ru-lv": ("CYRILLIC",),
    "sr": ("CYRILLIC", "LATIN"), "tt": ("CYRILLIC",), "uk": ("CYRILLIC",),
    "el": ("GREEK",), "grc": ("GREEK",),
    "hy": ("ARMENIAN",), "hyw": ("ARMENIAN",), "ka": ("GEORGIAN",),
    "cmn": ("CJK", "LATIN"), "cmn-latn-pinyin": ("CJK", "LATIN"), "hak": ("CJK",),
    "yue": ("CJK", "LATIN"), "ja": ("HIRAGANA", "KATAKANA", "CJK"), "ko": ("HANGUL",),
    "my": ("MYANMAR",), "shn": ("MYANMAR",), "th": ("THAI",),
    "chr-us-qaaa-x-west": ("CHEROKEE",), "en-shaw": ("SHAVIAN",),
}


@dataclass(frozen=True)
class Language:
    code: str  # espeak-ng's language code, lower case (`de`, `pt-br`, `cmn`)
    name: str  # espeak-ng's name for the voice (`German`, `Portuguese (Brazil)`)
    voice: str  # the espeak-ng voice that speaks it (its identifier)
    scripts: tuple[str, ...]

    @property
    def own_front_end(self) -> bool:
        """Whether snhc-gl's own front end reads it (US English), not espeak-ng's."""
        return self.code == DEFAULT


@functools.cache
def languages() -> dict[str, Language]:
    """Every language, by code (a code two voices share goes to the first listed), that
    espeak-ng has the data for: a few voices ship without their dictionary (Faroese,
    Karakalpak), and speaking them would crash the library."""
    out: dict[str, Language] = {}
    for name, codes, identifier in espeak.voices():
        if not codes or not espeak.has_dictionary(identifier, codes[0]):
            continue
        code = codes[0].lower()
        out.setdefault(code, Language(code, name, identifier,
                                      SCRIPTS.get(code, ("LATIN",))))
    return out


@functools.cache
def _aliases() -> dict[str, str]:
    """Other names for a language: the voice's file name (`fr` for French (France)), then
    its voice's further codes (`zh`: Mandarin), first come first served."""
    table = languages()
    out: dict[str, str] = {}
    for lang in table.values():
        out.setdefault(lang.voice.rsplit("/", 1)[-1].lower(), lang.code)
    for _, codes, _ in espeak.voices():
        if codes and codes[0].lower() in table:
            for code in codes[1:]:
                out.setdefault(code.lower(), codes[0].lower())
    return {k: v for k, v in out.items() if k not in table}


#: The default, known without asking espeak-ng for its voices.
US_ENGLISH = Language(DEFAULT, "English (America)", "gmw/en-US", ("LATIN",))


def find(code: str) -> Language:
    """The language of a code (espeak-ng's; case does not matter, `_` may be `-`); an
    unknown code is an SnhcError naming the nearest ones."""
    key = code.strip().lower().replace("_", "-")
    if key == DEFAULT:
        return US_ENGLISH
    table = languages()
    if key in table:
        return table[key]
    if key in _aliases():
        return table[_aliases()[key]]
    names = {lang.name.lower(): lang.code for lang in table.values()}
    if key in names:  # its name, as `snhc-gl languages` prints it
        return table[names[key]]
    key = key[:40]
    by_name = [c for n, c in sorted(names.items()) if key in n.replace("(", "").split()]
    near = by_name[:4] or [names.get(n, n) for n in difflib.get_close_matches(
        key, list(table) + list(_aliases()) + list(names), n=4, cutoff=0.5)]
    hint = f"; the nearest: {', '.join(dict.fromkeys(near))}" if near else ""
    raise SnhcError(f"no language {code[:40]!r}{hint} (snhc-gl languages lists them all)")
