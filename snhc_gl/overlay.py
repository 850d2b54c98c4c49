"""A picture of a fitted face model: the mesh and labelled feature points over the photo, so a
user can check a fit (`snhc-gl fit --preview-png`)."""

from __future__ import annotations

from pathlib import Path

from PIL import ImageDraw, ImageFont

from .face import Face, load_photo
from .video import replacing


def draw_fit(face: Face, out: Path, scale: float | None = None) -> None:
    image = load_photo(face.photo)
    s = scale or max(1.0, 900 / max(image.size))
    image = image.resize((round(image.width * s), round(image.height * s)))
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default(size=max(10, round(10 * s / 1.5)))
    v = face.neutral * s
    for tri in face.triangles:
        draw.polygon([tuple(v[i]) for i in tri], outline=(60, 255, 60))
    for name, (x, y) in zip(face.names, v):
        mpeg = name[0].isdigit()
        r = 3 if mpeg else 2
        draw.ellipse([x - r, y - r, x + r, y + r], fill=(255, 40, 40) if mpeg else (255, 230, 0))
        if mpeg:
            draw.text((x + 4, y - 12), name, fill=(255, 90, 90), font=font)
    with replacing(out, ".png") as tmp:
        image.save(tmp, "PNG")
