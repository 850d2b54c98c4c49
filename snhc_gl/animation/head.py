"""The head's angles and the eyes' gaze at any instant of a performance, from its planned
gestures (core/gestures.py): the head is the sum of its gestures (raised-cosine bumps) and
the sway (three sines an axis, periods 5.3-14.7 s at phases and scales drawn from the
performance's seed: quasi-periodic, never a visible loop) whose amplitude falls to 40% in
pauses (the head returns toward centre) and fades in and out over the utterance's first and
last second (EDGE_FADE: parts of a long text meet with the head centred); the FAP limits
clamp it to MAX_HEAD degrees. A saccade takes main-sequence time, 25 ms + 2.4 ms a degree
(Lee, Badler and Badler 2002). The eyeballs turn by the gaze less the head's turn, so eyes
on the viewer stay on the viewer as the head moves.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from ..core.fap import Fap, model_limits
from ..core.gestures import speech_pauses
from ..core.performance import Gestures, Timed

AU_PER_DEGREE = math.pi / 180 * 1e5  # FAPs 23-26 and 48-50 are in 1e-5 rad
HEAD_FAPS = (Fap.HEAD_PITCH, Fap.HEAD_YAW, Fap.HEAD_ROLL)
#: The largest head angles drawn (degrees; the model's FAP limits, assets/fap_influence.json):
#: small enough for a 2-D warp of a photo to stay believable.
MAX_HEAD = dict(zip(("pitch", "yaw", "roll"),
                    (float(round(model_limits()[1][f] / AU_PER_DEGREE, 1)) for f in HEAD_FAPS)))
#: The gaze (yaw, pitch) from the viewer: the (left) eyeball's turn plus the head's.
GAZE_FAPS = ((Fap.YAW_L_EYEBALL, Fap.HEAD_YAW), (Fap.PITCH_L_EYEBALL, Fap.HEAD_PITCH))
PAUSE_SWAY = 0.4  # the sway's share in a pause
EDGE_FADE = 1.0  # s: the sway fades in from the utterance's start, out to its end


def saccade_seconds(degrees: float) -> float:
    """How long a saccade of this amplitude takes (the main sequence)."""
    return 0.025 + 0.0024 * degrees


def _bump(u: float) -> float:
    return math.sin(math.pi * u) ** 2 if 0.0 < u < 1.0 else 0.0


class HeadAndEyes:
    """The head's and the eyes' FAPs of one performance at any instant."""

    _PERIODS = (5.3, 8.9, 14.7)
    _WEIGHTS = (0.5, 0.33, 0.22)
    _AXES = (1.0, 1.0, 0.6)  # pitch, yaw, roll shares of the sway

    def __init__(self, gestures: Gestures, timeline: tuple[Timed, ...]):
        self.nods = sorted(gestures.nods, key=lambda n: n.start)
        self._nod_starts = [n.start for n in self.nods]
        self._longest = max((n.length for n in self.nods), default=0.0)
        self.saccades = sorted(gestures.saccades, key=lambda s: s.time)
        self._times = [s.time for s in self.saccades]
        self.sway, self.eyes = gestures.sway, gestures.gaze
        self.pauses = speech_pauses(timeline)
        # (streams before format 4 planned no fade: their utterances play as they did)
        self.end = timeline[-1].end if timeline and gestures.seamless else None
        if self.sway is not None:
            rng = np.random.default_rng([self.sway.seed, 5])
            self._phases = rng.uniform(0, 2 * math.pi, (3, 3))
            self._scales = rng.uniform(0.85, 1.15, (3, 3))

    def _sway_share(self, t: float) -> float:
        """1 while speaking, PAUSE_SWAY inside a pause, eased over 0.4 s at its edges; from
        0 at the utterance's start and to 0 at its end, over EDGE_FADE (a text's parts meet
        with the head centred)."""
        share = 1.0
        if self.end is not None:
            edge = min(max(min(t, self.end - t) / EDGE_FADE, 0.0), 1.0)
            share = edge * edge * (3 - 2 * edge)
        for a, b in self.pauses:
            if a - 0.4 < t < b + 0.4:
                inside = min(1.0, (t - a) / 0.4 + 1, (b - t) / 0.4 + 1)
                inside = min(max(inside, 0.0), 1.0)
                depth = min(1.0, (b - a) / 0.8)
                share = min(share, 1.0 - (1.0 - PAUSE_SWAY) * depth * inside)
        return share

    def head_at(self, t: float) -> tuple[float, float, float]:
        """(pitch, yaw, roll) degrees at t."""
        angles = [0.0, 0.0, 0.0]
        if self.sway is not None and self.sway.amplitude:
            share = self.sway.amplitude * self._sway_share(t)
            for axis in range(3):
                wave = sum(w * math.sin(2 * math.pi * t / (p * k) + ph) for w, p, k, ph in zip(
                    self._WEIGHTS, self._PERIODS, self._scales[axis], self._phases[axis]))
                angles[axis] += share * self._AXES[axis] * wave
        lo = bisect.bisect_left(self._nod_starts, t - self._longest)
        hi = bisect.bisect_right(self._nod_starts, t)
        for n in self.nods[lo:hi]:
            b = _bump((t - n.start) / n.length)
            angles[0] += b * n.pitch
            angles[1] += b * n.yaw
            angles[2] += b * n.roll
        return angles[0], angles[1], angles[2]

    def gaze_at(self, t: float) -> tuple[float, float]:
        """(yaw, pitch) degrees from the viewer at t."""
        i = bisect.bisect_right(self._times, t) - 1
        if i < 0:
            return 0.0, 0.0
        s = self.saccades[i]
        before = (self.saccades[i - 1].yaw, self.saccades[i - 1].pitch) if i else (0.0, 0.0)
        span = saccade_seconds(math.hypot(s.yaw - before[0], s.pitch - before[1]))
        u = min((t - s.time) / span, 1.0)
        ease = u * u * u * (10 - 15 * u + 6 * u * u)  # minimum jerk
        return (before[0] + (s.yaw - before[0]) * ease, before[1] + (s.pitch - before[1]) * ease)

    def faps_at(self, t: float) -> dict[int, float]:
        """FAPs 48-50 (the head) and 23-26 (the eyeballs: the gaze less the head's turn;
        none when the gestures' gaze is "none", the eyes fixed in the head)."""
        pitch, yaw, roll = self.head_at(t)
        out = {Fap.HEAD_PITCH: pitch, Fap.HEAD_YAW: yaw, Fap.HEAD_ROLL: roll}
        if self.eyes != "none":
            g_yaw, g_pitch = self.gaze_at(t)
            for f in (Fap.YAW_L_EYEBALL, Fap.YAW_R_EYEBALL):
                out[f] = g_yaw - yaw
            for f in (Fap.PITCH_L_EYEBALL, Fap.PITCH_R_EYEBALL):
                out[f] = g_pitch - pitch
        return {k: v * AU_PER_DEGREE for k, v in out.items()}


