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

import itertools
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .. import ttp
from ..animation import animate, sampling
from ..core.performance import Performance, token_times, word_starts
from ..outputs import exporters
from ..outputs.sinks import Take, mark_entry, phoneme_entries
from ..outputs.video import wav_writer
from .performances import fit_length


@dataclass(frozen=True)
class Part:
    """A performance without its audio (that is in the take's WAV), placed in the take."""

    performance: Performance
    offset: float  # seconds into the take
    first_frame: int
    frame_count: int


def take_of(performances: Iterable[Performance], fps: float, wav: Path,
            text: str | None = None, sound_file: str = "") -> tuple[Take, list[Part]]:
    """The take of `performances` (prepared as they are iterated): their audio into `wav`,
    the trace's phoneme entries, and cues when `text` is given (what `say` spoke, for the
    cue exports)."""
    perfs = iter(performances)
    first = next(perfs)
    second = next(perfs, None)
    several = second is not None
    parts: list[Part] = []
    frames = samples = 0
    rate = first.sample_rate
    with wav_writer(wav, rate) as out:
        for perf in itertools.chain((first,), (second,) if several else (), perfs):
            n = sampling.frame_count(perf.duration, fps)
            audio = perf.audio
            if several:  # whole frames for its audio, the next one starting on a frame
                n = max(n, sampling.frames_holding(perf.duration, fps))
                audio = fit_length(audio, sampling.samples_until(frames + n, fps, rate) - samples)
            out.writeframes(np.asarray(audio, "<i2").tobytes())
            parts.append(Part(replace(perf, audio=None), sampling.time_of(frames, fps), frames, n))
            frames += n
            samples += len(audio)
    duration = samples / rate
    phonemes = [{**e, "start": round(e["start"] + p.offset, 6),
                 "end": round(e["end"] + p.offset, 6)}
                for p in parts for e in phoneme_entries(p.performance.timeline,
                                                         p.performance.gestures.loudness or ())]
    marks = [{"time": round(p.offset + when, 6), **mark_entry(tok)} for p in parts
             for tok, when in token_times(p.performance.tokens, p.performance.timeline)
             if isinstance(tok, (ttp.Mark, ttp.Prosody))]
    cues = _cues(parts, text, fps, duration, sound_file, marks) if text is not None else None
    return Take(fps, duration, first.seed, wav, phonemes, marks, cues, frames, first.timing,
                first.language, (first.voice or "espeak") if first.timing == "synthesis"
                else None), parts


def frames(parts: list[Part], fps: float) -> Iterator[animate.Frame]:
    """Every frame of the take, each part's sampled when the loop reaches it."""
    for p in parts:
        perf = p.performance
        own = animate.animate(perf.timeline, perf.duration, fps, perf.gestures)
        own += [own[-1]] * (p.frame_count - len(own))
        for k, f in enumerate(own):
            yield replace(f, index=p.first_frame + k, time=p.offset + sampling.time_of(k, fps))


def _cues(parts: list[Part], text: str, fps: float, duration: float,
          sound_file: str, marks: list[dict]) -> exporters.Cues:
    words, phonemes = [], []
    for p in parts:
        perf = p.performance
        starts = word_starts(perf.timeline)
        words += [(w.text, w.origin or w.text, p.offset + starts.get(i, 0.0))
                  for i, w in enumerate(ttp.words_of(perf.tokens))]
        phonemes += [(s.symbol, p.offset + s.start, p.offset + s.end) for s in perf.timeline]
    return exporters.Cues(text=text, words=words, phonemes=phonemes, frames=[], fps=fps,
                          duration=duration, sound_file=sound_file,
                          marks=[(m["mark"], m["time"]) for m in marks if "mark" in m])
