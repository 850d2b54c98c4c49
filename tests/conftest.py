"""Shared fixtures and helpers: one real `say` run whose MP4, frames and trace several tests
read; the loudness match of two recordings; the mouth's opening over frames."""

import json
from pathlib import Path

import numpy as np
import pytest

from snhc_gl import pipeline
from snhc_gl.engine import SayOptions
from snhc_gl.engine.request import Targets

SENTENCE = "Bob put my map on the car, so who knew the old blue boat?"


@pytest.fixture(scope="session")
def said(tmp_path_factory):
    out = tmp_path_factory.mktemp("say")
    opts = SayOptions(seed=7, targets=Targets(output=out / "talk.mp4", trace=out / "trace.json", frames=out / "frames", wav=out / "talk.wav"))
    result = pipeline.say(SENTENCE, opts)
    trace = json.loads((out / "trace.json").read_text())
    return {"dir": out, "result": result, "trace": trace, "opts": opts}


def frames_of(folder: Path):
    import numpy as np
    from PIL import Image
    return [np.asarray(Image.open(f)) for f in sorted(folder.glob("frame_*.png"))]


def envelope_match(a, b, per=735):
    """Correlation of two recordings' loudness, frame by frame (Opus keeps the sound, not
    the waveform's phase)."""
    n = min(len(a), len(b)) // per
    ea, eb = (np.sqrt((x[:n * per].astype(float).reshape(n, per) ** 2).mean(1)) for x in (a, b))
    return float(np.corrcoef(ea, eb)[0, 1])


def mouth_opening(frames, face=None):
    """The inner lips' gap (mid-lip feature points 2.2 and 2.3, pixels) of each frame."""
    from snhc_gl.face.model import default_face
    face = face or default_face()
    top, low = face.index["2.2"], face.index["2.3"]
    return np.array([face.deform(f.faps)[low, 1] - face.deform(f.faps)[top, 1] for f in frames])
