"""68-point face landmarks (iBUG layout) with dlib: the `fit` extra (dlib-bin and
face-recognition-models, whose model's training data, iBUG 300-W, forbids commercial use).

Large photos are searched at a reduced size and the landmarks mapped back; a face tilted
too far for the frontal detector is looked for again in copies turned by +-20 degrees.
"""

from __future__ import annotations

import functools

import numpy as np
from PIL import Image

from .errors import SnhcError

SEARCH_SIDE = 1200  # photos are searched at most this large
TURNS = (0.0, 20.0, -20.0)  # degrees, tried in this order until a face is found


@functools.cache
def _models():
    try:
        import dlib
        import face_recognition_models
    except ImportError:
        raise SnhcError("fitting a new face needs the landmark model: pip install "
                        "'snhc-gl[fit]' (or give the feature points with --points)") from None
    return (dlib.get_frontal_face_detector(),
            dlib.shape_predictor(face_recognition_models.pose_predictor_model_location()))


def _rotate(points: np.ndarray, degrees: float, centre: np.ndarray) -> np.ndarray:
    a = np.radians(degrees)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return (points - centre) @ rot.T + centre


def find_faces(image: Image.Image) -> list[np.ndarray]:
    """(68, 2) landmark arrays in image pixels, the largest face first; [] if none."""
    import dlib
    detector, predictor = _models()
    rgb = image.convert("RGB")
    for turn in TURNS:
        # PIL turns counter-clockwise for positive angles (y down): a point p of the turned
        # image is _rotate(p, turn) in the original.
        turned = rgb if turn == 0 else rgb.rotate(turn, resample=Image.BICUBIC)
        scale = min(1.0, SEARCH_SIDE / max(turned.size))
        small = turned if scale == 1 else turned.resize(
            (round(turned.width * scale), round(turned.height * scale)), Image.BILINEAR)
        pixels = np.asarray(turned)
        upsample = 1 if max(small.size) < 800 else 0
        rects = detector(np.asarray(small), upsample)
        if not len(rects):
            continue
        faces = []
        for r in sorted(rects, key=lambda r: -r.area()):
            big = dlib.rectangle(int(r.left() / scale), int(r.top() / scale),
                                 int(r.right() / scale), int(r.bottom() / scale))
            shape = predictor(pixels, big)
            pts = np.array([[p.x, p.y] for p in shape.parts()], float)
            if turn:
                pts = _rotate(pts, -turn, np.array(turned.size) / 2)
            faces.append(pts)
        return faces
    return []
