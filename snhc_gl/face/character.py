"""Drawn characters: a picture (PNG, or SVG drawn by cairosvg) with its feature points, and
optionally a set of drawn mouths, described by a `character.json`:

    {"picture": "face.svg",                       # beside the file
     "points": {"2.1": [x, y], "3.5": [x, y], ...},  # MPEG-4 names to picture pixels
     "mouths": {"folder": "mouths", "width": 180, "centre": [x, y]},  # optional
     "voice": "espeak:m3", "about": "..."}          # optional

The points are fitted as `snhc-gl fit --points` fits a photo's (at least 6; the rest of
the 85 vertices placed by the generic model). The mouths are Preston Blair's shapes as
Rhubarb names them, one image each (`A.png` ... `H.png`, `X.png`, or `.svg`), all drawn on
one canvas with the closed lips' line across its middle; the canvas is drawn `width`
picture pixels wide (default: twice the mouth's width) centred on `centre` (default: the
mouth's middle). A-F are needed; a missing G is drawn as B, H as C, X as A (FALLBACK).
Where a character has mouths its picture shows none: the mouth is the drawing.

Bundled characters are `character:NAME` (assets/characters/NAME/character.json, made by
scripts/make_character.py).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..core.errors import SnhcError
from ..core.limits import MAX_CANVAS, json_of
from ..core.paths import asset_path
from ..core.phonetics import RHUBARB_SHAPES
from .pictures import rasterised

log = logging.getLogger("snhc_gl")

PREFIX = "character:"
FALLBACK = {"G": "B", "H": "C", "X": "A"}
GUTTER = 8  # transparent texels between the atlas's tiles: no shape bleeds into the next


@dataclass(frozen=True, eq=False)
class Mouths:
    """A character's drawn mouths: the atlas of every shape's image (RGBA, one tile each in
    RHUBARB_SHAPES order, GUTTER apart), the tile size, and where the canvas lies on the
    neutral face (its centre and width in picture pixels)."""

    atlas: np.ndarray
    tile: tuple[int, int]  # width, height
    centre: tuple[float, float]
    width: float

    def tile_box(self, shape: str) -> tuple[int, int, int, int]:
        """`shape`'s tile in the atlas, in texels: x0, y0, x1, y1."""
        w, h = self.tile
        x0 = RHUBARB_SHAPES.index(shape) * (w + GUTTER) + GUTTER
        return x0, GUTTER, x0 + w, GUTTER + h

    @property
    def height(self) -> float:
        return self.width * self.tile[1] / self.tile[0]


def bundled() -> list[str]:
    """The bundled characters' names."""
    root = asset_path("characters")
    return sorted(p.name for p in root.iterdir() if (p / "character.json").is_file())


def is_character(path: Path | str) -> bool:
    path = Path(path)
    return str(path).startswith(PREFIX) or path.name == "character.json" or \
        (path.is_dir() and (path / "character.json").is_file())


def character_file(spec: Path | str) -> Path:
    """The character.json that `spec` names: character:NAME, a folder or the file."""
    text = str(spec)
    if text.startswith(PREFIX):
        name = text[len(PREFIX):]
        if name not in bundled():
            raise SnhcError(f"there is no bundled character {name!r}; the bundled ones are "
                            f"{', '.join(bundled())}")
        return asset_path(f"characters/{name}/character.json")
    path = Path(spec)
    return path / "character.json" if path.is_dir() else path


def _read(path: Path) -> dict:
    """A character.json's contents, checked for its form; SnhcError naming what is wrong."""
    from .fit import known_points
    try:
        data = json_of(path.read_bytes(), f"the character {path}")
        if not isinstance(data, dict) or not isinstance(data.get("mouths", {}), dict):
            raise ValueError('it is not {"picture": ..., "points": {...}, "mouths": {...}}')
        read = {"picture": Path(str(data["picture"])), "points": known_points(data["points"]),
                "mouths": data.get("mouths"), "voice": str(data.get("voice", "")),
                "about": str(data.get("about", ""))}
        _inside(path, read["picture"])
        if read["mouths"] is not None:
            _inside(path, _mouth_folder(read))
        return read
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        what = f"no {exc}" if isinstance(exc, KeyError) else str(exc) or type(exc).__name__
        raise SnhcError(f"cannot read the character {path}: {what}; see README: Drawn "
                        "characters") from None


def _inside(path: Path, named: Path) -> None:
    """ValueError unless `named` (a file or folder a character.json names) lies in the
    character's own folder, links followed: a character never reads another file."""
    folder = path.parent.resolve()
    if named.is_absolute() or not (folder / named).resolve().is_relative_to(folder):
        raise ValueError(f"{str(named)[:60]!r} is not inside the character's folder (name "
                         "its files relative to it)")


def _mouth_folder(data: dict) -> Path:
    return Path(str(data["mouths"].get("folder", "mouths")))


def _mouth_files(folder: Path) -> dict[str, Path]:
    """Each shape's drawing in `folder` that there is (a PNG before an SVG)."""
    found = {}
    for shape in RHUBARB_SHAPES:
        files = [folder / f"{shape}{ext}" for ext in (".png", ".svg")]
        files = [f for f in files if f.is_file() and  # no link out of the folder
                 f.resolve().is_relative_to(folder.resolve())]
        if files:
            found[shape] = files[0]
    return found


def files_of(path: Path) -> list[Path]:
    """The files a character.json reads, as it names them (beside it): its picture, then
    its mouths."""
    data = _read(path)
    if data["mouths"] is None:
        return [data["picture"]]
    folder = _mouth_folder(data)
    return [data["picture"], *(folder / f.name for f in
                               _mouth_files(path.parent / folder).values())]


def load_character(spec: Path | str) -> "Face":
    """The face of a character (see the module's docstring); SnhcError naming what is wrong
    with its file."""
    from .fit import fit_photo
    path = character_file(spec)
    data = _read(path)
    face = fit_photo(path.parent / data["picture"], data["points"],
                     warn=lambda m: log.warning("%s", m)).face
    face = replace(face, voice=data["voice"], drawn=True,
                   about=data["about"] or f"The character {path.parent.name}")
    if data["mouths"] is None:
        return face
    return replace(face, mouths=_mouths(path, data, face))


def _mouths(path: Path, data: dict, face) -> Mouths:
    spec = data["mouths"]
    try:
        folder = path.parent / _mouth_folder(data)
        width = float(spec.get("width", 2 * face.fapu.MW0))
        right, left = face.point("8.4"), face.point("8.3")
        centre = tuple(float(c) for c in spec.get(
            "centre", [(right[0] + left[0]) / 2, face.point("2.2")[1]]))
        if len(centre) != 2 or not np.isfinite([width, *centre]).all() or width <= 0:
            raise ValueError("its width must be positive and its centre [x, y]")
    except (AttributeError, TypeError, ValueError) as exc:
        raise SnhcError(f"the character {path}'s mouths: {exc}") from None
    files = _mouth_files(folder)
    images: dict[str, np.ndarray] = {}
    for shape in RHUBARB_SHAPES:
        if shape in files:
            images[shape] = _image(files[shape], images)
        elif shape in FALLBACK:
            images[shape] = images[FALLBACK[shape]]
        else:
            raise SnhcError(f"the character {path} has no mouth {shape} in {folder}; it needs "
                            "A-F (A.png ... F.png; G, H and X are optional)")
    h, w = images["A"].shape[:2]
    if any(im.shape[:2] != (h, w) for im in images.values()):
        raise SnhcError(f"the character {path}'s mouths are not all one size; draw them on "
                        "one canvas")
    mouths = Mouths(np.zeros((h + 2 * GUTTER, len(RHUBARB_SHAPES) * (w + GUTTER) + GUTTER, 4),
                             np.uint8), (w, h), centre, width)
    for shape in RHUBARB_SHAPES:
        x0, y0, x1, y1 = mouths.tile_box(shape)
        mouths.atlas[y0:y1, x0:x1] = images[shape]
    return mouths


def _image(path: Path, before: dict[str, np.ndarray]) -> np.ndarray:
    """A mouth's RGBA pixels (an SVG drawn as wide as the PNGs or SVGs before it)."""
    from PIL import Image
    if path.suffix == ".svg":
        width = next(iter(before.values())).shape[1] if before else None
        im = rasterised(path, width, MAX_CANVAS)
    else:
        try:
            with Image.open(path) as raw:
                if max(raw.size) > MAX_CANVAS:
                    raise SnhcError(f"the mouth {path} is {raw.size[0]}x{raw.size[1]} pixels; "
                                    f"a mouth's canvas is at most {MAX_CANVAS} a side")
                im = raw.convert("RGBA")
        except (OSError, ValueError) as exc:
            raise SnhcError(f"the mouth {path} is not a readable image ({exc})") from None
    return np.asarray(im).copy()
