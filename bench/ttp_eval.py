"""Letter-to-sound accuracy on CMUdict's held-out words: snhc-gl's rules against espeak-ng's
own English front end, side by side.

    python bench/ttp_eval.py [--sample N]

Held out: alphabetic words of 3+ letters whose zlib.crc32(word.encode()) % 10 == 0 (the
rules never saw them: scripts/build_lts_rules.py trains on the rest). Rules alone (no
lexicon), stress ignored, a word right when it equals any of its CMUdict pronunciations;
phoneme error rate = edit distance to the nearest pronunciation / its length. Targets: word
accuracy >= 70%, phoneme error rate <= 7%.

Also the whole front end (normaliser, lexicon, rules) on 100,000 characters of mixed text
(dates, money, abbreviations, URLs, unknown words), as words/s beside the rules' own;
target: under 30 s.
"""

from __future__ import annotations

import argparse
import gzip
import sys
import time
import zlib
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from snhc_gl.core.paths import asset_path  # noqa: E402
from snhc_gl.speech import espeak as espeak_ng  # noqa: E402
from snhc_gl.ttp import transcribe, words_of  # noqa: E402
from snhc_gl.ttp.rules import letters_to_sounds  # noqa: E402
from snhc_gl.ttp.score import espeak_to_arpabet, paper_to_arpabet, score  # noqa: E402


def held_out() -> dict[str, list[tuple[str, ...]]]:
    refs: dict[str, list[tuple[str, ...]]] = defaultdict(list)
    with gzip.open(asset_path("cmudict/cmudict.dict.gz"), "rt", encoding="utf-8") as fh:
        for line in fh:
            head, _, rest = line.partition(" ")
            word = head.split("(")[0]
            if len(word) < 3 or not word.isalpha() or not word.isascii():
                continue
            if zlib.crc32(word.encode()) % 10 != 0:
                continue
            refs[word].append(tuple(p.rstrip("012") for p in rest.split("#")[0].split()))
    return dict(refs)


def evaluate(words: list[str], refs, front_end) -> tuple[float, float, float]:
    t = time.perf_counter()
    hyps = [front_end(w) for w in words]
    wps = len(words) / (time.perf_counter() - t)
    acc, per = score((h, refs[w]) for h, w in zip(hyps, words))
    return acc, per, wps


def ours(word: str) -> tuple[str, ...]:
    return paper_to_arpabet(s.symbol for s in letters_to_sounds(word))


def espeak(word: str) -> tuple[str, ...]:
    return espeak_to_arpabet(espeak_ng.text_to_phonemes(word, "en-us"))


_PARAGRAPH = ("On 3 May 2024 at 7:30 pm, Dr. Ada Quill paid $12.50 (45% off) for 3 books "
              "about NASA, the FBI and www.example.com; zorbleflaxes were not included. ")
MIXED = (_PARAGRAPH * (100_000 // len(_PARAGRAPH) + 1))[:100_000]


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sample", type=int, help="score every Nth held-out word only")
    a = ap.parse_args(argv)
    refs = held_out()
    words = sorted(refs)
    if a.sample:
        words = words[::a.sample]
    letters_to_sounds("warm")  # load the table outside the timing
    results = {"snhc-gl rules": evaluate(words, refs, ours),
               "espeak-ng en-us": evaluate(words, refs, espeak)}
    print(f"{len(words)} held-out CMUdict words (stress ignored, any pronunciation)")
    print(f"{'front end':18s} {'word acc':>9s} {'PER':>7s} {'words/s':>9s}")
    for name, (acc, per, wps) in results.items():
        print(f"{name:18s} {acc:9.1%} {per:7.1%} {wps:9.0f}")
    (a1, p1, _), (a2, p2, _) = results.values()
    print(f"ratio rules/espeak: word accuracy {a1 / a2:.2f}x, phoneme errors {p1 / p2:.2f}x; "
          f"targets: accuracy >= 70% ({'met' if a1 >= 0.7 else 'not met'}), "
          f"PER <= 7% ({'met' if p1 <= 0.07 else 'not met'})")
    t = time.perf_counter()
    n = len(words_of(transcribe(MIXED)))
    took = time.perf_counter() - t
    print(f"whole front end on {len(MIXED):,} characters of mixed text: {took:.1f} s, "
          f"{n / took:.0f} words/s ({n / took / results['snhc-gl rules'][2]:.1f}x the rules "
          f"alone); target < 30 s ({'met' if took < 30 else 'not met'})")
    return results


if __name__ == "__main__":
    main()
