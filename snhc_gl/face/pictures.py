"""A face's picture read as RGB: a photo (JPEG, PNG, ...) or a drawing (SVG, rasterised by
cairosvg at the size it declares), its size checked before it is decoded or drawn."""

from __future__ import annotations

import functools
import re
from pathlib import Path

from ..core.errors import SnhcError
from ..core.limits import MAX_SIDE, MIN_SIDE, number

_LENGTH = re.compile(r"\s*([0-9.]+)\s*(px)?\s*$")


def load_photo(path) -> "Image.Image":
    """A photo (a face, a scene) or an SVG drawing as RGB, turned upright by its EXIF
    orientation (greyscale and palette photos are converted; what is transparent, in a
    drawing or a PNG, is white); SnhcError if it cannot be read or its size is outside
    MIN_SIDE-MAX_SIDE a side, which is checked from its header before decoding."""
    from PIL import Image, ImageOps
    path = Path(path)
    if not path.is_file():
        raise SnhcError(f"{path} is not a regular file; give a JPEG or PNG photo")
    if path.suffix.lower() == ".svg":
        st = path.stat()
        return _drawing(path.resolve(), st.st_mtime_ns, st.st_size).copy()
    try:
        with Image.open(path) as im:
            _check_size(path, *im.size)
            im = ImageOps.exif_transpose(im)
            clear = "A" in im.getbands() or "transparency" in im.info
            return _on_white(im.convert("RGBA")) if clear else im.convert("RGB")
    except Image.DecompressionBombError:
        raise SnhcError(f"{path} is far over {MAX_SIDE}x{MAX_SIDE} pixels; scale it "
                        "down") from None
    except (OSError, ValueError) as exc:
        raise SnhcError(f"{path} is not a readable image ({exc}); give a JPEG or PNG "
                        "photo") from None


def _check_size(path: Path, w: int, h: int) -> None:
    if not (MIN_SIDE <= min(w, h) and max(w, h) <= MAX_SIDE):
        raise SnhcError(f"{path} is {w}x{h} pixels; pictures must be {MIN_SIDE}-{MAX_SIDE} "
                        "pixels a side (scale it)")


def svg_size(data: bytes, path: Path) -> tuple[int, int]:
    """The pixel size an SVG declares (its width and height in px, or its viewBox)."""
    import xml.etree.ElementTree as ET
    if b"<!DOCTYPE" in data or b"<!ENTITY" in data:
        raise SnhcError(f"{path} declares a DOCTYPE or entities, which are not read; "
                        "save the drawing without them")
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise SnhcError(f"{path} is not a readable SVG drawing ({exc})") from None
    if not root.tag.endswith("svg"):
        raise SnhcError(f"{path} is not an SVG drawing (its root is <{root.tag}>)")
    sizes = [_LENGTH.match(root.get(k, "")) for k in ("width", "height")]
    if all(sizes):
        given = [sizes[0][1], sizes[1][1]]
    else:
        given = root.get("viewBox", "").replace(",", " ").split()[2:4]
        if len(given) != 2:
            raise SnhcError(f"{path} gives no size in pixels (width, height or a viewBox); "
                            "give it one")
    return tuple(round(number(v, f"{path}'s {side}", 0, 10 ** 6))
                 for v, side in zip(given, ("width", "height")))


def rasterised(path: Path, width: int | None = None, largest: int = MAX_SIDE) -> "Image.Image":
    """An SVG drawn as RGBA at its declared size (or `width` pixels wide, in proportion),
    at most `largest` pixels a side."""
    from PIL import Image
    data = path.read_bytes()
    w, h = svg_size(data, path)
    if width is not None:
        w, h = width, max(1, round(h * width / max(w, 1)))
    if not (1 <= min(w, h) and max(w, h) <= largest):
        raise SnhcError(f"{path} is {w}x{h} pixels; it may be at most {largest} pixels a side")
    try:
        import cairosvg
    except (ImportError, OSError) as exc:  # OSError: the cairo library itself is missing
        raise SnhcError(f"drawing {path.name} needs cairosvg and the cairo library ({exc}); "
                        "pip install 'snhc-gl[characters]' (and apt install libcairo2)") \
            from None
    import io
    try:
        png = cairosvg.svg2png(bytestring=data, output_width=w, output_height=h, unsafe=False)
        return Image.open(io.BytesIO(png)).convert("RGBA")
    except Exception as exc:  # cairosvg raises whatever its parser meets
        raise SnhcError(f"cannot draw {path}: {exc}") from None


@functools.lru_cache(maxsize=8)
def _drawing(path: Path, mtime_ns: int, size: int) -> "Image.Image":
    """A drawing's RGB picture, kept while the file is unchanged (a face reads its picture
    several times)."""
    rgba = rasterised(path)
    _check_size(path, *rgba.size)
    return _on_white(rgba)


def _on_white(rgba: "Image.Image") -> "Image.Image":
    """A picture with transparency as RGB on white (a drawing's paper)."""
    from PIL import Image
    white = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
    return Image.alpha_composite(white, rgba).convert("RGB")
