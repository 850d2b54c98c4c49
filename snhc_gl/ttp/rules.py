"""The letter-to-sound engine of RB-TTP: context-sensitive rules `left[letter] -> phonemes`
(the NRL shape, reference/mesh_render_ttp.md §5) whose left context is the letters before
together with the sounds they made, read from assets/lts_rules.txt.gz.

A rule says how often, in the training words, a letter made some sounds after a history
(up to ORDER - 1 letters back, each as `letter:sounds`; `_` is the start of the word, and
`[_]` its end):

    _ p:f h:- [o] -> OW 212      "after word-initial ph sounding f, o sounds OW"

Every history has its narrower ones beneath it, down to the context-free `[o] -> OW`, so any
word can be pronounced. A word's pronunciation is the sequence of rule outputs that the
rules make most probable, found by a beam search from the first letter to the end. A rule's
probability is its count, discounted, plus a share of what the narrower history predicts
(interpolated Kneser-Ney, the smoothing of joint-sequence models: Bisani & Ney 2008): that
is why narrower rules hold continuation counts (after how many different wider histories),
the widest ones plain counts.

Stress is not in the rules: the first full vowel of a word is given primary stress, the rest
none (the schwa AX is never stressed).
"""

from __future__ import annotations

import bisect
import functools
import gzip
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

from ..core.paths import asset_path
from ..core.phonetics import PHONEMES
from ..core.tokens import Sound

BOUNDARY = "_"  # the start of a word in a history; `[_]` is its end
SILENT = "-"  # a letter that makes no sound
ORDER = 5  # a rule sees at most ORDER - 1 letters back
DISCOUNT = 0.85
BEAM = 16


def token(letter: str, sounds: tuple[str, ...]) -> str:
    """A letter with the sounds it made, as rules write it: `x:k+s`, `e:-`."""
    return f"{letter}:{'+'.join(sounds) if sounds else SILENT}"


@dataclass
class _History:
    counts: dict[str, int]  # next token -> count
    total: int = 0


class RuleTable(Mapping[str, _History]):
    """History (tokens joined by spaces; '' for none) -> what follows it, with counts.

    A word's pronunciation asks for a few dozen of the 188,799 histories, so a history's
    rules are read from the file's lines when first asked for: the lines sorted, a
    history's are together and found by bisection (reading all of them took 1.4 s, most
    of it the garbage collector's; this takes 0.15 s)."""

    def __init__(self, text: str):
        self._lines = sorted(line for line in text.splitlines() if line and line[0] != "#")
        self._read: dict[str, _History | None] = {}

    def __getitem__(self, history: str) -> _History:
        found = self._read.get(history, ...)
        if found is ...:
            found = self._read[history] = self._parse(history)
        if found is None:
            raise KeyError(history)
        return found

    def _parse(self, history: str) -> _History | None:
        prefix = f"{history} [" if history else "["
        h = _History({})
        at = bisect.bisect_left(self._lines, prefix)
        while at < len(self._lines) and self._lines[at].startswith(prefix):
            letter, out = self._lines[at][len(prefix):].split("] -> ")
            sounds, count = out.rsplit(" ", 1)
            h.counts[f"{letter}:{sounds.replace(' ', '+')}"] = int(count)
            h.total += int(count)
            at += 1
        return h if h.counts else None

    def __iter__(self) -> Iterator[str]:
        return iter(dict.fromkeys(line.split("[")[0].rstrip() for line in self._lines))

    def __len__(self) -> int:
        return sum(1 for _ in self)


@functools.cache
def rule_table() -> RuleTable:
    return RuleTable(gzip.decompress(asset_path("lts_rules.txt.gz").read_bytes()).decode())


@functools.cache
def _choices() -> dict[str, tuple[str, ...]]:
    """Each letter's possible tokens (what the context-free rules say it can sound)."""
    out: dict[str, list[str]] = {}
    for nxt in rule_table()[""].counts:
        out.setdefault(nxt.split(":")[0], []).append(nxt)
    return {k: tuple(v) for k, v in out.items()}


def _chain(history: tuple[str, ...]) -> list[_History]:
    """The rules' histories that a history backs off through, the empty one first."""
    table = rule_table()
    found = (table.get(" ".join(history[i:])) for i in range(len(history), -1, -1))
    return [h for h in found if h is not None]


def _probability(chain: list[_History], nxt: str) -> float:
    """P(nxt | the history of `chain`), each history's discounted count interpolated with
    what the narrower ones say, from a uniform floor up."""
    p = 1.0 / len(chain[0].counts)  # every known token alike
    for h in chain:
        p = (max(h.counts.get(nxt, 0) - DISCOUNT, 0.0) + DISCOUNT * len(h.counts) * p) / h.total
    return p


@functools.lru_cache(maxsize=4096)
def letters_to_sounds(word: str) -> tuple[Sound, ...]:
    """Pronounce a word by the rules alone (letters a-z; others are skipped)."""
    letters = "".join(ch for ch in word.lower() if "a" <= ch <= "z")
    choices = _choices()
    chains: dict[tuple[str, ...], list[_History]] = {}
    # hypotheses: (log probability, history tokens, sounds so far)
    beam: list[tuple[float, tuple[str, ...], tuple[str, ...]]] = [(0.0, (BOUNDARY,), ())]
    for letter in letters:
        grown = []
        for score, history, sounds in beam:
            chain = chains.get(history)
            if chain is None:
                chain = chains[history] = _chain(history)
            for nxt in choices.get(letter, ()):
                p = _probability(chain, nxt)
                made = nxt.split(":")[1]
                more = () if made == SILENT else tuple(made.split("+"))
                grown.append((score + math.log(p), (history + (nxt,))[-(ORDER - 1):],
                              sounds + more))
        grown.sort(key=lambda g: -g[0])
        beam, seen = [], set()
        for g in grown:  # one hypothesis per history: the rest can never do better
            if g[1] not in seen:
                seen.add(g[1])
                beam.append(g)
                if len(beam) == BEAM:
                    break
        if not beam:
            return ()
    end = token(BOUNDARY, ())
    # Every word has a syllable nucleus: a hypothesis with a vowel wins if there is one.
    voiced = [g for g in beam if any(PHONEMES[p].is_vowel for p in g[2])] or beam
    best = max(voiced, key=lambda g: g[0] + math.log(_probability(_chain(g[1]), end)))
    return stress(list(best[2]))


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
