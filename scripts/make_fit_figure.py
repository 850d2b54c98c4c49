"""docs/fit_stress.png: `snhc-gl fit` on hard photos, each fitted by dlib + the relaxed fit.

Needs the `fit` extra. The hard photos are made from the two bundled real portraits (the
default face, and the public-domain NASA astronaut photo in tests/fixtures): a wide smile (the
mouth region stretched sideways 1.3x), a head turned toward three-quarter view (one half of the
face squeezed to 0.55x), and a face cut by the photo's left edge. Each panel is what
`fit --preview-png` draws: the mesh, the feature points, the vertices the relaxation moved
ringed in orange and the three thinnest triangles filled in red; its caption is the line
`fit` prints.

    python scripts/make_fit_figure.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl.face import fit  # noqa: E402
from snhc_gl.face.landmarks import find_faces  # noqa: E402
from snhc_gl.face.overlay import draw_fit  # noqa: E402


def remap(image: Image.Image, source_x) -> Image.Image:
    """The image resampled (bilinear, rows kept) so output pixel (x, y) shows source pixel
    (source_x(x, y), y)."""
    a = np.asarray(image.convert("RGB"), float)
    h, w = a.shape[:2]
    y, x = np.mgrid[0:h, 0:w].astype(float)
    sx = np.clip(source_x(x, y), 0, w - 1.001)
    x0 = np.floor(sx).astype(int)
    t = (sx - x0)[..., None]
    rows = np.arange(h)[:, None]
    out = a[rows, x0] * (1 - t) + a[rows, x0 + 1] * t
    return Image.fromarray(out.round().astype(np.uint8))


def wide_smile(image: Image.Image, k: float = 1.3) -> Image.Image:
    lm = find_faces(image)[0]
    c = lm[48:68].mean(0)
    width = lm[54, 0] - lm[48, 0]

    def source_x(x, y):  # stretched most at the mouth, fading out over a mouth width
        g = np.exp(-((x - c[0]) / (1.1 * width)) ** 2 - ((y - c[1]) / (0.7 * width)) ** 2)
        return c[0] + (x - c[0]) / (1 + (k - 1) * g)
    return remap(image, source_x)


def turned(image: Image.Image, s: float = 0.55) -> Image.Image:
    """One half of the face (image right) squeezed toward the nose: the narrow half of a
    head turned toward three-quarter view, without the nose's own shift."""
    lm = find_faces(image)[0]
    mid = lm[27:31, 0].mean()
    reach = lm[16, 0] - mid

    def source_x(x, y):  # the face's left half (image right) squeezed toward the nose
        d = np.maximum(x - mid, 0)
        squeezed = np.where(d < s * reach, d / s, reach + (d - s * reach))
        return np.where(x > mid, mid + squeezed, x)
    return remap(image, source_x)


def cut(image: Image.Image, px: int = 175) -> Image.Image:
    return image.crop((px, 0, image.width, image.height))


def main() -> None:
    photos = {"default": Image.open(ROOT / "assets" / "grace_hopper.jpg").convert("RGB"),
              "astronaut": Image.open(ROOT / "tests" / "fixtures" / "astronaut.jpg")
              .convert("RGB")}
    cases = [("default face", photos["default"]),
             ("wide smile (mouth 1.3x)", wide_smile(photos["default"])),
             ("one half 0.55x (turned)", turned(photos["default"])),
             ("astronaut, wide smile", wide_smile(photos["astronaut"], 1.25)),
             ("astronaut, one half 0.5x", turned(photos["astronaut"], 0.5)),
             ("cut by the frame", cut(photos["default"]))]
    tiles = []
    font = ImageFont.load_default(size=15)
    with tempfile.TemporaryDirectory() as tmp:
        for i, (label, image) in enumerate(cases):
            photo = Path(tmp) / f"{i}.png"
            image.save(photo)
            fitted = fit.fit_photo(photo, warn=print)
            drawn = Path(tmp) / f"{i}.fit.png"
            width = np.ptp(fitted.face.neutral[:, 0])
            draw_fit(fitted.face, drawn, fitted.quality, scale=300 / width, labels=False,
                     crop=True)
            tile = Image.open(drawn).convert("RGB")
            tile.thumbnail((360, 400))
            canvas = Image.new("RGB", (360, 450), (255, 255, 255))
            canvas.paste(tile, ((360 - tile.width) // 2, 0))
            q = fitted.quality
            d = ImageDraw.Draw(canvas)
            d.text((6, 405), label, fill=(0, 0, 0), font=font)
            d.text((6, 424), f"min angle {q.min_angle:.1f} deg, moved {len(q.moved)}, "
                             f"yaw ~{q.yaw:.0f} deg", fill=(60, 60, 60), font=font)
            tiles.append(canvas)
            print(label, q.summary())
    sheet = Image.new("RGB", (3 * 360, 2 * 450), (255, 255, 255))
    for i, tile in enumerate(tiles):
        sheet.paste(tile, ((i % 3) * 360, (i // 3) * 450))
    sheet.save(ROOT / "docs" / "fit_stress.png", optimize=True)
    print("wrote docs/fit_stress.png")


if __name__ == "__main__":
    main()
