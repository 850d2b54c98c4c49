"""Regenerate assets/lts_rules.txt.gz, the letter-to-sound rules of the RB-TTP engine.

    python scripts/build_lts_rules.py

Learned only from CMUdict's training split: alphabetic words whose
zlib.crc32(word.encode()) % 10 is not 0 (the words where it is 0 are held out for
bench/ttp_eval.py). Steps:

1. Align letters with phonemes (first pronunciation, Table 1 symbols, stress dropped): each
   letter yields nothing, one phoneme or two (x -> k s), by Viterbi EM over letter/chunk
   counts, four rounds.
2. For every letter occurrence, count its chunk under each context of the chain
   CONTEXTS (left letters, right letters), each context one letter wider than the last.
3. Keep a rule `left[letter]right -> chunk` when its majority chunk differs from what the
   next narrower context already predicts; the engine (snhc_gl/ttp/rules.py) applies the
   widest rule that matches. Pruning by that test loses nothing: the table predicts every
   training context exactly as the full count table would.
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
from snhc_gl.ttp.rules import BOUNDARY, CONTEXTS, SILENT  # noqa: E402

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


def induce(aligned):
    pad = BOUNDARY * max(max(c) for c in CONTEXTS)
    stats = collections.defaultdict(collections.Counter)
    for word, chunks in aligned:
        padded = pad + word + pad
        for i, (letter, chunk) in enumerate(zip(word, chunks)):
            p = i + len(pad)
            for left, right in CONTEXTS:
                stats[padded[p - left:p], letter, padded[p + 1:p + 1 + right]][chunk] += 1
    rules = {}
    for level, (left, right) in enumerate(CONTEXTS):  # narrow to wide
        for (lc, letter, rc), cnt in stats.items():
            if (len(lc), len(rc)) != (left, right):
                continue
            best = min(cnt.items(), key=lambda kv: (-kv[1], kv[0]))[0]
            narrower = None
            for l2, r2 in reversed(CONTEXTS[:level]):
                key = (lc[len(lc) - l2:] if l2 else "", letter, rc[:r2])
                if key in rules:
                    narrower = rules[key]
                    break
            if narrower != best:
                rules[lc, letter, rc] = best
    return rules


def main() -> None:
    pairs = training_words()
    aligned = em_align(pairs)
    rules = induce(aligned)
    lines = [
        "# snhc-gl letter-to-sound rules (RB-TTP), one per line: left[letter]right -> phonemes",
        "# Phonemes are the paper's Table 1 symbols without stress; '-' is a silent letter;",
        f"# '{BOUNDARY}' in a context is the word boundary. The widest matching context wins.",
        f"# Induced by scripts/build_lts_rules.py from {len(pairs)} CMUdict training words",
        "# (zlib.crc32(word) % 10 != 0); contexts (left, right) widen in this order:",
        "# " + " ".join(f"{a},{b}" for a, b in CONTEXTS),
    ]
    order = sorted(rules, key=lambda k: (k[1], len(k[0]) + len(k[2]), k[0][::-1], k[2]))
    for lc, letter, rc in order:
        chunk = rules[lc, letter, rc]
        lines.append(f"{lc}[{letter}]{rc} -> {' '.join(chunk) if chunk else SILENT}")
    with gzip.open(OUT, "wt", encoding="utf-8", compresslevel=9) as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"{len(rules)} rules from {len(aligned)} aligned words -> {OUT}")


if __name__ == "__main__":
    main()
