"""What composing a person into a scene costs (issue 39), in one run:

* `snhc-gl say` (60 words, espeak-ng's voice, a process each, the best of three rounds
  taken in turn) into a 1024x600 scene at --place centre, against the same text rendered
  opaque at the same size;
* making a person matte (face/matte.py: the segmenter's first load included) on the
  bundled face and on the astronaut photo, in a process of its own.

    python bench/compose_bench.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
TEXT = " ".join((ROOT / "tests" / "fixtures" / "lighthouse.txt").read_text().split()[:60])
ROUNDS = 3
MATTE = """
import time, numpy as np
from snhc_gl.face import matte
from snhc_gl.face.fit import fit_photo
from snhc_gl.face.model import default_face
from snhc_gl.face.pictures import load_photo
for face in (default_face(), fit_photo('tests/fixtures/astronaut.jpg').face):
    t = time.perf_counter()
    matte.person(np.asarray(load_photo(face.photo)), face)
    print(f'{face.photo.name}: matte made in {time.perf_counter() - t:.2f} s')
"""


def say(extra: list[str], out: Path) -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "snhc_gl.app.cli", "say", TEXT, "-o", str(out),
                    "--voice", "espeak", *extra], check=True, capture_output=True,
                   env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT)
    return time.perf_counter() - t


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        scene = Path(d) / "scene.png"
        y, x = np.mgrid[0:600, 0:1024]
        Image.fromarray(np.stack([40 + x / 20, 60 + y / 12, 120 + 0 * x], -1)
                        .astype(np.uint8)).save(scene)
        kinds = {"opaque": ["--size", "1024x600"],
                 "composed": ["--background", str(scene), "--place", "centre"]}
        best: dict[str, float] = {}
        for _ in range(ROUNDS):
            for name, extra in kinds.items():
                best[name] = min(best.get(name, 1e9), say(extra, Path(d) / f"{name}.mp4"))
    for name, seconds in best.items():
        print(f"{name:9s} {seconds:6.2f} s")
    print(f"composing adds {best['composed'] / best['opaque'] - 1:+.0%} to say (goal: +15% "
          "at most)")
    subprocess.run([sys.executable, "-c", MATTE], check=True, cwd=ROOT,
                   env={**os.environ, "PYTHONPATH": str(ROOT)}, stderr=subprocess.DEVNULL)


if __name__ == "__main__":
    main()
