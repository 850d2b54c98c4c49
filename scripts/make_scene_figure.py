"""Regenerate docs/scene_layer.png: the scene layer as fit estimates it, on the bundled face
and the fitted astronaut: the face mesh (green), the scene's triangles (yellow), each ring
vertex coloured by its share of the head's motion (red moves with the head, blue stays).

    python scripts/make_scene_figure.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl.face.fit import fit_photo  # noqa: E402
from snhc_gl.face.model import default_face  # noqa: E402


def drawn(face) -> Image.Image:
    im = Image.open(face.photo).convert("RGB")
    d = ImageDraw.Draw(im)
    every = np.concatenate([face.neutral, face.scene.vertices])
    for t in face.triangles:
        d.polygon([tuple(face.neutral[i]) for i in t], outline=(0, 200, 0))
    for t in face.scene.triangles:
        d.polygon([tuple(every[i]) for i in t], outline=(255, 230, 0))
    for (x, y), w in zip(face.scene.vertices, face.scene.weights):
        d.ellipse((x - 4, y - 4, x + 4, y + 4), fill=(int(255 * w), 0, int(255 * (1 - w))))
    return im.resize((int(im.width * 420 / im.height), 420), Image.LANCZOS)


def main() -> None:
    faces = [default_face(), fit_photo(ROOT / "tests" / "fixtures" / "astronaut.jpg").face]
    cells = [drawn(f) for f in faces]
    sheet = Image.new("RGB", (sum(c.width for c in cells) + 10, 420), "white")
    x = 0
    for c in cells:
        sheet.paste(c, (x, 0))
        x += c.width + 10
    sheet.save(ROOT / "docs" / "scene_layer.png")


if __name__ == "__main__":
    main()
