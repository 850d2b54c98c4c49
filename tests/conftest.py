"""Shared fixtures and helpers: one real `say` run whose MP4, frames and trace several tests
read; the test sentence; the CLI in a process of its own and its one-line errors; the PSNR
of two pictures; the loudness match of two recordings; the mouth's opening over frames; a
Dask scheduler and workers started as processes."""

import contextlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from snhc_gl import pipeline
from snhc_gl.engine import SayOptions
from snhc_gl.engine.request import Targets

# The suite speaks with espeak-ng's default voice (SNHC_GL_VOICE, the default when none is
# named): fast and the same on every machine. The natural default (Piper's joe where it is
# installed) has its own tests (test_natural_voice.py), which lift this.
os.environ["SNHC_GL_VOICE"] = "espeak"

SENTENCE = "Bob put my map on the car, so who knew the old blue boat?"
CLI = [sys.executable, "-m", "snhc_gl.app.cli"]


def cli(*args, timeout=300, **kw) -> subprocess.CompletedProcess:
    """snhc-gl in a process of its own (where the process is what is tested: its exit
    status, its stderr, a signal), text in and out."""
    return subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, **kw)


def one_line(r, code=2, warnings=False) -> str:
    """The one line a failed command printed (no traceback), after asserting it;
    `warnings`: lines that are warnings may come before it."""
    lines = r.stderr.strip().splitlines()
    said = [ln for ln in lines if not (warnings and "warning" in ln)]
    assert r.returncode == code and "Traceback" not in r.stderr and len(said) == 1, r.stderr
    return lines[-1]


def psnr(a, b) -> float:
    """Peak signal-to-noise ratio of two 8-bit pictures (their colour channels), dB;
    infinite for equal ones."""
    a, b = (x[..., :3] if x.ndim == 3 else x for x in (np.asarray(a), np.asarray(b)))
    mse = np.mean((a.astype(float) - b.astype(float)) ** 2)
    return float("inf") if mse == 0 else float(10 * np.log10(255 ** 2 / mse))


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


@contextlib.contextmanager
def dask_cluster(folder: Path, workers: int):
    """A Dask scheduler and `workers` workers, each its own process with its own scratch
    folder under `folder`: (the scheduler's address, the processes, the scratch folders)."""
    def start(*args, env=None):
        return subprocess.Popen([sys.executable, "-m", *args], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, env=env)
    info = folder / "scheduler.json"
    procs = [start("distributed.cli.dask_scheduler", "--scheduler-file", str(info),
                   "--port", "0", "--host", "127.0.0.1", "--no-dashboard")]
    try:
        deadline = time.time() + 60
        while not info.exists():
            assert time.time() < deadline and procs[0].poll() is None, "no scheduler"
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        scratch = []
        for k in range(workers):
            own = folder / f"worker{k}"
            own.mkdir()
            scratch.append(own)
            env = {**os.environ, "TMPDIR": str(own), "HOME": str(own)}
            procs.append(start("distributed.cli.dask_worker", address, "--nthreads", "1",
                               "--no-nanny", "--no-dashboard", "--local-directory", str(own),
                               env=env))
        from distributed import Client
        with Client(address, timeout=60) as c:
            c.wait_for_workers(workers, timeout=60)
        yield address, procs, scratch
    finally:
        for p in procs:
            p.kill()
            p.wait()
