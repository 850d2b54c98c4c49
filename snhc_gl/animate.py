"""Keyframes to per-frame FAPs: the paper's tweening (Eq. 1) on the viseme track.

Each phoneme puts a keyframe with its viseme at its onset (a diphthong puts one per part,
the first part shorter); silence puts the neutral face (viseme 0). A bilabial (/p b m/)
keys its closure on a frame, so that it is drawn however short it is, and holds it until
half a frame before its release. The frames between two
keyframes are tweens by Eq. 1, t_ij = (src_i (n+1-j) + dst_i j) / (n+1), which for keys at
arbitrary times is linear interpolation in time. Vertices are linear in FAPs, so tweening
the FAPs is tweening the vertices. The tween is sent as FAP 1 does: viseme_select1,
viseme_select2 and viseme_blend (0-63, 63 = select1 alone), and the low-level FAPs are
computed from exactly that blend.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fap import viseme_faps
from .phonetics import SILENCE, split_diphthong, viseme_of
from .speech import Timed

BLEND_MAX = 63
BILABIAL = 1  # viseme of /p b m/: its closure must be seen
#: A pause longer than this holds the neutral face until shortly before the next phoneme.
HOLD_PAUSE = 0.25
REOPEN_LEAD = 0.12


@dataclass(frozen=True)
class Key:
    time: float
    viseme: int
    pinned: bool = False  # on the frame grid; never dropped when keys collide


@dataclass(frozen=True)
class Frame:
    index: int
    time: float
    viseme_select1: int
    viseme_select2: int
    viseme_blend: int
    faps: np.ndarray  # low-level FAP vector (index = FAP number), integer FAPU


def frame_count(duration: float, fps: float) -> int:
    """Frames covering the audio: the video's duration is within half a frame of it."""
    return max(1, round(duration * fps))


def keyframes(timeline: tuple[Timed, ...], fps: float) -> list[Key]:
    keys: list[Key] = [Key(0.0, 0)]
    for seg in timeline:
        if seg.symbol == SILENCE:
            keys.append(Key(seg.start, 0))
            if seg.end - seg.start > HOLD_PAUSE:
                keys.append(Key(seg.end - REOPEN_LEAD, 0))
            continue
        for sym, start, end in split_diphthong(seg.symbol, seg.start, seg.end):
            v = viseme_of(sym)
            if v == BILABIAL:
                closed = _closure_frame_time(start, end, fps)
                keys.append(Key(closed, v, pinned=True))
                release = end - 0.5 / fps  # lips stay shut until the plosive release
                if release > closed + 1e-9:
                    keys.append(Key(release, v))
            else:
                keys.append(Key(start, v))
    if timeline:
        keys.append(Key(timeline[-1].end, 0))
    return _monotonic(keys)


def _closure_frame_time(start: float, end: float, fps: float) -> float:
    """The first frame time inside [start, end), or the frame nearest its middle when the
    phoneme is shorter than a frame: the closure lands on a frame and is drawn."""
    first = np.ceil(start * fps - 1e-9) / fps
    if first < end:
        return float(first)
    return float(round((start + end) / 2 * fps) / fps)


def _monotonic(keys: list[Key]) -> list[Key]:
    """Keys in time order, strictly increasing; where keys collide the pinned one stays."""
    kept: list[Key] = []
    for key in keys:
        while kept and kept[-1].time >= key.time - 1e-9:
            if kept[-1].pinned and not key.pinned:
                break
            kept.pop()
        else:
            kept.append(key)
    return kept


def tween(keys: list[Key], fps: float, n_frames: int) -> list[Frame]:
    """Eq. 1 between consecutive keyframes, sampled at t = frame / fps."""
    table = viseme_faps()
    times = np.array([k.time for k in keys])
    frames = []
    for f in range(n_frames):
        t = f / fps
        i = int(np.searchsorted(times, t, side="right")) - 1
        i = min(max(i, 0), len(keys) - 1)
        a = keys[i]
        b = keys[i + 1] if i + 1 < len(keys) else a
        span = b.time - a.time
        alpha = 0.0 if span <= 0 else min(max((t - a.time) / span, 0.0), 1.0)
        blend = int(round(BLEND_MAX * (1.0 - alpha)))
        if a.viseme == b.viseme or blend == BLEND_MAX:
            v1, v2, blend = a.viseme, a.viseme, BLEND_MAX
        elif blend == 0:
            v1, v2, blend = b.viseme, b.viseme, BLEND_MAX
        else:
            v1, v2 = a.viseme, b.viseme
        w = blend / BLEND_MAX
        faps = np.rint(w * table[v1] + (1 - w) * table[v2])
        frames.append(Frame(f, t, v1, v2, blend, faps))
    return frames


def animate(timeline: tuple[Timed, ...], duration: float, fps: float) -> list[Frame]:
    return tween(keyframes(timeline, fps), fps, frame_count(duration, fps))
