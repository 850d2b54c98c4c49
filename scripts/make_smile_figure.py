"""docs/smile.png: a smiling photo (the NASA astronaut in tests/fixtures, teeth showing)
saying "Bob bought my mom a big bumpy pumpkin": the mouth at rest, on /m/, /b/, /AA/ and /IY/,
enlarged 3x (each pixel a 3x3 block, so what a 45-pixel mouth really shows is kept).

One strip per run of the code that is on the path, so a before/after figure is two runs and a
join:

    PYTHONPATH=OLD_TREE python scripts/make_smile_figure.py strip /tmp/before.png
    python scripts/make_smile_figure.py strip /tmp/after.png
    python scripts/make_smile_figure.py join /tmp/before.png /tmp/after.png docs/smile.png
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

ROOT = Path(__file__).resolve().parents[1]
PHOTO = ROOT / "tests" / "fixtures" / "astronaut.jpg"
TEXT = "Bob bought my mom a big bumpy pumpkin."
SHOTS = ("rest", "m", "b", "AA", "IY")
ZOOM = 3


def strip(out: Path) -> None:
    from snhc_gl import pipeline
    from snhc_gl.engine import SayOptions
    from snhc_gl.engine.request import Look, Targets
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        pipeline.say(TEXT, SayOptions(seed=1, look=Look(face=PHOTO), targets=Targets(
            frames=tmp / "f", trace=tmp / "t.json")))
        trace = json.loads((tmp / "t.json").read_text())
        frames = sorted((tmp / "f").glob("frame_*.png"))
        fps = trace["fps"]
        picks = [0]
        for sym in SHOTS[1:]:
            p = next(p for p in trace["phonemes"] if p["symbol"] == sym)
            picks.append(min(len(frames) - 1, round((p["start"] + p["end"]) / 2 * fps)))
        lips = np.array([trace["frames"][0]["points"][n] for n in ("8.4", "8.3", "8.1", "8.2")])
        centre = lips.mean(0)
        half = np.array([0.9, 0.6]) * (lips[1, 0] - lips[0, 0])
        box = tuple(np.round(np.concatenate([centre - half, centre + half])).astype(int))
        crops = [Image.open(frames[k]).convert("RGB").crop(box) for k in picks]
    w, h = crops[0].size
    image = Image.new("RGB", (len(crops) * (w * ZOOM + 4), h * ZOOM + 18), (30, 30, 30))
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default(size=12)
    for i, (crop, name) in enumerate(zip(crops, SHOTS)):
        x = i * (w * ZOOM + 4)
        image.paste(crop.resize((w * ZOOM, h * ZOOM), Image.NEAREST), (x, 18))
        draw.text((x + 4, 2), name, fill=(230, 230, 230), font=font)
    image.save(out)


def join(before: Path, after: Path, out: Path) -> None:
    a, b = Image.open(before), Image.open(after)
    image = Image.new("RGB", (max(a.width, b.width) + 70, a.height + b.height + 6), (30, 30, 30))
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default(size=13)
    for y, part, label in ((0, a, "before"), (a.height + 6, b, "after")):
        image.paste(part, (70, y))
        draw.text((6, y + part.height // 2), label, fill=(230, 230, 230), font=font)
    image.save(out)


if __name__ == "__main__":
    if sys.argv[1] == "strip":
        strip(Path(sys.argv[2]))
    else:
        join(*map(Path, sys.argv[2:5]))
