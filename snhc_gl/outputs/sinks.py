"""The sinks a run feeds: the video, PNG frames, the WAV, the trace, the .fap file and the
cue exports, each a `Sink` that the frame loop (engine/frame_loop.py) drives:

    start(placement)             once, before the first frame
    frame(frame, image, points)  every frame: what was drawn, the picture (None unless a
                                 sink `draws`), the feature points in output pixels
    finish()                     after the last frame: write what is left
    abort()                      the run failed: stop what is running (an encoder)

Each writes only temporary files that the run's `Outputs` publishes together. `Take` is what
the sinks know of the run besides its frames: the audio, the phonemes, where it came from.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Protocol

import numpy as np

from ..animation import animate
from ..animation.head import AU_PER_DEGREE, GAZE_FAPS, HEAD_FAPS
from ..core.files import Outputs
from ..core.performance import Timed
from ..core.gestures import carries_loudness
from ..core.phonetics import SILENCE, ipa_of, shown, split_diphthong, viseme_of
from ..core.tokens import Mark, Prosody
from ..render import Placement
from . import exporters
from .video import FRAME_NAME, PNG_FRAMES, PNG_FRAMES_ALPHA, VideoWriter, container_of


class Sink(Protocol):
    draws: bool  # whether it needs the picture: a run whose sinks do not renders none

    def start(self, placement: Placement) -> None: ...

    def frame(self, fr: animate.Frame, image: np.ndarray, points: np.ndarray) -> None: ...

    def finish(self) -> None: ...

    def abort(self) -> None: ...


@dataclass(frozen=True)
class Take:
    """One run's audio and timeline, as the sinks need them."""

    fps: float
    duration: float
    seed: int = 0
    audio: Path | None = None  # the speech, a WAV file (written before playing starts)
    phonemes: list[dict] = field(default_factory=list)  # the trace's phoneme entries
    marks: list[dict] = field(default_factory=list)  # the trace's marks and prosody changes
    cues: exporters.Cues | None = None  # for the cue exports (what `say` spoke)
    frame_count: int = 0
    timing: str = "synthesis"  # where the phoneme times came from (performance.timing)
    language: str = "en-us"  # performance.language
    voice: str | None = None  # who spoke (voices.py's name); None: nobody synthesised it


@dataclass(frozen=True)
class OutputKind:
    """One kind of output `say` writes, named once: its Targets field and option, its help,
    and the file a batch job writes for it ("" where a job writes none; {id}, {format})."""

    field: str
    flag: str
    help: str
    job: str = ""

    @property
    def option(self) -> str:
        return "--" + self.field.replace("_", "-")


#: Every output `say` writes. The parser's options, Targets, the check that one was asked
#: for and batch's file names come from here (the exports' file endings: exporters.OPTIONS).
OUTPUT_KINDS = (
    OutputKind("output", "-o OUT.mp4", "the video to write: .mp4, .mov, .mkv, .webm (VP9) or "
               ".gif", "{id}.mp4"),
    OutputKind("frames", "--frames DIR", "also write every frame as PNG into this folder"),
    OutputKind("wav", "--wav", "also write the speech as a WAV file", "{id}.wav"),
    OutputKind("trace", "--trace", "write what was drawn, frame by frame, as JSON",
               "{id}.json"),
    OutputKind("fap", "--fap", "also write the animation as an MPEG-4 .fap file", "{id}.fap"),
    OutputKind("cues", "--cues", "Rhubarb Lip Sync mouth cues: OUT.tsv, OUT.json or OUT.dat "
               "(Moho)", "{id}.cues.{format}"),
    OutputKind("speech_marks", "--speech-marks", "Amazon Polly speech marks (word and viseme "
               "events): OUT.jsonl", "{id}.marks.jsonl"),
    OutputKind("visemes", "--visemes", "per-frame weights of the 15 Oculus/OpenXR visemes: "
               "OUT.csv", "{id}.visemes.csv"),
    OutputKind("subtitles", "--subtitles", "subtitles, the words as the text writes them: "
               "OUT.vtt (WebVTT) or OUT.srt", "{id}.vtt"),
    OutputKind("stream", "--stream", "also write the clip as a parameter stream, OUT.snhc "
               "(what encode writes, from the same performance)", "{id}.snhc"),
)
OUTPUTS = {kind.field: kind for kind in OUTPUT_KINDS}


@dataclass(frozen=True)
class Targets:
    """Where a run's outputs go (None: not written); one field per OUTPUT_KINDS entry."""

    output: Path | None = None  # the video: MP4, WebM, GIF, ... by its ending (outputs/video.py)
    frames: Path | None = None  # a new folder of PNG frames
    wav: Path | None = None
    trace: Path | None = None
    fap: Path | None = None
    fap_fps: float | None = None  # the .fap file's frame rate (default: the video's)
    quality: str = "normal"  # the video encoder's speed and quality (video.QUALITY)
    cues: Path | None = None  # Rhubarb cues: .tsv, .json or .dat
    speech_marks: Path | None = None  # Amazon Polly speech marks: .jsonl
    visemes: Path | None = None  # Oculus/OpenXR viseme weights per frame: .csv
    subtitles: Path | None = None  # the words as the text writes them: .vtt or .srt
    stream: Path | None = None  # the parameter stream of the same performances: .snhc
    keep: tuple[Path, ...] = ()  # the files the run reads: no output may replace one

    def exports(self) -> list[tuple[Path, tuple[str, ...]]]:
        """The cue exports asked for, each with the file endings it writes."""
        return [(Path(getattr(self, name)), endings)
                for name, endings in exporters.OPTIONS.items()
                if getattr(self, name) is not None]


class VideoSink:
    draws = True

    def __init__(self, outputs: Outputs, target: Path, size, take: Take, alpha: bool,
                 quality: str = "normal"):
        self._writer = VideoWriter(outputs.file(target, target.suffix or ".mp4"),
                                   container_of(target, alpha, quality), size, take.fps,
                                   take.audio)

    def start(self, placement: Placement) -> None:
        pass

    def frame(self, fr: animate.Frame, image: np.ndarray, points: np.ndarray) -> None:
        self._writer.write(image)

    def finish(self) -> None:
        self._writer.close()

    def abort(self) -> None:
        self._writer.abort()


class FramesSink(VideoSink):
    """Every frame as a numbered PNG in a new folder."""

    def __init__(self, outputs: Outputs, target: Path, size, take: Take, alpha: bool):
        folder = str(outputs.folder(target)).replace("%", "%%")  # ffmpeg's pattern, escaped
        self._writer = VideoWriter(Path(folder) / FRAME_NAME,
                                   PNG_FRAMES_ALPHA if alpha else PNG_FRAMES, size, take.fps,
                                   None)


class TraceSink:
    """The machine-readable truth of what was drawn (README: The trace), written a frame at
    a time: the settings and phonemes first, then each frame as it is drawn."""

    draws = False

    def __init__(self, outputs: Outputs, target: Path, face, take: Take):
        self._path = outputs.file(target)
        self._face, self._take = face, take

    def start(self, placement: Placement) -> None:
        p, take = placement, self._take
        head = {
            "fps": take.fps,
            "size": list(p.out_size),
            "seed": take.seed,
            "audio_seconds": round(take.duration, 6),
            "timing": take.timing,
            "language": take.language,
            "voice": take.voice,
            "frame_count": take.frame_count,
            "fapu": {k: round(v * p.scale, 3) for k, v in self._face.fapu.as_dict().items()},
            "phonemes": take.phonemes,
            "marks": take.marks,
        }
        self._out = open(self._path, "w", encoding="utf-8")
        self._out.write(_json(head)[:-1] + ',"frames":[')
        self._first = True

    def frame(self, fr: animate.Frame, image: np.ndarray, points: np.ndarray) -> None:
        face = self._face
        gap = [float(face.point(lower, points)[1] - face.point(upper, points)[1])
               for upper, lower in (("3.1", "3.3"), ("3.2", "3.4"))]
        self._out.write(("" if self._first else ",") + _json({
            "time": round(fr.time, 6),
            "viseme_select1": fr.viseme.viseme_select1,
            "viseme_select2": fr.viseme.viseme_select2,
            "viseme_blend": fr.viseme.viseme_blend,
            "expression_select": fr.expression.select,
            "expression_intensity": fr.expression.intensity,
            "expression_select2": fr.expression2.select,
            "expression_intensity2": fr.expression2.intensity,
            "blink": round(fr.blink, 4),
            "brow_raise": round(fr.brow, 4),
            "eyelid_gap": [round(g, 3) for g in gap],
            "head": [round(float(fr.faps[n]) / AU_PER_DEGREE, 3) for n in HEAD_FAPS],
            "gaze": [round(float(fr.faps[e] + fr.faps[h]) / AU_PER_DEGREE, 3)
                     for e, h in GAZE_FAPS],
            "points": face.feature_points(points),
            **({"mouth_shape": fr.shape} if face.mouths is not None else {}),
        }))
        self._first = False

    def finish(self) -> None:
        self._out.write("]}")
        self._out.close()

    def abort(self) -> None:
        if hasattr(self, "_out"):
            self._out.close()


def _json(data) -> str:
    return json.dumps(data, separators=(",", ":"))


class WavSink:
    draws = False

    def __init__(self, outputs: Outputs, target: Path, take: Take):
        self._path, self._take = outputs.file(target, ".wav"), take

    def start(self, placement: Placement) -> None:
        pass

    def frame(self, fr: animate.Frame, image: np.ndarray, points: np.ndarray) -> None:
        pass

    def finish(self) -> None:
        shutil.copyfile(self._take.audio, self._path)

    def abort(self) -> None:
        pass  # nothing runs: Outputs removes the file


class FramesKept:
    """A sink that needs every frame at the end (the .fap file, the cue exports)."""

    draws = False

    def start(self, placement: Placement) -> None:
        self.frames: list[animate.Frame] = []

    def frame(self, fr: animate.Frame, image: np.ndarray, points: np.ndarray) -> None:
        self.frames.append(fr)

    def abort(self) -> None:
        pass


class FapSink(FramesKept):
    def __init__(self, outputs: Outputs, target: Path, take: Take, fps: float):
        self._path, self._take, self._fps = outputs.file(target), take, fps

    def finish(self) -> None:
        from . import fapfile, fapframes
        stream = fapframes.from_frames(self.frames, self._take.fps, self._take.duration,
                                       self._fps)
        self._path.write_text(fapfile.write(stream), encoding="utf-8")


class CueSink(FramesKept):
    def __init__(self, outputs: Outputs, target: Path, take: Take):
        self._target, self._path, self._take = target, outputs.file(target), take

    def finish(self) -> None:
        cues = self._take.cues
        frames = [(f.time, f.viseme.viseme_select1, f.viseme.viseme_select2,
                   f.viseme.viseme_blend) for f in self.frames]
        text = exporters.render(replace(cues, frames=frames), self._target.suffix.lower())
        self._path.write_text(text, encoding="utf-8")


def sinks_for(targets: Targets, outputs: Outputs, stage, take: Take):
    """The sinks `targets` asks for, opened one by one in the order they are fed, for the
    frames `stage` (frame_loop.Stage) draws."""
    face, size = stage.face, stage.size
    if targets.output is not None:
        yield VideoSink(outputs, Path(targets.output), size, take, stage.alpha,
                        targets.quality)
    if targets.frames is not None:
        yield FramesSink(outputs, Path(targets.frames), size, take, stage.alpha)
    if targets.trace is not None:
        yield TraceSink(outputs, Path(targets.trace), face, take)
    if targets.wav is not None and take.audio is not None:
        yield WavSink(outputs, Path(targets.wav), take)
    if targets.fap is not None:
        yield FapSink(outputs, Path(targets.fap), take, targets.fap_fps or take.fps)
    if take.cues is not None:
        for target, _ in targets.exports():
            yield CueSink(outputs, target, take)


def phoneme_entries(timeline: tuple[Timed, ...], loudness: tuple[int, ...] = ()) -> list[dict]:
    """The trace's phoneme list: diphthongs as their two parts, each with its viseme; each
    phoneme's symbol (Table 1 in US English, IPA in other languages) and its IPA; each
    vowel's loudness (dB from the utterance's median vowel) where it was measured."""
    out = []
    for k, seg in enumerate(timeline):
        if seg.symbol == SILENCE:
            out.append({"symbol": SILENCE, "ipa": "", "viseme": 0, "start": round(seg.start, 6),
                        "end": round(seg.end, 6), "word": ""})
            continue
        parts = split_diphthong(seg.symbol, seg.start, seg.end)
        for part, start, end in parts:
            entry = {"symbol": shown(seg.symbol), "ipa": ipa_of(seg.symbol),
                     "viseme": viseme_of(part), "start": round(start, 6),
                     "end": round(end, 6), "word": seg.word, "stress": seg.stress}
            if len(parts) > 1:
                entry["part"] = shown(part)
            if k < len(loudness) and carries_loudness(seg.symbol):
                entry["loudness"] = loudness[k]
            out.append(entry)
    return out


def mark_entry(tok: Mark | Prosody) -> dict:
    """A mark's or a prosody change's entry in the trace (its time beside it)."""
    if isinstance(tok, Mark):
        return {"mark": tok.name}
    return {"prosody": {"rate": tok.rate, "pitch": tok.pitch, "volume": tok.volume,
                        "range": tok.range, "emphasis": tok.emphasis}}
