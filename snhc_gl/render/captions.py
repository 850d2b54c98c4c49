"""Text drawn over the frames by the compositor (no ffmpeg filter to learn): a newsroom's
lower third (`--caption "Name | Title"`) and burned-in subtitles (`--subtitles burn`, the
cues the .srt export writes, outputs/exporters.subtitles).

* the lower third: a dark band from the left edge at 77-90% of the frame's height (64-77%
  above subtitles), an accent
  bar, the name large and the title below it; shown the first CAPTION_SECONDS (all of a
  shorter clip), fading in and out over FADE;
* a subtitle: each cue's text centred at the bottom, white with a dark outline, in one or
  two lines of at most 42 characters (the usual subtitle width).

Each layer is drawn once (Pillow, its bundled font or DejaVu Sans where installed) and laid
over each frame's pixels where it covers them, colours and alpha alike (a transparent
frame's alpha is kept where nothing covers it).

    overlay = Captions((w, h), "Jane Doe | Reporter", cues)   # cues: [(start, end, text)]
    overlay.apply(frame_rgba, t)
"""

from __future__ import annotations

import functools
import textwrap
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

CAPTION_SECONDS = 6.0
FADE = 0.3  # s
LINE = 42  # characters a subtitle line
FONTS = ("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
         "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf")


@functools.cache
def font(size: int, bold: bool = False) -> ImageFont.FreeTypeFont:
    path = Path(FONTS[1 if bold else 0])
    if path.is_file():
        return ImageFont.truetype(str(path), size)
    return ImageFont.load_default(size=size)


class Layer:
    """An RGBA picture (straight alpha) and where its box lies in the frame."""

    def __init__(self, image: Image.Image, at: tuple[int, int]):
        box = image.getbbox()
        if box is None:
            box = (0, 0, 1, 1)
        crop = np.asarray(image.crop(box), np.float32) / 255.0
        self.x, self.y = at[0] + box[0], at[1] + box[1]
        self.rgb, self.alpha = crop[..., :3], crop[..., 3:]

    def over(self, frame: np.ndarray, strength: float = 1.0) -> None:
        h, w = frame.shape[:2]
        x0, y0 = max(self.x, 0), max(self.y, 0)
        x1, y1 = min(self.x + self.rgb.shape[1], w), min(self.y + self.rgb.shape[0], h)
        if x1 <= x0 or y1 <= y0:
            return
        a = self.alpha[y0 - self.y:y1 - self.y, x0 - self.x:x1 - self.x] * strength
        rgb = self.rgb[y0 - self.y:y1 - self.y, x0 - self.x:x1 - self.x] * 255.0
        region = frame[y0:y1, x0:x1].astype(np.float32)
        region[..., :3] = rgb * a + region[..., :3] * (1 - a)
        region[..., 3:] = 255.0 * a + region[..., 3:] * (1 - a)
        frame[y0:y1, x0:x1] = np.rint(region).astype(np.uint8)


def lower_third(size: tuple[int, int], caption: str, above_subtitles: bool = False,
                face: tuple[float, float, float, float] | None = None) -> Layer:
    """The caption's band at the lower left; where that would cover `face` (x0, y0, x1, y1
    in output pixels: a head framed low, as a photo not scaled up is), just below the chin
    if it fits above the subtitles, else at the top of the frame."""
    w, h = size
    name, _, title = (part.strip() for part in caption.partition("|"))
    band_h = int(0.13 * h)
    top = int((0.64 if above_subtitles else 0.77) * h)
    big, small = font(max(12, int(0.055 * h)), True), font(max(10, int(0.034 * h)))
    width = int(max(big.getlength(name), small.getlength(title) if title else 0)) + \
        int(0.08 * w)
    band_w = min(w, width + int(0.05 * w))
    if face is not None and face[0] < band_w and face[1] < top + band_h and face[3] > top:
        below = int(face[3] + 0.02 * h)
        top = below if below + band_h <= (0.86 if above_subtitles else 1.0) * h \
            else int(0.05 * h)
    image = Image.new("RGBA", (band_w, band_h), (0, 0, 0, 0))
    d = ImageDraw.Draw(image)
    d.rectangle([0, 0, image.width, band_h], fill=(12, 22, 48, 215))
    d.rectangle([int(0.05 * w) - int(0.012 * h), int(0.14 * band_h), int(0.05 * w) - 2,
                 int(0.86 * band_h)], fill=(220, 60, 50, 255))
    x = int(0.05 * w) + int(0.01 * h)
    d.text((x, int(0.10 * band_h)), name, font=big, fill=(255, 255, 255, 255))
    if title:
        d.text((x, int(0.58 * band_h)), title, font=small, fill=(205, 215, 235, 255))
    return Layer(image, (0, top))


def subtitle(size: tuple[int, int], text: str) -> Layer:
    w, h = size
    f = font(max(12, int(0.045 * h)), True)
    lines = textwrap.wrap(text, LINE)[:2] or [""]
    step = int(f.size * 1.25)
    image = Image.new("RGBA", (w, step * len(lines) + f.size // 2), (0, 0, 0, 0))
    d = ImageDraw.Draw(image)
    for k, line in enumerate(lines):
        d.text((w / 2, k * step), line, font=f, anchor="ma", fill=(255, 255, 255, 255),
               stroke_width=max(2, f.size // 12), stroke_fill=(0, 0, 0, 230))
    return Layer(image, (0, int(0.97 * h) - image.height))


class Captions:
    """The lower third and the subtitles of one video of `size`."""

    def __init__(self, size: tuple[int, int], caption: str | None = None,
                 cues: list[tuple[float, float, str]] = (), duration: float = 0.0,
                 face: tuple[float, float, float, float] | None = None):
        """`face`: where the face is in the frame (lower_third keeps off it)."""
        self.third = lower_third(size, caption, bool(cues), face) if caption else None
        self.whole = 0 < duration <= CAPTION_SECONDS  # a short clip: shown all through
        self.cues = [(start, end, subtitle(size, text)) for start, end, text in cues]

    def strength(self, t: float) -> float:
        """How much of the lower third shows at t."""
        if self.third is None or (t >= CAPTION_SECONDS and not self.whole):
            return 0.0
        return 1.0 if self.whole else max(0.0, min(1.0, t / FADE, (CAPTION_SECONDS - t) / FADE))

    def apply(self, frame: np.ndarray, t: float) -> None:
        strength = self.strength(t)
        if strength > 0:
            self.third.over(frame, strength)
        for start, end, layer in self.cues:
            if start <= t < end:
                layer.over(frame)
                break
