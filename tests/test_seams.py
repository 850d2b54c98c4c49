"""Long texts without a seam (issue 39): a text is spoken in parts (performances.parts), and
where one part ends and the next begins nothing may jump. The visible motion of each frame
(the mean distance its vertices, eyes and scene layer moved since the frame before, in
photo pixels) at every part boundary of a two-minute text (cut into parts of 60 words
rather than 150, for more boundaries) is no more than the median of
the frames around it (before the parts met with the head centred, the eyes on the viewer
and the mouth at rest, a boundary moved 2.5-4.5 times that median)."""

from pathlib import Path

import numpy as np
import pytest

from snhc_gl.animation import animate
from snhc_gl.engine import performances
from snhc_gl.face.model import default_face
from snhc_gl.render import FrameGeometry

FIXTURES = Path(__file__).parent / "fixtures"
NEAR = 60  # frames either side that a boundary is compared with


def long_text() -> str:
    texts = [(FIXTURES / n).read_text() for n in ("lighthouse.txt",
                                                  "sense_and_sensibility_0880.txt",
                                                  "sense_and_sensibility_0930.txt")]
    return " ".join(" ".join(t.split()) for t in texts)


@pytest.mark.long
def test_every_part_boundary_of_a_long_text_is_as_smooth_as_its_neighbours(monkeypatch):
    monkeypatch.setattr(performances, "PART_WORDS", 60)  # two minutes in seven parts
    face = default_face()
    motion, boundaries, seconds = [], [], 0.0
    last = None
    for perf in performances.parts(long_text(), seed=4):
        frames = animate.animate(perf.timeline, perf.duration, 30, perf.gestures)
        boundaries.append(len(motion))
        seconds += perf.duration
        for f in frames:
            g = FrameGeometry.of(face, f.faps)
            points = np.concatenate([g.vertices, g.scene, g.eyes.centres])
            motion.append(0.0 if last is None else float(np.linalg.norm(points - last, axis=1)
                                                          .mean()))
            last = points
    assert seconds > 100 and len(boundaries) >= 5
    motion = np.array(motion)
    for b in boundaries[1:]:
        around = np.concatenate([motion[b - NEAR:b - 1], motion[b + 1:b + NEAR]])
        assert motion[b] <= np.median(around), (b, motion[b], np.median(around))
