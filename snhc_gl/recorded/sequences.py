"""Matching two sequences that are nearly the same (what was meant, what was heard), in
linear time however long they are."""

from __future__ import annotations

import difflib

import numpy as np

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


#: Half the width of the band `edit_path` searches around the diagonal, in items.
BAND = 400


def edit_path(want: list[int], got: list[int], cost: np.ndarray) -> list[int | None]:
    """For each item of `want` the index of the item of `got` it is, kept or substituted
    (None: deleted), on the least-cost edit path: insertions and deletions cost 1,
    substituting a for b cost[a, b] (items are row/column numbers of `cost`). The path is
    searched within BAND items of the diagonal, so time and memory grow linearly."""
    n, m = len(want), len(got)
    if n == 0 or m == 0:
        return [None] * n
    width = min(2 * BAND + 1, m + 1)
    first = [min(max(round(i * m / n) - BAND, 0), m + 1 - width) for i in range(n + 1)]
    span = np.arange(width)
    got_at = np.asarray(got)
    prev = span.astype(float)  # row 0: first[0] = 0, j insertions
    moves = np.zeros((n, width), np.int8)  # 0 keep or substitute, 1 delete, 2 insert
    for i in range(1, n + 1):
        cols = first[i] + span
        up = _shifted(prev, cols - first[i - 1]) + 1
        diag = _shifted(prev, cols - 1 - first[i - 1]) + cost[want[i - 1],
                                                              got_at[np.maximum(cols - 1, 0)]]
        diag[cols == 0] = np.inf
        best = np.minimum(diag, up)
        move = np.where(diag <= up, 0, 1).astype(np.int8)
        row = np.minimum.accumulate(best - span) + span  # then any run of insertions
        move[row < best] = 2
        prev, moves[i - 1] = row, move
    out: list[int | None] = [None] * n
    i, j = n, m
    while i > 0:
        move = moves[i - 1, j - first[i]]
        if move == 0:
            out[i - 1] = j - 1
            i, j = i - 1, j - 1
        elif move == 1:
            i -= 1
        else:
            j -= 1
    return out


def _shifted(row: np.ndarray, at: np.ndarray) -> np.ndarray:
    """row[at], infinite where `at` is outside the row."""
    inside = (at >= 0) & (at < len(row))
    return np.where(inside, row[np.clip(at, 0, len(row) - 1)], np.inf)
