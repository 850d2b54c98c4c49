"""Shared fixtures: one real `say` run whose MP4, frames and trace several tests read."""

import json
from pathlib import Path

import pytest

from snhc_gl import pipeline
from snhc_gl.options import Targets

SENTENCE = "Bob put my map on the car, so who knew the old blue boat?"


@pytest.fixture(scope="session")
def said(tmp_path_factory):
    out = tmp_path_factory.mktemp("say")
    opts = pipeline.SayOptions(seed=7, targets=Targets(output=out / "talk.mp4", trace=out / "trace.json", frames=out / "frames", wav=out / "talk.wav"))
    result = pipeline.say(SENTENCE, opts)
    trace = json.loads((out / "trace.json").read_text())
    return {"dir": out, "result": result, "trace": trace, "opts": opts}


def frames_of(folder: Path):
    import numpy as np
    from PIL import Image
    return [np.asarray(Image.open(f)) for f in sorted(folder.glob("frame_*.png"))]
