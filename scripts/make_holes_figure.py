"""Regenerate docs/holes.png: why the design renders on the GPU.

    python scripts/make_holes_figure.py

The default face at surprise 15 and at /AA/, three ways: the paper's forward mapping
(every source pixel rounded to one destination pixel) with its null pixels in magenta,
the same frame after NSAT, and the GPU frame.
"""

from __future__ import annotations

import sys
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl.core import expression as E  # noqa: E402
from snhc_gl.core.fap import constrain, viseme_faps  # noqa: E402
from snhc_gl.face.model import default_face  # noqa: E402
from snhc_gl.render import FrameGeometry  # noqa: E402
from snhc_gl.render.cpu import CpuRenderer  # noqa: E402
from snhc_gl.render.gl import GlRenderer  # noqa: E402

CROP = (185, 150, 345, 310)
ZOOM = 2


def main() -> None:
    face = default_face()
    paper = CpuRenderer(face, face.size, splat="nearest")
    gl = GlRenderer(face, face.size)
    rows = []
    for label, faps in (("surprise 15", E.faps_of(E.Expression(6, 15))),
                        ("/AA/ + joy 15", viseme_faps()[10] + E.faps_of(E.Expression(1, 15)))):
        g = FrameGeometry.of(face, constrain(faps))
        after = paper.render_frame(g)[..., :3].copy()
        holes = after.copy()
        holes[paper.last_null_mask] = (255, 0, 255)
        share = paper.last_null_fraction
        gpu = gl.render_frame(g)[..., :3].copy()
        rows.append([(f"{label}: forward map, {share:.1%} null", holes),
                     ("after NSAT", after), ("GPU (moderngl)", gpu)])
    gl.close()
    w, h = (CROP[2] - CROP[0]) * ZOOM, (CROP[3] - CROP[1]) * ZOOM
    sheet = Image.new("RGB", (3 * w, len(rows) * (h + 20)), "white")
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=13)
    for r, row in enumerate(rows):
        for c, (text, img) in enumerate(row):
            cell = Image.fromarray(img).crop(CROP).resize((w, h), Image.NEAREST)
            sheet.paste(cell, (c * w, r * (h + 20) + 20))
            draw.text((c * w + 4, r * (h + 20) + 3), text, fill="black", font=font)
    out = ROOT / "docs" / "holes.png"
    sheet.save(out, optimize=True)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
