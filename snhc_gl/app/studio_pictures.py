"""The studio's faces as its page shows them: what it says of a fit, the points a visitor
places by clicking where no face is found in a photo (CLICKS, as `fit --points` takes
them), and thumbnails for the gallery of faces to choose from (the bundled face, the
bundled characters, the visit's photos)."""

from __future__ import annotations

import functools
import io
import json
import math
import re
from pathlib import Path

from ..core.errors import SnhcError
from ..engine import CHARACTER_PREFIX, characters, load_face

#: The feature points a visitor clicks on a photo with no face found, in the order the page
#: asks for them (MPEG-4 names; the photo's left is the person's right): six, the fewest a
#: fit takes. On the astronaut, these six from its landmark fit gave a mesh within 5% of
#: the eye distance of the full fit on average, 13% at most.
CLICKS = (("3.6", "the eye on the photo's left"), ("3.5", "the eye on the photo's right"),
          ("9.3", "the tip of the nose"), ("8.4", "the mouth's corner on the photo's left"),
          ("8.3", "the mouth's corner on the photo's right"),
          ("2.1", "the bottom of the chin"))
THUMB_HEIGHT = 96  # pixels
#: A clip's shape as the page offers it (a background is cut to it; the photo alone is
#: letterboxed into a frame of this size).
ASPECTS = {"16:9": (1280, 720), "9:16": (720, 1280), "1:1": (720, 720)}
MAX_SCENE = 1920  # pixels along a background's longer side (a larger one is scaled down)
BUNDLED, BUNDLED_LABEL = "bundled", "The bundled face"  # the gallery's id and name for it


def clicked_points(raw: str) -> dict[str, list[float]]:
    """The page's clicked points (JSON of CLICKS' names to [x, y] photo pixels); SnhcError
    in the page's words for anything else."""
    try:
        points = json.loads(raw)
        got = {str(k): [float(x), float(y)] for k, (x, y) in points.items()}
    except (ValueError, TypeError, AttributeError):
        got = None
    if got is None or set(got) != {name for name, _ in CLICKS} or \
            not all(math.isfinite(v) for xy in got.values() for v in xy):
        raise SnhcError("the points on the photo are incomplete: click each of the six "
                        "places the page asks for, then fit again")
    return got


def sentence(fitted: dict, by_hand: bool) -> str:
    """What the page says of a fit, in a sentence or two: found (or placed), and what the
    photo's mouth means for the clips."""
    said = ["Face placed from your points." if by_hand else "Face found."]
    mouth = fitted.get("mouth", "")
    if mouth.startswith("mouth parted"):
        gap = float(re.search(r"[\d.]+", mouth)[0])  # percent of the eye distance
        said.append(("Mouth slightly open" if gap < 15 else "Mouth open")
                    + ": it will be closed when silent"
                    + (", and its teeth show when it speaks." if "teeth" in mouth else "."))
    elif mouth:
        said.append("Mouth closed: it opens as it speaks.")
    yaw, tilt = fitted.get("pose", (0.0, 0.0))
    if yaw > 15 or abs(tilt) > 15:
        said.append("The head is not quite facing the camera, so large turns may look flat.")
    return " ".join(said)


def thumbnail(photo: bytes | Path) -> bytes:
    """A JPEG THUMB_HEIGHT pixels high of a photo (its bytes or its file)."""
    from PIL import Image
    with Image.open(io.BytesIO(photo) if isinstance(photo, bytes) else photo) as image:
        image = image.convert("RGB")
        w, h = image.size
        image = image.resize((max(1, round(w * THUMB_HEIGHT / h)), THUMB_HEIGHT),
                             Image.LANCZOS)
    out = io.BytesIO()
    image.save(out, "JPEG", quality=85)
    return out.getvalue()


def frame_size(aspect: str) -> tuple[int, int]:
    if aspect not in ASPECTS:
        raise SnhcError(f"the shape {aspect[:10]!r} is not one of {', '.join(ASPECTS)}")
    return ASPECTS[aspect]


def framed(picture: bytes, aspect: str) -> bytes:
    """A background picture as the clip's scene (PNG): cut about its centre to the aspect
    (none: as it is), scaled down to MAX_SCENE pixels along its longer side, even-sided (as
    H.264 needs)."""
    from PIL import Image
    try:
        with Image.open(io.BytesIO(picture)) as image:
            image = image.convert("RGB")
    except (OSError, Image.DecompressionBombError, ValueError):
        raise SnhcError("the background picture cannot be read; give a PNG or JPEG "
                        "picture") from None
    w, h = image.size
    if aspect:
        aw, ah = frame_size(aspect)
        cw, ch = (w, round(w * ah / aw)) if w * ah <= h * aw else (round(h * aw / ah), h)
        image = image.crop(((w - cw) // 2, (h - ch) // 2, (w - cw) // 2 + cw,
                            (h - ch) // 2 + ch))
        w, h = image.size
    scale = min(1.0, MAX_SCENE / max(w, h))
    w, h = max(2, round(w * scale)), max(2, round(h * scale))
    image = image.resize((w - w % 2, h - h % 2), Image.LANCZOS)
    out = io.BytesIO()
    image.save(out, "PNG")
    return out.getvalue()


def gallery() -> list[dict]:
    """The faces every visit may choose: the bundled face, then the bundled characters."""
    return [{"id": BUNDLED, "label": BUNDLED_LABEL, "kind": "bundled",
             "thumb": f"/api/thumbs/{BUNDLED}"}] + \
        [{"id": name, "label": character_label(name), "kind": "character",
          "thumb": f"/api/thumbs/{name}"} for name in characters()]


def character_label(name: str) -> str:
    return name.capitalize() + " (drawn)"


@functools.cache
def bundled_thumbnail(name: str) -> bytes:
    """The thumbnail of the bundled face or a bundled character (KeyError: no such face)."""
    if name != BUNDLED and name not in characters():
        raise KeyError(name)
    face = load_face(None if name == BUNDLED else Path(CHARACTER_PREFIX + name))
    return thumbnail(Path(face.photo))
