"""Regenerate assets/grace_hopper.matte.png, the bundled face's person matte (face/matte.py:
MediaPipe's selfie segmentation on its head-and-shoulders box, refined by a guided filter),
so that composed and transparent output cut the bundled face's person out without the fit
extra. Needs mediapipe (`pip install '.[fit]'`).

    python scripts/make_matte.py
"""

from pathlib import Path

import numpy as np
from PIL import Image

from snhc_gl.face import matte
from snhc_gl.face.model import default_face
from snhc_gl.face.pictures import load_photo


def main() -> None:
    face = default_face()
    alpha = matte.person(np.asarray(load_photo(face.photo)), face)
    out = matte.beside(Path(face.photo))
    Image.fromarray(np.rint(alpha * 255).astype(np.uint8), "L").save(out, optimize=True)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
