"""One take from one or more performances, in memory that does not grow with their length.

A long text is spoken as parts (prepare.parts: sentences, about a minute each), a stream
holds utterances; either way the performances are played one after another into one video.
`take_of` writes their audio into one WAV file as each is prepared (so no audio is held),
keeps only their timelines, and `frames` samples the frames of each part lazily as the
frame loop asks for them. With several parts each one starts on a frame: its frames cover
its audio (its last frame held) and its audio is padded with silence to them, exactly as a
receiver concatenates a stream's utterances.
"""

from __future__ import annotations

import math
import wave
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from . import animate, exporters, ttp
from .performance import Performance, word_starts
from .prepare import fit_length
from .sinks import Take, phoneme_entries


@dataclass(frozen=True)
class Part:
    """A performance without its audio (that is in the take's WAV), placed in the take."""

    performance: Performance
    offset: float  # seconds into the take
    first_frame: int
    frame_count: int


def take_of(performances: Iterable[Performance], fps: float, wav: Path | None,
            text: str | None = None, sound_file: str = "") -> tuple[Take, list[Part]]:
    """The take of `performances` (prepared as they are iterated): audio into `wav` (None:
    no audio kept), the trace's phoneme entries, and cues when `text` is given (what `say`
    spoke, for the cue exports)."""
    perfs = iter(performances)
    first = next(perfs)
    second = next(perfs, None)
    several = second is not None
    parts: list[Part] = []
    frames = samples = 0
    rate = first.sample_rate
    out = _wav_writer(wav, rate)
    try:
        for perf in _chain(first, second, perfs):
            n = animate.frame_count(perf.duration, fps)
            if several:  # whole frames for its audio, the next one starting on a frame
                n = max(n, math.ceil(perf.duration * fps - 1e-9))
                end = round((frames + n) / fps * rate)
                audio = fit_length(perf.audio, end - samples)
            else:
                audio = perf.audio
            if out is not None and audio is not None:
                out.writeframes(np.asarray(audio, "<i2").tobytes())
            offset = frames / fps if several else 0.0
            parts.append(Part(replace(perf, audio=None), offset, frames, n))
            frames += n
            samples += len(audio) if audio is not None else perf.samples
    finally:
        if out is not None:
            out.close()
    duration = samples / rate
    phonemes = [{**e, "start": round(e["start"] + p.offset, 6),
                 "end": round(e["end"] + p.offset, 6)} if p.offset else e
                for p in parts for e in phoneme_entries(p.performance.timeline)]
    cues = _cues(parts, text, fps, duration, sound_file) if text is not None else None
    return Take(fps, duration, first.seed, wav, phonemes, cues, frames, first.timing), parts


def frames(parts: list[Part], fps: float) -> Iterator[animate.Frame]:
    """Every frame of the take, each part's sampled when the loop reaches it."""
    for p in parts:
        perf = p.performance
        own = animate.animate(perf.timeline, perf.duration, fps, perf.gestures)
        own += [own[-1]] * (p.frame_count - len(own))
        if p.first_frame == 0:
            yield from own
        else:
            for k, f in enumerate(own):
                yield replace(f, index=p.first_frame + k, time=p.offset + k / fps)


def _chain(first, second, rest):
    yield first
    if second is not None:
        yield second
        yield from rest


def _wav_writer(path: Path | None, rate: int):
    if path is None:
        return None
    w = wave.open(str(path), "wb")
    w.setnchannels(1)
    w.setsampwidth(2)
    w.setframerate(rate)
    return w


def _cues(parts: list[Part], text: str, fps: float, duration: float,
          sound_file: str) -> exporters.Cues:
    words, phonemes = [], []
    for p in parts:
        perf = p.performance
        starts = word_starts(perf.timeline)
        words += [(w.text, w.origin or w.text, p.offset + starts.get(i, 0.0))
                  for i, w in enumerate(ttp.words_of(perf.tokens))]
        phonemes += [(s.symbol, p.offset + s.start, p.offset + s.end) for s in perf.timeline]
    return exporters.Cues(text=text, words=words, phonemes=phonemes, frames=[], fps=fps,
                          duration=duration, sound_file=sound_file)
