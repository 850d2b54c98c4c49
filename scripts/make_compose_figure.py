"""Regenerate docs/compose.png: three portraits (the bundled face, the astronaut photo
fitted, the bundled photo at half size) cut out by their person mattes over one scene, at
two --place presets (left, right), each at rest and at the frame of its largest nod.

    python scripts/make_compose_figure.py
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from snhc_gl import pipeline
from snhc_gl.engine import SayOptions
from snhc_gl.engine.request import GestureOptions, Look, Targets

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "compose.png"
TEXT = "Good evening. Here is the news: the bridge opens on Monday."
SIZE = (960, 540)
TILE = (480, 270)


def scene(path: Path) -> None:
    """A studio backdrop: a blue wall with a lit panel, a desk along the bottom."""
    w, h = SIZE
    y, x = np.mgrid[0:h, 0:w]
    wall = np.stack([20 + 30 * y / h, 40 + 40 * y / h, 90 + 60 * (1 - x / w)], -1)
    img = Image.fromarray(wall.astype(np.uint8))
    d = ImageDraw.Draw(img)
    d.rectangle([560, 90, 900, 300], fill=(70, 110, 170), outline=(180, 200, 230), width=4)
    d.rectangle([0, 470, w, h], fill=(60, 45, 40))
    img.save(path)


def faces(scratch: Path) -> dict[str, Path | None]:
    half = scratch / "half.png"
    photo = Image.open(ROOT / "assets" / "grace_hopper.jpg")
    photo.resize((photo.width // 2, photo.height // 2), Image.LANCZOS).save(half)
    return {"bundled": None, "astronaut": ROOT / "tests" / "fixtures" / "astronaut.jpg",
            "half-size photo": half}


def main() -> None:
    rows = []
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        scene(d / "scene.png")
        for label, face in faces(d).items():
            row = []
            for place in ("left", "right"):
                out = d / f"{label}-{place}"
                pipeline.say(TEXT, SayOptions(
                    gestures=GestureOptions(head="lively"),
                    look=Look(face=face, background=d / "scene.png", place=place),
                    targets=Targets(frames=out, trace=out.with_suffix(".json"))))
                heads = [f["head"] for f in json.loads(out.with_suffix(".json").read_text())
                         ["frames"]]
                nod = int(np.argmax([abs(h[0]) for h in heads]))
                for k, what in ((0, "rest"), (nod, f"nod {heads[nod][0]:+.1f} deg")):
                    tile = Image.open(out / f"frame_{k:05d}.png").convert("RGB").resize(TILE)
                    ImageDraw.Draw(tile).text((8, 6), f"{label}, {place}, {what}",
                                              fill=(255, 255, 255))
                    row.append(tile)
            rows.append(row)
    sheet = Image.new("RGB", (TILE[0] * 4, TILE[1] * len(rows)))
    for r, row in enumerate(rows):
        for c, tile in enumerate(row):
            sheet.paste(tile, (c * TILE[0], r * TILE[1]))
    sheet.save(OUT, optimize=True)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
