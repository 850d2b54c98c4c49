"""Regenerate docs/head_motion.png: one sentence's frames on the bundled face and the
astronaut with the head lively and the eyes natural; each cell labelled with its time and
the head's and the gaze's angles, and beneath it the eyes enlarged.

    python scripts/make_head_figure.py
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl import pipeline  # noqa: E402
from snhc_gl.engine import GestureOptions, Look, SayOptions, Targets  # noqa: E402
from snhc_gl.face.sources import load_face  # noqa: E402

TEXT = ("Good evening. Tonight the council met by the river, and after a long debate it "
        "voted to build a new library.")
CELL, COLS = 170, 8


def row(face_path, folder: Path) -> list[Image.Image]:
    out = folder / "f"
    pipeline.say(TEXT, SayOptions(seed=4, gestures=GestureOptions(head="lively"),
                                  look=Look(face=face_path),
                                  targets=Targets(frames=out, trace=folder / "t.json")))
    trace = json.loads((folder / "t.json").read_text())
    frames = trace["frames"]
    files = sorted(out.glob("frame_*.png"))
    ring = np.array([[p for n, p in f["points"].items() if n.startswith(("2.", "9.", "3."))]
                     for f in frames[:1]][0])
    eyes = np.array([frames[0]["points"][n] for n in ("3.12", "3.7")])
    (x0, y0), (x1, y1) = ring.min(0), ring.max(0)
    side = 3.4 * (x1 - x0)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2 - 0.08 * side
    box = tuple(int(v) for v in (cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2))
    ew = eyes[1, 0] - eyes[0, 0]
    ebox = tuple(int(v) for v in (eyes[0, 0] - 0.25 * ew, eyes[:, 1].mean() - 0.18 * ew,
                                  eyes[1, 0] + 0.25 * ew, eyes[:, 1].mean() + 0.18 * ew))
    cells = []
    picks = list(np.linspace(0, len(files) - 1, COLS).astype(int))
    away = int(np.argmax([abs(f["gaze"][0]) for f in frames]))  # the eyes' widest look
    picks[min(range(COLS), key=lambda i: abs(picks[i] - away))] = away
    for k in sorted(picks):
        im = Image.open(files[k]).convert("RGB")
        cell = Image.new("RGB", (CELL, CELL + CELL // 3 + 30), "white")
        cell.paste(im.crop(box).resize((CELL, CELL), Image.LANCZOS), (0, 0))
        cell.paste(im.crop(ebox).resize((CELL, CELL // 3), Image.LANCZOS), (0, CELL))
        f = frames[k]
        d = ImageDraw.Draw(cell)
        d.text((3, CELL + CELL // 3 + 2), f"{f['time']:.2f} s head " +
               "/".join(f"{a:+.1f}" for a in f["head"]), fill="black")
        d.text((3, CELL + CELL // 3 + 15), "gaze " + "/".join(f"{a:+.1f}" for a in f["gaze"]),
               fill="black")
        cells.append(cell)
    return cells


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        shutil.copy(ROOT / "tests" / "fixtures" / "astronaut.jpg", Path(d) / "astronaut.jpg")
        rows = []
        for name, face in (("bundled", None), ("astronaut", Path(d) / "astronaut.jpg")):
            (Path(d) / name).mkdir()
            if face is not None:
                load_face(face)  # fitted and cached
            rows.append(row(face, Path(d) / name))
    h = rows[0][0].height
    sheet = Image.new("RGB", (COLS * CELL, len(rows) * h), "white")
    for r, cells in enumerate(rows):
        for c, cell in enumerate(cells):
            sheet.paste(cell, (c * CELL, r * h))
    sheet.save(ROOT / "docs" / "head_motion.png")


if __name__ == "__main__":
    main()
