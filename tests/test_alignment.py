"""The pieces of long-recording alignment that need no recogniser: the banded edit path
against a full dynamic programme, where the cuts between spans go, and the rough timing of
a span whose search failed."""

import random

import numpy as np
import pytest

from snhc_gl.recorded import alignment, sequences
from snhc_gl.ttp import Sound, Word


def _full_cost(want, got, cost):
    """The least edit cost by the textbook quadratic programme."""
    d = np.arange(len(got) + 1, dtype=float)
    for a in want:
        row = np.empty_like(d)
        row[0] = d[0] + 1
        for j, b in enumerate(got, 1):
            row[j] = min(d[j] + 1, row[j - 1] + 1, d[j - 1] + cost[a, b])
        d = row
    return d[-1]


def _path_cost(want, got, path, cost):
    kept = [(i, j) for i, j in enumerate(path) if j is not None]
    assert [j for _, j in kept] == sorted({j for _, j in kept})  # in order, each once
    return (sum(cost[want[i], got[j]] for i, j in kept)
            + (len(want) - len(kept)) + (len(got) - len(kept)))


@pytest.mark.parametrize("seed", range(4))
def test_the_edit_path_is_a_least_cost_one(seed):
    rng = random.Random(seed)
    cost = np.where(np.eye(6, dtype=bool), 0.0, 1.0)
    cost[0, 1] = cost[1, 0] = 0.5
    want = [rng.randrange(6) for _ in range(120)]
    got = [x if rng.random() > 0.3 else rng.randrange(6) for x in want if rng.random() > 0.1]
    got[5:5] = [rng.randrange(6) for _ in range(7)]  # an insertion
    path = sequences.edit_path(want, got, cost)
    assert _path_cost(want, got, path, cost) == _full_cost(want, got, cost)


def test_the_edit_path_keeps_what_is_the_same_and_skips_what_is_not():
    cost = np.where(np.eye(5, dtype=bool), 0.0, 1.0)
    assert sequences.edit_path([0, 1, 2, 3], [0, 1, 4, 4, 4, 2, 3], cost) == [0, 1, 5, 6]
    assert sequences.edit_path([0, 1, 2, 3], [0, 3], cost) == [0, None, None, 1]
    assert sequences.edit_path([], [1], cost) == [] and sequences.edit_path([1], [], cost) == [None]


def test_a_long_edit_path_finds_every_item_that_was_kept():
    """Thousands of items (searched in a band around the diagonal): one in twenty dropped,
    the rest all found again."""
    rng = random.Random(0)
    want = [rng.randrange(5) for _ in range(8000)]
    got = [x for x in want if rng.random() > 0.05]
    path = sequences.edit_path(want, got, np.where(np.eye(5, dtype=bool), 0.0, 1.0))
    assert sum(p is not None for p in path) == len(got)  # every heard item placed


def _words(*lengths):
    return [Word(f"w{i}", tuple(Sound("AA", 1) for _ in range(n)), "lexicon")
            for i, n in enumerate(lengths)]


def _want(words):
    return [(i, k, s.symbol) for i, w in enumerate(words) for k, s in enumerate(w.sounds)]


def test_each_cut_goes_where_the_most_matched_phonemes_agree():
    """Five words of two phonemes, heard in two spans; word 2's phonemes split across the
    cut, word 3's heard late: the cut goes before word 2 or 3, whichever fewer contradict."""
    want = _want(_words(2, 2, 2, 2, 2))
    # heard phones 0..9, the first five in span 0
    span_of = np.array([0, 0, 0, 0, 0, 1, 1, 1, 1, 1])
    matches = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]  # word 2 = heard 4 (span 0), 5 (span 1)
    bounds = alignment._boundaries(want, matches, span_of, 5, 2)
    assert bounds[0] == 0 and bounds[-1] == 5 and bounds[1] in (2, 3)
    matches = [0, 1, 2, 3, None, 4, 5, 6, 7, 8]  # word 2 heard in span 0: 4 -> cut before 3
    assert alignment._boundaries(want, matches, span_of, 5, 2) == [0, 3, 5]
    # words unmatched across a cut: the middle of the tie
    assert alignment._boundaries(want, [0, 1] + [None] * 6 + [8, 9], span_of, 5, 2) == [0, 3, 5]


def test_a_span_that_could_not_be_aligned_is_timed_from_what_was_heard():
    words = _words(2, 3)
    want = _want(words)
    heard = [("AA", 1.0, 1.1), ("AA", 1.1, 1.2), ("AA", 1.5, 1.6)]
    matches = [0, 1, None, None, 2]  # word 1's first two phonemes heard as nothing
    got = alignment.rough(words, want, matches, heard, 0, 2, (0.9, 2.0))
    assert [(p.word_index, round(p.start, 3), round(p.end, 3)) for p in got] == [
        (0, 1.0, 1.1), (0, 1.1, 1.2), (1, 1.2, 1.35), (1, 1.35, 1.5), (1, 1.5, 1.6)]
    # a match outside the span is not used; the rest share the span
    got = alignment.rough(words, want, [0, 1, None, None, 2], heard, 1, 2, (1.2, 1.5))
    assert [(round(p.start, 3), round(p.end, 3)) for p in got] == [(1.2, 1.3), (1.3, 1.4),
                                                                  (1.4, 1.5)]
