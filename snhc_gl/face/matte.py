"""The person in a photo: a matte (alpha 0-1 at the photo's resolution) of head, hair,
neck, shoulders and clothes, which composed and transparent output cut the person out by.

Made by MediaPipe's selfie segmentation (the `fit` extra's `mediapipe`, Apache-2.0; its
model assets/selfie_segmentation.tflite ships with snhc-gl) on a head-and-shoulders box
around the fitted face (the model works at 256x256 and leaks on cluttered backgrounds far
from the person), then refined at the photo's resolution by a guided filter on the photo
(He, Sun and Tang 2010): its edge follows the photo's own, fine hair stays half clear.

Made once a photo and kept: beside the photo as PHOTO.matte.png (a user's own matte, or the
bundled face's, which ships with it), else in the cache folder by the photo's hash; without
mediapipe and without either file there is none (None), and the head is matted by the soft
ring of the face mesh as before. The matte changes no pixel of an opaque render, so it is no
part of the face's identity.

    alpha = matte_of(face)          # (h, w) float32 in [0, 1], or None
"""

from __future__ import annotations

import functools
import hashlib
import io
from pathlib import Path

import numpy as np
from PIL import Image

from ..core.files import write_bytes
from ..core.paths import asset_path, cache_folder
from .derived import per_face
from .pictures import load_photo
from .scene import ring_of

MODEL = "selfie_segmentation.tflite"
VERSION = 1  # of how a matte is made: a cached one of another version is made again
SIDES, ABOVE = 2.2, 0.8  # the box: this many face widths each side, face heights above
RADIUS, EPS = 0.006, 1e-4  # the guided filter's radius (of the box's diagonal) and epsilon
CLEAR, SOLID = 0.1, 0.9  # the filtered matte below CLEAR is clear, above SOLID solid


def available() -> bool:
    from . import dense
    return dense.available()


def beside(photo: Path) -> Path:
    return photo.with_name(photo.stem + ".matte.png")


def cache_path(photo: Path) -> Path:
    digest = hashlib.sha256(Path(photo).read_bytes()).hexdigest()[:20]
    return cache_folder("mattes") / f"{digest}-v{VERSION}.png"


@per_face
def matte_of(face) -> np.ndarray | None:
    """The person's matte in the face's photo: the photo's own matte file, the cached one,
    or one made now (and cached); None where none can be had."""
    if face.drawn:
        return None
    w, h = face.size
    cached = cache_path(face.photo)
    for path in (beside(face.photo), cached):
        if path.is_file():
            try:
                image = Image.open(path)
                if image.size == (w, h):
                    return np.asarray(image.convert("L"), np.float32) / 255.0
            except OSError:
                pass
    if not available():
        return None
    alpha = person(np.asarray(load_photo(face.photo)), face)
    png = io.BytesIO()
    Image.fromarray(np.rint(alpha * 255).astype(np.uint8), "L").save(png, "PNG")
    try:
        cached.parent.mkdir(parents=True, exist_ok=True)
        write_bytes(cached, png.getvalue())
    except OSError:
        pass  # no cache is no error
    return alpha


def box_of(face) -> tuple[int, int, int, int]:
    """The head-and-shoulders box around the face (x0, y0, x1, y1 photo pixels): SIDES
    face widths each side of it, ABOVE face heights over it, down to the photo's bottom."""
    ring = ring_of(face)
    (x0, y0), (x1, y1) = ring.min(0), ring.max(0)
    fw, fh = x1 - x0, y1 - y0
    cx = (x0 + x1) / 2
    w, h = face.size
    return (int(max(0, cx - (0.5 + SIDES) * fw)), int(max(0, y0 - ABOVE * fh)),
            int(min(w, np.ceil(cx + (0.5 + SIDES) * fw))), h)


def person(rgb: np.ndarray, face) -> np.ndarray:
    """The person's matte in a photo (RGB) with this face in it."""
    x0, y0, x1, y1 = box_of(face)
    crop = np.ascontiguousarray(rgb[y0:y1, x0:x1, :3])
    soft = _segment(crop)
    guide = crop.astype(np.float32).mean(2) / 255.0
    r = max(1, int(RADIUS * np.hypot(*crop.shape[:2])))
    alpha = np.zeros(rgb.shape[:2], np.float32)
    refined = guided_filter(guide, soft, r, EPS)
    alpha[y0:y1, x0:x1] = np.clip((refined - CLEAR) / (SOLID - CLEAR), 0.0, 1.0)
    return alpha


def _segment(rgb: np.ndarray) -> np.ndarray:
    import mediapipe as mp
    from .dense import _quiet
    with _quiet():
        found = _segmenter().segment(mp.Image(image_format=mp.ImageFormat.SRGB, data=rgb))
    return np.array(found.confidence_masks[0].numpy_view(), np.float32).reshape(rgb.shape[:2])


@functools.cache
def _segmenter():
    from mediapipe.tasks.python import vision
    from mediapipe.tasks.python.core.base_options import BaseOptions
    from .dense import opened
    return opened(vision.ImageSegmenter, vision.ImageSegmenterOptions(
        base_options=BaseOptions(model_asset_path=str(asset_path(MODEL))),
        running_mode=vision.RunningMode.IMAGE, output_confidence_masks=True,
        output_category_mask=False))


def _box(a: np.ndarray, r: int) -> np.ndarray:
    """The mean of each pixel's (2r + 1)^2 neighbourhood (fewer at the borders)."""
    def along(x: np.ndarray, axis: int) -> np.ndarray:
        c = np.cumsum(np.pad(x, [(1, 0) if k == axis else (0, 0) for k in range(2)]), axis)
        n = x.shape[axis]
        hi = np.minimum(np.arange(n) + r + 1, n)
        lo = np.maximum(np.arange(n) - r, 0)
        return (np.take(c, hi, axis) - np.take(c, lo, axis))
    ones = np.ones_like(a)
    return along(along(a, 0), 1) / along(along(ones, 0), 1)


def guided_filter(guide: np.ndarray, p: np.ndarray, r: int, eps: float) -> np.ndarray:
    """He et al.'s guided filter: `p` smoothed where `guide` is flat and following
    `guide`'s edges where it has them (both (h, w) in [0, 1])."""
    guide, p = guide.astype(np.float64), p.astype(np.float64)
    mean_i, mean_p = _box(guide, r), _box(p, r)
    cov = _box(guide * p, r) - mean_i * mean_p
    var = _box(guide * guide, r) - mean_i * mean_i
    a = cov / (var + eps)
    b = mean_p - a * mean_i
    return (_box(a, r) * guide + _box(b, r)).astype(np.float32)


def cutout(rgb: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """The person as RGBA (straight alpha): where the matte is partial, the colour with
    the photo's own background taken out of it (I = aF + (1 - a)B, B the mean of the clear
    pixels near it), and where it is clear, the mean of the person's pixels near it (so
    filtering the texture blends in no background either)."""
    h, w = alpha.shape
    r = max(2, int(3 * RADIUS * np.hypot(h, w)))
    img = np.asarray(rgb[..., :3], np.float32)
    a = alpha[..., None]
    def near(weight: np.ndarray) -> np.ndarray:
        total = np.maximum(_box(weight, r), 1e-6)[..., None]
        return np.stack([_box(img[..., k] * weight, r) for k in range(3)], -1) / total
    background = near((alpha < 0.1).astype(np.float32))
    person = near((alpha > 0.9).astype(np.float32))
    colour = np.where(a > 0.02, (img - (1 - a) * background) / np.maximum(a, 0.1), person)
    colour = np.where(a > 0.98, img, np.clip(colour, 0, 255))
    return np.dstack([np.rint(colour), np.rint(alpha * 255)]).astype(np.uint8)


LIGHT_SHARE, LIGHT_LIMIT = 0.35, 0.12  # how far toward the scene's balance; at most +-12%


def lit_like(cut: np.ndarray, scene: np.ndarray) -> np.ndarray:
    """The cut-out (RGBA) with its colour balance nudged toward the scene's: each channel
    scaled so that the person's mean colour moves LIGHT_SHARE of the way (in ratio) toward
    the scene's mean, its brightness kept and no channel moved more than LIGHT_LIMIT."""
    a = cut[..., 3] > 128
    if not a.any():
        return cut
    person = cut[a][:, :3].astype(np.float64).mean(0) + 1.0
    lit = np.asarray(scene[..., :3], np.float64).reshape(-1, 3).mean(0) + 1.0
    person_tint, scene_tint = person / person.mean(), lit / lit.mean()
    gain = np.clip((scene_tint / person_tint) ** LIGHT_SHARE, 1 - LIGHT_LIMIT, 1 + LIGHT_LIMIT)
    out = cut.copy()
    out[..., :3] = np.clip(np.rint(cut[..., :3] * gain), 0, 255).astype(np.uint8)
    return out
