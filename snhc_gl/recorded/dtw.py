"""A recording aligned to a synthetic rendering of its transcript by dynamic time warping of
their spectra (the approach of aeneas): no acoustic model, so it works in every language
espeak-ng speaks. espeak-ng says the transcript (its phonemes' times known); both sounds
become MFCCs every 10 ms, normalised per recording (mean and variance: two voices, one
content); the least-cost monotone path between the two maps each synthetic time to a
recorded one, and so each phoneme's onset.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..core.phonetics import SILENCE

RATE = 16000
HOP = 160  # 10 ms
WINDOW = 400  # 25 ms
N_FFT = 512
N_MELS = 26
N_CEPS = 13
BAND = 0.25  # the path is searched within this share of the length (at least MIN_BAND)
MIN_BAND = 150  # frames
MAX_HALF = 1000  # frames (10 s): a wider band is searched coarse to fine
BLOCK = 10  # frames of a coarse block (100 ms)
MAX_COARSE_HALF = 600  # blocks (60 s) either side of the diagonal, at most
FINE_HALF = 40  # frames either side of the coarse path
MAX_STRETCH = 3  # the recording may take up to this many frames for one synthetic frame


def resample(samples: np.ndarray, rate: int, to: int = RATE) -> np.ndarray:
    """Linear resampling (enough for spectral features)."""
    if rate == to:
        return samples.astype(np.float32)
    n = int(len(samples) * to / rate)
    return np.interp(np.arange(n) * rate / to, np.arange(len(samples)),
                     samples.astype(np.float32)).astype(np.float32)


def _mel_filters() -> np.ndarray:
    def mel(f):
        return 2595 * np.log10(1 + f / 700)
    edges = 700 * (10 ** (np.linspace(mel(80), mel(7600), N_MELS + 2) / 2595) - 1)
    bins = np.fft.rfftfreq(N_FFT, 1 / RATE)
    out = np.zeros((N_MELS, len(bins)))
    for m in range(N_MELS):
        lo, mid, hi = edges[m:m + 3]
        out[m] = np.clip(np.minimum((bins - lo) / (mid - lo), (hi - bins) / (hi - mid)), 0, None)
    return out


_FILTERS = _mel_filters()
_DCT = np.cos(np.pi / N_MELS * (np.arange(N_MELS) + 0.5)[None, :] * np.arange(N_CEPS)[:, None])


def features(audio16k: np.ndarray) -> np.ndarray:
    """MFCCs (c1-c12 and log energy) every 10 ms, mean- and variance-normalised."""
    x = np.asarray(audio16k, np.float32) / 32768.0
    n = max(1 + (len(x) - WINDOW) // HOP, 1)
    x = np.pad(x, (0, max(0, (n - 1) * HOP + WINDOW - len(x))))
    frames = np.lib.stride_tricks.sliding_window_view(x, WINDOW)[::HOP][:n] * np.hanning(WINDOW)
    power = np.abs(np.fft.rfft(frames, N_FFT)) ** 2
    logmel = np.log(power @ _FILTERS.T + 1e-8)
    ceps = logmel @ _DCT.T
    ceps[:, 0] = np.log(power.sum(axis=1) + 1e-8)
    padded = np.pad(ceps, ((2, 2), (0, 0)), mode="edge")
    delta = (padded[4:] - padded[:-4] + 2 * (padded[3:-1] - padded[1:-3])) / 10
    both = np.hstack([ceps, delta])
    return (both - both.mean(axis=0)) / (both.std(axis=0) + 1e-6)


def warp(synthetic: np.ndarray, recorded: np.ndarray) -> np.ndarray:
    """For each synthetic frame the recorded frame it corresponds to: the least-cost path
    where each synthetic frame advances the recording by 0 to MAX_STRETCH frames, both
    starting together and ending together, within a band around the diagonal (BAND of the
    length). A longer pair, whose band would be wider than MAX_HALF, is warped in two
    passes, in time and memory linear in its length: blocks of BLOCK frames (their mean
    features) within a band of at most MAX_COARSE_HALF blocks, then the frames within
    FINE_HALF of that coarse path."""
    n, m = len(synthetic), len(recorded)
    half = max(MIN_BAND, int(BAND * max(n, m)))
    if half <= MAX_HALF or min(n, m) < 2 * BLOCK:
        return _banded(synthetic, recorded, _diagonal(n, m), half)
    a, b = _blocks(synthetic), _blocks(recorded)
    coarse = _banded(a, b, _diagonal(len(a), len(b)), min(half // BLOCK, MAX_COARSE_HALF))
    centre = np.interp(np.arange(n), np.arange(len(a)) * BLOCK + (BLOCK - 1) / 2,
                       coarse * BLOCK + (BLOCK - 1) / 2)
    return _banded(synthetic, recorded, centre, FINE_HALF)


def _diagonal(n: int, m: int) -> np.ndarray:
    return np.arange(n) * (m - 1) / max(n - 1, 1)


def _blocks(features: np.ndarray) -> np.ndarray:
    """The mean of each BLOCK frames (the last block: what is left)."""
    n = len(features)
    starts = np.arange(0, n, BLOCK)
    return np.add.reduceat(features, starts, axis=0) / np.diff(np.append(starts, n))[:, None]


def _banded(synthetic: np.ndarray, recorded: np.ndarray, centre: np.ndarray,
            half: int) -> np.ndarray:
    """The least-cost path (see `warp`) through the cells within `half` of each row's
    `centre`; a band that holds no path is widened until one does."""
    n, m = len(synthetic), len(recorded)
    width = min(2 * half + 1, m)
    first = np.clip(np.round(centre).astype(np.int64) - half, 0, m - width)
    span = np.arange(width)
    moves = np.zeros((n, width), np.int8)  # how far the recording advanced into this cell
    prev = np.full(width, np.inf)
    prev[0 - first[0]] = _cost(synthetic[0], recorded[first[0]:first[0] + width])[0]
    for i in range(1, n):
        cols = first[i] + span
        cost = _cost(synthetic[i], recorded[cols])
        best = np.full(width, np.inf)
        step = np.zeros(width, np.int8)
        for k in range(MAX_STRETCH + 1):
            at = cols - k - first[i - 1]
            inside = (at >= 0) & (at < width)
            cand = np.where(inside, prev[np.clip(at, 0, width - 1)], np.inf)
            better = cand < best
            best[better], step[better] = cand[better], k
        prev, moves[i] = best + cost, step
    if not np.isfinite(prev[m - 1 - first[-1]]) and width < m:
        return _banded(synthetic, recorded, centre, 2 * half)
    path = np.empty(n, np.int64)
    j = m - 1
    for i in range(n - 1, -1, -1):
        path[i] = j
        j -= int(moves[i, j - first[i]]) if i else 0
    return path


def _cost(frame: np.ndarray, frames: np.ndarray) -> np.ndarray:
    return np.sqrt(((frames - frame) ** 2).sum(axis=1))


def voiced(feats: np.ndarray, margin: int = 5) -> tuple[int, int]:
    """The frames from the first to the last loud one (log energy over the middle of its
    range), a few frames of margin kept: what the warp compares."""
    energy = feats[:, 0]
    lo, hi = np.percentile(energy, 10), np.percentile(energy, 95)
    loud = np.flatnonzero(energy > lo + 0.3 * (hi - lo))
    if len(loud) == 0:
        return 0, len(feats)
    return max(int(loud[0]) - margin, 0), min(int(loud[-1]) + margin + 1, len(feats))


def align(timeline, synthetic: np.ndarray, rate: int, audio16k: np.ndarray):
    """The phonemes of a synthetic timeline (its audio at `rate`) with their times moved to
    where the recording says them."""
    a, b = features(resample(synthetic, rate)), features(audio16k)
    (sa, ea), (sb, eb) = voiced(a), voiced(b)
    path = warp(a[sa:ea], b[sb:eb]) + sb
    frames = (np.arange(sa, ea) * HOP + WINDOW / 2) / RATE
    at = (path * HOP + WINDOW / 2) / RATE

    def moved(t: float) -> float:
        return float(np.interp(t, frames, at, left=at[0] - (frames[0] - t),
                               right=at[-1] + (t - frames[-1])))
    return [replace(p, start=moved(p.start), end=moved(p.end)) for p in timeline
            if p.symbol != SILENCE]
