"""Regenerate assets/stream_priors.json: the starting counts of the parameter stream's
adaptive models (snhc_gl/stream/codec.py).

    python scripts/make_stream_priors.py

Every packet starts its models afresh (so that a receiver can join at any packet), and one
utterance is too short for a model to learn much from nothing; the models therefore start
from English statistics, from CMUdict (first pronunciation of every alphabetic word):
- phonemes: Table 1 symbol counts after the previous phoneme of the word ("^" at its start);
- word text: letter (and apostrophe) counts after the previous letter ("^" at the start;
  "$" ends the word).
Each context's counts are scaled to a total of SCALE (each at least 1). Changing this file
changes the coded bytes: bump stream FORMAT_VERSION with it.
"""

from __future__ import annotations

import collections
import gzip
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl.ttp.lexicon import sound_from_arpabet  # noqa: E402

OUT = ROOT / "assets" / "stream_priors.json"
SCALE = 1000


def scaled(counter: collections.Counter) -> dict[str, int]:
    total = sum(counter.values())
    return {k: max(1, round(v * SCALE / total)) for k, v in sorted(counter.items())}


def main() -> None:
    phones = collections.defaultdict(collections.Counter)
    letters = collections.defaultdict(collections.Counter)
    words = 0
    with gzip.open(ROOT / "assets" / "cmudict" / "cmudict.dict.gz", "rt") as fh:
        for line in fh:
            head, _, rest = line.partition(" ")
            if "(" in head or not head.replace("'", "").isalpha() or not head.isascii():
                continue
            words += 1
            prev = "^"
            for tok in rest.split("#")[0].split():
                sym = sound_from_arpabet(tok).symbol
                phones[prev][sym] += 1
                prev = sym
            prev = "^"
            for ch in head.lower() + "$":
                letters[prev][ch] += 1
                prev = ch
    data = {
        "about": f"Made by scripts/make_stream_priors.py from {words} CMUdict words: "
                 f"counts per context scaled to {SCALE}.",
        "phoneme_after": {k: scaled(v) for k, v in sorted(phones.items())},
        "letter_after": {k: scaled(v) for k, v in sorted(letters.items())},
    }
    lines = ["{", f' "about": {json.dumps(data["about"])},']
    for table in ("phoneme_after", "letter_after"):  # one line per context
        rows = [f'  {json.dumps(k)}: {json.dumps(v, separators=(",", ":"))}'
                for k, v in data[table].items()]
        last = table == "letter_after"
        lines += [f' "{table}": {{', ",\n".join(rows), " }" + ("" if last else ",")]
    OUT.write_text("\n".join(lines) + "\n}\n", encoding="utf-8")
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
