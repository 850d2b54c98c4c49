"""Regenerate docs/coarticulation.png: one sentence's lip opening (the bundled face's inner
lips, 2.2 to 2.3, frame by frame at 30 fps) with the paper's linear tweens and with
coarticulation, the phonemes under it, each /p b m/ shaded.

    python scripts/make_coart_figure.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl.animation import animate  # noqa: E402
from snhc_gl.engine import GestureOptions, prepare  # noqa: E402
from snhc_gl.face.model import default_face  # noqa: E402

TEXT = "Bob put my map on the car, so who knew the old blue boat?"
W, H, LEFT, PLOT = 1400, 330, 40, 240
COLOURS = {"linear": (200, 60, 40), "coarticulated": (30, 90, 200)}


def opening(tween: str):
    face = default_face()
    p = prepare(TEXT, 1, gestures=GestureOptions(tween=tween, head="none", gaze="none",
                                                  blinks=False, brows=False))
    frames = animate.animate(p.timeline, p.duration, 30, p.gestures)
    top, low = face.index["2.2"], face.index["2.3"]
    gap = [float(np.diff(face.deform(f.faps)[[top, low], 1])[0]) for f in frames]
    return p, np.array(gap)


def main() -> None:
    curves = {tw: opening(tw) for tw in COLOURS}
    perf = curves["linear"][0]
    top = max(c.max() for _, c in curves.values())
    im = Image.new("RGB", (W, H), "white")
    d = ImageDraw.Draw(im)
    scale_x = (W - LEFT - 10) / perf.duration

    def x_of(t):
        return LEFT + t * scale_x

    for seg in perf.timeline:
        if seg.symbol in ("p", "b", "m"):
            d.rectangle((x_of(seg.start), 10, x_of(seg.end), PLOT), fill=(235, 235, 235))
        d.line((x_of(seg.start), PLOT, x_of(seg.start), PLOT + 8), fill="grey")
        d.text((x_of(seg.start) + 2, PLOT + 10 + 14 * (perf.timeline.index(seg) % 2)),
               seg.symbol if seg.symbol != "_" else "", fill="black")
    for name, (_, gap) in curves.items():
        pts = [(x_of(k / 30), PLOT - gap[k] / top * (PLOT - 20)) for k in range(len(gap))]
        d.line(pts, fill=COLOURS[name], width=2)
    d.text((LEFT, 290), "lip opening (px) at 30 fps: red linear tweens (Eq. 1), blue "
           "coarticulated; grey: /p b m/", fill="black")
    d.line((LEFT, 10, LEFT, PLOT), fill="black")
    d.line((LEFT, PLOT, W - 10, PLOT), fill="black")
    im.save(ROOT / "docs" / "coarticulation.png")


if __name__ == "__main__":
    main()
