"""A transcript aligned to a recording of any length, in bounded memory and time.

A recording of one span (under about WHOLE seconds, or with no pause to cut at) is aligned
in one search. A longer one is cut at pauses (`recognise.chunks`) and each span aligned
alone, with the words said in it. Which words those are comes from the phone loop: the
transcript's phonemes are matched to the phones heard (`sequences.match`), and each cut is
put at the word boundary that the most matched phonemes agree with (words before it heard
before the cut, words after it after). A span whose search fails is aligned again together
with the next (a boundary put one word wrong heals there); one that still fails is timed
from the phones heard in it (`rough`), with a warning. When most spans fail the transcript
is not what was said: AlignmentFailed, as for one span.
"""

from __future__ import annotations

import logging

import numpy as np

from ..core.performance import Timed
from ..core.phonetics import SILENCE, split_diphthong, viseme_of
from ..core.tokens import Word
from . import recognise, sequences
from .recognise import AlignmentFailed, RATE

log = logging.getLogger("snhc_gl")


def aligned_phones(words: list[Word], heard: recognise.Heard) -> list[Timed]:
    """Every phoneme of `words` (in order) with the times found for it in the recording."""
    spans = heard.spans
    if len(spans) == 1:
        return _timed(words, 0, recognise.align(words, heard.audio), 0.0)
    flat = [p for span in heard.phones for p in span if p[0] != SILENCE]
    span_of = np.repeat(np.arange(len(spans)),
                        [sum(p[0] != SILENCE for p in span) for span in heard.phones])
    want = [(i, k, s.symbol) for i, w in enumerate(words) for k, s in enumerate(w.sounds)]
    matches = sequences.edit_path([_CODE[s] for _, _, s in want],
                                  [_CODE[s] for s, _, _ in flat], _COST)
    bounds = _boundaries(want, matches, span_of, len(words), len(spans))
    out: list[Timed] = []
    failed: list[tuple[float, float]] = []
    k = 0
    while k < len(spans):
        got, n = _span(words, bounds, spans, heard.audio, k)
        if got is None:  # this span alone, from the phones heard in it
            failed.append((spans[k][0] / RATE, spans[k][1] / RATE))
            if len(failed) * 2 > len(spans):
                raise AlignmentFailed  # most of it: the transcript is not what was said
            got = rough(words, want, matches, flat, bounds[k], bounds[k + 1], failed[-1])
        out += got
        k += n
    if failed:
        log.warning("seconds %s of the recording could not be force-aligned to their words; "
                    "timed there from the phones heard", ", ".join(
                        f"{a:.1f}-{b:.1f}" for a, b in failed))
    return out


def _span(words, bounds, spans, audio16k, k: int) -> tuple[list[Timed] | None, int]:
    """(the phonemes of span k's words aligned to it, or of spans k and k+1 together when
    span k alone fails; None when both fail), and how many spans that took."""
    for n in (1, 2)[:len(spans) - k]:
        w0, w1 = bounds[k], bounds[k + n]
        a, b = spans[k][0], spans[k + n - 1][1]
        if w0 == w1:
            return [], n
        try:
            return _timed(words[w0:w1], w0, recognise.align(words[w0:w1], audio16k[a:b]),
                          a / RATE), n
        except AlignmentFailed:
            continue
    return None, 1


def _costs() -> tuple[dict[str, int], np.ndarray]:
    """Each phoneme's number, and the cost of hearing one as another: 0 for the same phone
    (the phone loop hears a schwa as AH), 0.5 for one of the same viseme, 1 for any other."""
    symbols = sorted(recognise.TO_CMU)
    phone = [recognise.TO_CMU[s] for s in symbols]
    shape = [viseme_of(split_diphthong(s, 0.0, 1.0)[0][0]) for s in symbols]
    cost = np.array([[0.0 if pa == pb else 0.5 if va == vb else 1.0
                      for pb, vb in zip(phone, shape)] for pa, va in zip(phone, shape)])
    return {s: i for i, s in enumerate(symbols)}, cost


_CODE, _COST = _costs()


def _timed(words: list[Word], first: int, got, offset: float) -> list[Timed]:
    return [Timed(words[i].sounds[k].symbol, offset + start, offset + end, words[i].text,
                  words[i].sounds[k].stress, first + i) for i, k, start, end in got]


def _boundaries(want, matches, span_of, n_words: int, n_spans: int) -> list[int]:
    """bounds[k]: the first word of span k (bounds[0] = 0, bounds[n_spans] = n_words). The
    cut after span k goes before the word b that fewest matched phonemes disagree with:
    those of words before b heard after the cut, and of words from b on heard before it."""
    heard_in = np.full(len(want), -1)
    for j, m in enumerate(matches):
        if m is not None:
            heard_in[j] = span_of[m]
    word = np.array([i for i, _, _ in want], dtype=int)
    bounds = [0]
    for k in range(n_spans - 1):
        late = np.bincount(word, heard_in > k, n_words)  # words' phonemes heard after cut k
        early = np.bincount(word, (heard_in >= 0) & (heard_in <= k), n_words)
        # disagreements of a cut before word b, b = 0..n_words
        cost = np.concatenate([[0], np.cumsum(late)]) + np.concatenate(
            [np.cumsum(early[::-1])[::-1], [0]])
        best = np.flatnonzero(cost == cost.min())
        best = best[best >= bounds[-1]]
        bounds.append(int(best[len(best) // 2]) if len(best) else bounds[-1])
    return bounds + [n_words]


def rough(words, want, matches, heard, w0: int, w1: int,
          within: tuple[float, float]) -> list[Timed]:
    """The phonemes of words w0..w1-1 timed from the phones they were matched to; those
    matched to none share the time between their matched neighbours evenly."""
    lo, hi = within
    rows = [j for j, (i, _, _) in enumerate(want) if w0 <= i < w1]
    times: list[tuple[float, float] | None] = [
        heard[matches[j]][1:] if matches[j] is not None and lo <= heard[matches[j]][1] < hi
        else None for j in rows]
    out: list[Timed] = []
    k = 0
    while k < len(rows):
        if times[k] is not None:
            k += 1
            continue
        end = k
        while end < len(rows) and times[end] is None:
            end += 1
        t0 = times[k - 1][1] if k else lo
        t1 = times[end][0] if end < len(rows) else hi
        step = max(t1 - t0, 0.0) / (end - k)
        for m in range(k, end):
            times[m] = (t0 + step * (m - k), t0 + step * (m - k + 1))
        k = end
    for j, (start, stop) in zip(rows, times):
        i, k, _ = want[j]
        sound = words[i].sounds[k]
        out.append(Timed(sound.symbol, start, stop, words[i].text, sound.stress, i))
    return out
