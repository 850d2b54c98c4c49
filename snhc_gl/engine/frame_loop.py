"""The one frame loop: every command that draws frames (say, decode, receive, render) plays
its frames through here into its sinks (sinks.py).

A `Stage` is what frames are drawn with: the face, the output size, a maker of the renderer
(made when playing starts, closed when it ends) and the drawing's style (a gain on the
face's FAPs, poses on twos: `styled`). `play` deforms the face by each
frame's FAPs, renders it, and hands every sink the frame, the picture and the feature
points in output pixels; all outputs are published together when every sink has finished.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, replace

import numpy as np

from ..animation import animate, sampling
from ..animation.head import GAZE_FAPS, HEAD_FAPS
from ..core.fap import N_FAPS, constrain
from ..core.files import Outputs
from ..face.model import Face
from ..outputs import exporters
from ..outputs.sinks import Take, Targets, sinks_for
from ..render import FrameGeometry, Renderer
from ..render.captions import Captions

#: progress(frames done, frames in all, seconds of video done, seconds spent)
Progress = Callable[[int, int, float, float], None]


@dataclass(frozen=True)
class Stage:
    face: Face
    size: tuple[int, int]
    make: Callable[[], Renderer]
    alpha: bool = False  # the frames' alpha is a matte (the head drawn onto nothing)
    on_twos: bool = False  # each pose held for two frames (a cartoon's habit)
    gain: float = 1.0  # the face's own FAPs (mouth, expression, lids, brows) scaled by it
    caption: str | None = None  # a lower third drawn over the frames (render/captions.py)
    subtitles: bool = False  # the spoken words burned in as subtitles
    backdrop: object = None  # a video scene (render/backdrop.LoopedVideo) behind each frame


def styled(frames: Iterable[animate.Frame], stage: Stage) -> Iterator[animate.Frame]:
    """The frames as the stage draws them: the face's FAPs times its gain (the head and
    the eyes as they are), clamped; on twos, every odd frame the pose of the one before."""
    face = np.ones(N_FAPS + 1)
    face[[*HEAD_FAPS, *(f for pair in GAZE_FAPS for f in pair)]] = 0.0
    held = None
    for fr in frames:
        if stage.gain != 1.0:
            fr = replace(fr, faps=constrain(np.rint(fr.faps * (1 + (stage.gain - 1) * face))))
        if stage.on_twos and fr.index % 2 and held is not None:
            fr = replace(held, index=fr.index, time=fr.time)
        held = fr
        yield fr


def captions_of(stage: Stage, take: Take, placement) -> Captions | None:
    """What the stage draws over its frames: a lower third (kept off the face, its feature
    points as `placement` puts them), the take's subtitles."""
    if not stage.caption and not stage.subtitles:
        return None
    cues = exporters.subtitles(take.cues) if stage.subtitles and take.cues else []
    face = stage.face  # its MPEG-4 feature points, named by number (not the ring's or lids')
    points = placement.apply(face.neutral[[i for i, n in enumerate(face.names)
                                           if n[0].isdigit()]])
    return Captions(stage.size, stage.caption, cues, take.duration,
                    (*points.min(axis=0), *points.max(axis=0)))


Posed = tuple[animate.Frame, FrameGeometry, "np.ndarray | None"]


def posed(frames: Iterable[animate.Frame], stage: Stage, renderer: Renderer) -> Iterator[Posed]:
    """Each frame with its geometry and no picture (outputs that draw nothing)."""
    for fr in frames:
        yield fr, FrameGeometry.of(stage.face, fr.faps, fr.shape), None


def drawn(frames: Iterable[animate.Frame], stage: Stage, renderer: Renderer) -> Iterator[Posed]:
    """Each frame with its geometry and picture, in order, one frame ahead: a frame is
    submitted, the next one's geometry made while it is drawn, and only then is it
    collected (at 512x600 on 2 cores, 20% less time a frame than drawing in turn)."""
    ahead = None
    for fr in frames:
        geometry = FrameGeometry.of(stage.face, fr.faps, fr.shape)
        if ahead is not None:
            yield *ahead, renderer.collect()  # (its picture is used before the next submit)
        if stage.backdrop is not None:
            renderer.backdrop(stage.backdrop.at(fr.time))
        renderer.submit(geometry)
        ahead = fr, geometry
    if ahead is not None:
        yield *ahead, renderer.collect()


@dataclass(frozen=True)
class Played:
    frame_count: int
    audio_seconds: float
    render_seconds: float
    size: tuple[int, int]

    @property
    def real_time_factor(self) -> float:
        return self.audio_seconds / max(self.render_seconds, 1e-9)


def play(frames: Iterable[animate.Frame], stage: Stage, take: Take, targets: Targets,
         progress: Progress | None = None, also=()) -> Played:
    """Draw `frames` (take.frame_count of them, sampled as they are drawn) into the sinks
    `targets` names, and those `also` makes (each a function of the run's Outputs: the
    stream); nothing is published unless every frame was drawn and every sink finished."""
    started = time.perf_counter()
    frames = styled(frames, stage)
    renderer = stage.make()
    try:
        with Outputs((*targets.keep, stage.face.photo)) as outputs:
            sinks: list = []
            try:
                for sink in itertools.chain(sinks_for(targets, outputs, stage, take),
                                            (make(outputs) for make in also)):
                    sinks.append(sink)  # one at a time: a sink that fails to open aborts the rest
                for sink in sinks:
                    sink.start(renderer.placement)
                draws = any(sink.draws for sink in sinks)  # --wav, --trace alone: no pictures
                captions = captions_of(stage, take, renderer.placement) if draws else None
                for fr, geometry, image in (drawn if draws else posed)(frames, stage, renderer):
                    if captions is not None:
                        captions.apply(image, fr.time)
                    points = renderer.placement.apply(geometry.vertices)
                    for sink in sinks:
                        sink.frame(fr, image, points)
                    if progress is not None:
                        done = fr.index + 1
                        progress(done, take.frame_count, sampling.time_of(done, take.fps),
                                 time.perf_counter() - started)
                for sink in sinks:
                    sink.finish()
            except BaseException:
                for sink in sinks:
                    sink.abort()
                raise
            outputs.commit()
    finally:
        renderer.close()
        if stage.backdrop is not None:
            stage.backdrop.close()
    return Played(take.frame_count, take.duration, time.perf_counter() - started, stage.size)
