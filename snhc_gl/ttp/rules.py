"""The letter-to-sound engine of RB-TTP: context-sensitive rules `left[letter]right -> phonemes`
in the NRL style (reference/mesh_render_ttp.md §5), read from assets/lts_rules.txt.gz.

For each letter the engine tries the widest context of CONTEXTS first and takes the first
rule that matches; every letter has a context-free rule, so every word gets a
pronunciation. Stress is not in the rules: the first full vowel of a word is given primary
stress, the rest none (the schwa AX is never stressed).
"""

from __future__ import annotations

import functools
import gzip

from ..paths import asset_path
from ..phonetics import PHONEMES
from .types import Sound

BOUNDARY = "_"
SILENT = "-"
#: (left letters, right letters), narrow to wide; each one letter wider than the last.
CONTEXTS = ((0, 0), (0, 1), (1, 1), (1, 2), (2, 2), (2, 3), (3, 3), (3, 4), (4, 4), (4, 5),
            (5, 5), (5, 6), (6, 6))
_PAD = BOUNDARY * max(max(c) for c in CONTEXTS)


@functools.cache
def rule_table() -> dict[tuple[str, str, str], tuple[str, ...]]:
    table = {}
    with gzip.open(asset_path("lts_rules.txt.gz"), "rt", encoding="utf-8") as fh:
        for line in fh:
            if line.startswith("#") or not line.strip():
                continue
            pattern, _, out = line.rstrip("\n").partition(" -> ")
            left, rest = pattern.split("[", 1)
            letter, right = rest.split("]", 1)
            table[left, letter, right] = () if out == SILENT else tuple(out.split())
    return table


def letters_to_sounds(word: str) -> tuple[Sound, ...]:
    """Pronounce a word by the rules alone (letters a-z; others are skipped)."""
    table = rule_table()
    letters = "".join(ch for ch in word.lower() if "a" <= ch <= "z")
    padded = _PAD + letters + _PAD
    symbols: list[str] = []
    for i, letter in enumerate(letters):
        p = i + len(_PAD)
        for left, right in reversed(CONTEXTS):
            chunk = table.get((padded[p - left:p], letter, padded[p + 1:p + 1 + right]))
            if chunk is not None:
                symbols.extend(chunk)
                break
    return stress(symbols)


def stress(symbols: list[str]) -> tuple[Sound, ...]:
    out, stressed = [], False
    for sym in symbols:
        if PHONEMES[sym].is_vowel:
            primary = not stressed and sym != "AX"
            out.append(Sound(sym, 1 if primary else 0))
            stressed = stressed or primary
        else:
            out.append(Sound(sym))
    return tuple(out)
