"""The frame grid: every rule that depends on the frame rate. A performance has no frame
rate (its times are seconds on the millisecond grid); a frame rate enters where frames are
taken, and only through these functions: how many frames cover a duration, when frame k
is, which frame shows an instant, where a must-hit pose (a bilabial closure, a shut eye)
lands so that a frame draws it. Elsewhere a rate is only carried (the take, the trace, the
.fap and stream headers, the video's -r)."""

from __future__ import annotations

import math

#: Below one part in a billion of a frame, an instant is on the frame (float rounding).
_ON_FRAME = 1e-9


def frame_count(duration: float, fps: float) -> int:
    """Frames covering the audio: the video's duration is within half a frame of it."""
    return max(1, round(duration * fps))


def frames_holding(duration: float, fps: float) -> int:
    """Whole frames that hold all of `duration` (a part of a take, the next one starting on
    a frame)."""
    return math.ceil(duration * fps - _ON_FRAME)


def time_of(k: int, fps: float) -> float:
    """When frame k is drawn."""
    return k / fps


def samples_until(k: int, fps: float, rate: int) -> int:
    """Audio samples at `rate` before frame k."""
    return round(k / fps * rate)


def frame_showing(t: float, fps: float) -> int:
    """The frame (from 0) on screen at instant t."""
    return math.floor(fps * t + _ON_FRAME)


def on_a_frame(start: float, end: float, fps: float) -> float:
    """The first frame time inside [start, end), or the frame nearest its middle when the
    span is shorter than a frame: a pose keyed there is drawn."""
    first = math.ceil(start * fps - _ON_FRAME) / fps
    if first < end:
        return float(first)
    return float(round((start + end) / 2 * fps) / fps)


def half_frame(fps: float) -> float:
    return 0.5 / fps


def closure(start: float, end: float, fps: float | None) -> tuple[float, float]:
    """When a bilabial in [start, end) shuts the lips and until when it holds them: from a
    frame inside it (on_a_frame) to half a frame before its release, so that a frame draws
    it however short it is; without a frame rate, its onset to its release."""
    if not fps:
        return start, end
    return on_a_frame(start, end, fps), end - half_frame(fps)


def whole_frame(fps: float) -> float:
    """The shortest hold that every sampling at `fps` draws at least once."""
    return 1.0 / fps + 1e-3


def position_at(k: int, fps: float, out_fps: float) -> float:
    """Frame k of a rate `out_fps` on the grid of `fps` (resampling)."""
    return k * fps / out_fps
