"""Matching two sequences that are nearly the same (what was meant, what was heard), in
linear time however long they are."""

from __future__ import annotations

import difflib

#: Symbols matched at once: a sequence up to this long is matched whole (one
#: SequenceMatcher, quadratic); a longer one in overlapping blocks, in linear time.
BLOCK = 600
SLACK = 60  # how far `got` may run ahead of `want` within a block


def match(want: list, got: list) -> list[int | None]:
    """For each item of `want` the index of the item of `got` it is (None: missing or
    changed): SequenceMatcher's equal runs, and its replacements of the same length."""
    out: list[int | None] = [None] * len(want)
    ratio = len(got) / max(len(want), 1)  # a block of `want` spans about this much more of `got`
    i = j = 0
    while i < len(want):
        final = i + BLOCK >= len(want)
        a = want[i:i + BLOCK]
        b = got[j:] if final else got[j:j + round(BLOCK * ratio) + SLACK]
        cut = None  # where the next block starts: the end of an equal run past half way
        for op, a1, a2, b1, b2 in difflib.SequenceMatcher(None, a, b,
                                                           autojunk=False).get_opcodes():
            if op == "equal" or (op == "replace" and a2 - a1 == b2 - b1):
                for k in range(a2 - a1):
                    out[i + a1 + k] = j + b1 + k
            if op == "equal":
                cut = (a2, b2)
                if not final and a2 >= BLOCK // 2:
                    break
        if final:
            break
        if cut is None:  # nothing in common in a whole block: go on past it
            cut = (len(a), min(round(len(a) * ratio), len(b)))
        i, j = i + cut[0], j + cut[1]
    return out
