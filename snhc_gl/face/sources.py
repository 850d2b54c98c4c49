"""Where a face comes from: the bundled one, a face model file (FACE.json), a drawn
character (character.py: character:NAME, a folder or its character.json), or a photo, with
its model beside it (PHOTO.face.json) or fitted now (fit.py) and cached by the photo's hash
and the fitting code's version (in $XDG_CACHE_HOME/snhc-gl/faces)."""

from __future__ import annotations

import logging
from pathlib import Path

from ..core.errors import SnhcError
from ..core.limits import json_of
from ..core.paths import cache_folder
from .character import is_character, load_character
from .model import Face, default_face

log = logging.getLogger("snhc_gl")


def fit_face(photo: Path, points: Path | None = None, face_index: int = 0,
             warn=None, landmarks: str | None = None) -> "fit.Fitted":
    """Fit the model to a photo (landmarks, or feature points from a JSON file): the face
    and the fit's quality; what is worth a warning goes to `warn` (default: logged);
    `landmarks`: "mediapipe" or "dlib" (default: the best installed, landmarks.find_landmarks)."""
    from . import fit, landmarks as landmark_models
    photo = Path(photo)
    if not photo.is_file():
        raise SnhcError(f"{photo} does not exist or is not a file")
    known = None
    if points is not None:
        try:
            known = fit.known_points(json_of(Path(points).read_bytes(),
                                             f"the feature points {points}"))
        except (OSError, ValueError, AttributeError, TypeError) as exc:
            raise SnhcError(f"cannot read the feature points {points}: {exc}; give JSON of MPEG-4 "
                            'names to [x, y] pixels, e.g. {"3.5": [300, 190], ...}') from None
    if landmarks not in (None, *landmark_models.LANDMARK_NAMES):
        raise SnhcError(f"--landmarks {landmarks!r} is not one of "
                        f"{', '.join(landmark_models.LANDMARK_NAMES)}")
    model = None if landmarks is None else \
        landmark_models.LANDMARK_MODELS[landmark_models.LANDMARK_NAMES.index(landmarks)]
    return fit.fit_photo(photo, known, face_index,
                         warn=warn or (lambda m: log.warning("%s", m)), model=model)


def load_face(path: Path | None, face_index: int = 0) -> Face:
    """The bundled face; a face model (.json); a drawn character; or a photo, with its
    model beside it (PHOTO.face.json) or fitted now and cached by the photo's hash."""
    if path is None:
        return default_face()
    if is_character(path):
        return load_character(path)
    path = Path(path)
    if not path.is_file():
        raise SnhcError(f"the face {path} does not exist or is not a file")
    if path.suffix.lower() == ".json":
        return Face.load(path)
    from .pictures import load_photo
    load_photo(path)  # a clear error for what is not an image
    beside = path.with_suffix(".face.json")
    if beside.is_file():
        return Face.load(beside)
    import hashlib
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:20]
    from .fit import FIT_VERSION  # a fit by older fitting code is not reused
    cached = cache_folder("faces") / f"{digest}-{face_index}-v{FIT_VERSION}.face.json"
    if cached.is_file():
        try:  # the entry is keyed by these bytes: it draws this photo, not the one first fitted
            return Face.load(cached, photo=path)
        except SnhcError:
            pass  # a stale or broken cache entry: fit again
    face = fit_face(path, None, face_index).face
    try:
        cached.parent.mkdir(parents=True, exist_ok=True)
        face.save_atomic(cached)
    except OSError:
        pass  # no cache is no error
    return face
