"""Regenerate assets/lts_rules.txt.gz, the letter-to-sound rules of the RB-TTP engine.

    python scripts/build_lts_rules.py

Learned only from CMUdict's training split: alphabetic words whose
zlib.crc32(word.encode()) % 10 is not 0 (the words where it is 0 are held out for
bench/ttp_eval.py). Steps:

1. Align letters with phonemes (first pronunciation, Table 1 symbols, stress dropped): each
   letter yields nothing, one phoneme or two (x -> k s), by Viterbi EM over letter/chunk
   counts, four rounds.
2. Read each aligned word as a sequence of tokens `letter:sounds`, from `_` (its start) to
   `[_]` (its end), and count every token after every history of up to ORDER - 1 tokens
   (never reaching back past the start).
3. Narrower histories get Kneser-Ney continuation counts (after how many different wider
   histories the token came) instead of plain counts, except those that begin at the start
   of a word, which no wider history contains. snhc_gl/ttp/rules.py reads the counts.
"""

from __future__ import annotations

import collections
import gzip
import math
import sys
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl.ttp.lexicon import sound_from_arpabet  # noqa: E402
from snhc_gl.ttp.rules import BOUNDARY, ORDER, token  # noqa: E402

OUT = ROOT / "assets" / "lts_rules.txt.gz"


def training_words() -> list[tuple[str, tuple[str, ...]]]:
    out = []
    with gzip.open(ROOT / "assets" / "cmudict" / "cmudict.dict.gz", "rt") as fh:
        for line in fh:
            head, _, rest = line.partition(" ")
            if "(" in head or not head.isalpha() or not head.isascii():
                continue
            if zlib.crc32(head.encode()) % 10 == 0:
                continue  # held out
            phones = tuple(sound_from_arpabet(p).symbol for p in rest.split("#")[0].split())
            out.append((head, phones))
    return out


def align(word: str, phones: tuple[str, ...], score) -> list[tuple[str, ...]] | None:
    n, m = len(word), len(phones)
    best = [[-math.inf] * (m + 1) for _ in range(n + 1)]
    back: list[list] = [[None] * (m + 1) for _ in range(n + 1)]
    best[0][0] = 0.0
    for i, letter in enumerate(word):
        for j in range(m + 1):
            b = best[i][j]
            if b == -math.inf:
                continue
            for k in (0, 1, 2):
                if j + k <= m:
                    chunk = phones[j:j + k]
                    s = b + score(letter, chunk)
                    if s > best[i + 1][j + k]:
                        best[i + 1][j + k] = s
                        back[i + 1][j + k] = (j, chunk)
    if best[n][m] == -math.inf:
        return None
    out, j = [], m
    for i in range(n, 0, -1):
        j, chunk = back[i][j]
        out.append(chunk)
    return out[::-1]


def em_align(pairs):
    def score(letter, chunk):  # first round: prefer one phoneme per letter
        return (-1.0, 0.0, -2.0)[len(chunk)]
    aligned = []
    for _ in range(4):
        counts, per_letter, aligned = collections.Counter(), collections.Counter(), []
        for word, phones in pairs:
            a = align(word, phones, score)
            if a is not None:
                aligned.append((word, a))
                for letter, chunk in zip(word, a):
                    counts[letter, chunk] += 1
                    per_letter[letter] += 1

        def score(letter, chunk, counts=counts, per_letter=per_letter):
            p = (counts.get((letter, chunk), 0) + 0.01) / (per_letter[letter] + 1)
            return math.log(p) - (0.5 if len(chunk) == 2 else 0.0)
    return aligned


def count_rules(aligned) -> dict[tuple[str, ...], collections.Counter]:
    """History (tuple of tokens) -> Counter of the tokens after it (Kneser-Ney counts)."""
    plain = collections.defaultdict(collections.Counter)
    for word, chunks in aligned:
        seq = [BOUNDARY] + [token(l, c) for l, c in zip(word, chunks)] + [token(BOUNDARY, ())]
        for i in range(1, len(seq)):
            for k in range(0, min(ORDER - 1, i) + 1):
                plain[tuple(seq[i - k:i])][seq[i]] += 1
    rules = {}
    for history, counts in plain.items():
        if len(history) == ORDER - 1 or (history and history[0] == BOUNDARY):
            rules[history] = counts  # the widest: plain counts
    cont = collections.defaultdict(collections.Counter)
    for history, counts in plain.items():
        if history:
            for nxt in counts:
                cont[history[1:]][nxt] += 1
    for history, counts in cont.items():
        if history not in rules:
            rules[history] = counts
    return rules


def main() -> None:
    pairs = training_words()
    aligned = em_align(pairs)
    rules = count_rules(aligned)
    lines = [
        "# snhc-gl letter-to-sound rules (RB-TTP), one per line: HISTORY [letter] -> sounds COUNT",
        "# HISTORY: the letters before, each with the sounds it made (letter:sounds, '-' for",
        f"# none, '+' between two), at most {ORDER - 1}; '{BOUNDARY}' is the start of the word, "
        f"[{BOUNDARY}] its end.",
        "# COUNT: how often the letter made these sounds after HISTORY in the training words",
        "# (for a history narrower than the widest, not reaching the word's start: after how",
        "# many different wider histories; Kneser-Ney). snhc_gl/ttp/rules.py explains the use.",
        f"# Induced by scripts/build_lts_rules.py from {len(pairs)} CMUdict training words",
        "# (zlib.crc32(word) % 10 != 0).",
    ]
    for history in sorted(rules, key=lambda h: (len(h), h)):
        for nxt, count in sorted(rules[history].items()):
            letter, made = nxt.split(":")
            sounds = made.replace("+", " ")
            lines.append(f"{' '.join(history + ('',))}[{letter}] -> {sounds} {count}".lstrip())
    with gzip.open(OUT, "wt", encoding="utf-8", compresslevel=9) as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"{len(lines) - 8} rules over {len(rules)} histories from {len(aligned)} aligned "
          f"words -> {OUT}")


if __name__ == "__main__":
    main()
