"""Dense face landmarks with MediaPipe's face landmarker (the `fit` extra's `mediapipe`,
Apache-2.0; its model, assets/face_landmarker.task, ships with snhc-gl): 478 points a face,
20 on the inner lips where dlib's 68 have 6, 16 on each eye's lids, and each iris's centre
and rim. The fit's default where mediapipe is installed (fit.py falls back to dlib's 68).

    faces = find_faces(load_photo("portrait.jpg"))   # largest first
    faces[0].ibug68()   # the 68 points in dlib's layout: what the fit places the mesh by

The 68 are read off the dense mesh: each lip, eye, brow and nose point is one of its
vertices (the same anatomical place), the jaw 17 points spaced evenly along the face's
outline from ear to ear through the chin, as dlib's are.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import os
from dataclasses import dataclass

import numpy as np
from PIL import Image

from ..core.paths import asset_path

MODEL = "face_landmarker.task"
MAX_FACES = 8
WINDOW_SIDE = 96  # px: no window smaller than this is searched
MARGIN = 0.02  # of a window's side: a face nearer its edge than this is the next window's
#: The face's outline from the right ear (image left) down through the chin to the left.
OUTLINE = (127, 234, 93, 132, 58, 172, 136, 150, 149, 176, 148, 152, 377, 400, 378, 379,
           365, 397, 288, 361, 323, 454, 356)
#: dlib's points 17-67 as mesh vertices: brows (outer to inner, then inner to outer), the
#: nose's bridge and base, the eyes (from the outer corner, clockwise on the image), the
#: outer lips and the inner lips (from the image's left corner, clockwise).
IBUG_17_67 = (70, 63, 105, 66, 107, 336, 296, 334, 293, 300,
              168, 197, 5, 4, 98, 97, 2, 326, 327,
              33, 160, 158, 133, 153, 144, 362, 385, 387, 263, 373, 380,
              61, 40, 37, 0, 267, 270, 291, 321, 314, 17, 84, 91,
              78, 82, 13, 312, 308, 317, 14, 87)
#: The lips' contours, 20 vertices each, from the image's left corner over the top.
OUTER_LIPS = (61, 185, 40, 39, 37, 0, 267, 269, 270, 409, 291, 375, 321, 405, 314, 17, 84,
              181, 91, 146)
INNER_LIPS = (78, 191, 80, 81, 82, 13, 312, 311, 310, 415, 308, 324, 318, 402, 317, 14, 87,
              178, 88, 95)
#: Each iris (image left, then right): its centre and four points on its rim.
IRISES = ((468, 469, 470, 471, 472), (473, 474, 475, 476, 477))


@dataclass(frozen=True)
class DenseFace:
    points: np.ndarray  # (478, 2) image pixels, x right, y down; pixel (0, 0) spans [0, 1)

    def ibug68(self) -> np.ndarray:
        """The 68 points in dlib's (iBUG 300-W) layout."""
        return np.concatenate([_along(self.points[list(OUTLINE)], 17),
                               self.points[list(IBUG_17_67)]])

    def irises(self) -> np.ndarray:
        """(2, 3): each iris's centre x, y and radius (the mean distance to its rim)."""
        out = []
        for centre, *rim in IRISES:
            c = self.points[centre]
            out.append([*c, float(np.linalg.norm(self.points[rim] - c, axis=1).mean())])
        return np.array(out)

    def contours(self) -> dict[str, list]:
        """What a face model keeps of the dense mesh: the lips' contours and the irises."""
        return {"model": "mediapipe face landmarker (478 points)",
                "outer_lips": np.round(self.points[list(OUTER_LIPS)], 2).tolist(),
                "inner_lips": np.round(self.points[list(INNER_LIPS)], 2).tolist(),
                "irises": np.round(self.irises(), 2).tolist()}


def checked(data) -> dict:
    """A face model's "dense" entry (DenseFace.contours), checked: ValueError if it is not
    20 + 20 lip points and two irises."""
    try:
        out = {"model": str(data.get("model", ""))[:100],
               "outer_lips": np.asarray(data["outer_lips"], float).reshape(20, 2).tolist(),
               "inner_lips": np.asarray(data["inner_lips"], float).reshape(20, 2).tolist(),
               "irises": np.asarray(data["irises"], float).reshape(2, 3).tolist()}
    except (AttributeError, KeyError, TypeError, ValueError):
        raise ValueError('its "dense" entry is not 20 + 20 lip points and two irises') \
            from None
    if not all(np.isfinite(np.array(out[k])).all() for k in ("outer_lips", "inner_lips",
                                                           "irises")):
        raise ValueError('its "dense" entry holds something that is not a number')
    return out


def _along(path: np.ndarray, n: int) -> np.ndarray:
    """n points spaced evenly along a polyline, its ends included."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    at = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(at, s, path[:, k]) for k in (0, 1)], axis=1)


def available() -> bool:
    """Whether mediapipe is installed (the model ships with snhc-gl)."""
    try:
        import mediapipe  # noqa: F401 - whether it is there
    except ImportError:
        return False
    return True


@contextlib.contextmanager
def _quiet():
    """MediaPipe's C++ runtime logs to the process's stderr (not through Python): silenced
    while it loads and runs, so that a command still says one line."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    with open(os.devnull, "wb") as null:
        os.dup2(null.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


@functools.cache
def _landmarker():
    from mediapipe.tasks.python import vision
    from mediapipe.tasks.python.core.base_options import BaseOptions
    return opened(vision.FaceLandmarker, vision.FaceLandmarkerOptions(
        base_options=BaseOptions(model_asset_path=str(asset_path(MODEL))),
        running_mode=vision.RunningMode.IMAGE, num_faces=MAX_FACES))


def opened(task, options):
    """A MediaPipe task made from its options (quietly), closed when the process ends (a
    task needs an explicit close)."""
    with _quiet():
        made = task.create_from_options(options)

    def close() -> None:
        with _quiet():
            made.close()
    atexit.register(close)
    return made


def find_faces(image: Image.Image) -> list[DenseFace]:
    """Every face's dense landmarks, the largest first; [] if none. The model's detector
    looks for faces that fill much of what it is shown, so a wide photo (a scene, people
    side by side) is also searched in square windows across it, and, where nothing is
    found, in windows half as large; a face seen twice is kept once."""
    rgb = np.ascontiguousarray(np.asarray(image.convert("RGB")))
    h, w = rgb.shape[:2]
    found: list[DenseFace] = []
    for side in sorted({max(w, h), min(w, h), min(w, h) // 2}, reverse=True):
        if side < WINDOW_SIDE:
            continue
        for x0, y0 in _windows(w, h, side):
            crop = rgb[y0:y0 + side, x0:x0 + side]
            for face in _detect(crop):
                if side < max(w, h) and not _inside(face.points, crop.shape, MARGIN * side):
                    continue  # cut by the window's edge: its own window sees it whole
                face = DenseFace(face.points + [x0, y0])
                if not any(_same(face, other) for other in found):
                    found.append(face)
    return sorted(found, key=lambda f: -np.ptp(f.points[:, 0]) * np.ptp(f.points[:, 1]))


def _inside(points: np.ndarray, shape: tuple, margin: float) -> bool:
    h, w = shape[:2]
    return bool((points.min(0) >= margin).all() and points[:, 0].max() <= w - margin
                and points[:, 1].max() <= h - margin)


def _windows(w: int, h: int, side: int) -> list[tuple[int, int]]:
    """Top-left corners of square windows of `side` (the whole photo where it is larger)
    covering a w x h photo, half a window apart."""
    if side >= max(w, h):
        return [(0, 0)]
    def starts(n):
        return sorted({*range(0, max(n - side, 0) + 1, max(side // 2, 1)), max(n - side, 0)})
    return [(x, y) for y in starts(h) for x in starts(w)]


def _same(a: DenseFace, b: DenseFace) -> bool:
    size = max(np.ptp(a.points[:, 0]), np.ptp(b.points[:, 0]))
    return np.linalg.norm(a.points.mean(0) - b.points.mean(0)) < 0.3 * size


def _detect(rgb: np.ndarray) -> list[DenseFace]:
    """The faces the model finds in an image (its pixels' coordinates)."""
    import mediapipe as mp
    h, w = rgb.shape[:2]
    with _quiet():
        found = _landmarker().detect(mp.Image(image_format=mp.ImageFormat.SRGB,
                                              data=np.ascontiguousarray(rgb)))
    return [DenseFace(np.array([[p.x * w, p.y * h] for p in marks], float))
            for marks in found.face_landmarks]
