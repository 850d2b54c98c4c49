"""The dense landmark model (face/dense.py: MediaPipe's face landmarker), the fit's default
where installed: its 68 points agree with dlib's, the independent model, on both photos;
the face model keeps its lips' contours and irises; the eye layer takes its irises; dlib
is the fallback; and the C++ runtime's logging never reaches the user's terminal."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mediapipe")
pytest.importorskip("dlib")

from conftest import CLI  # noqa: E402
from snhc_gl.face import dense, eyes, fit, landmarks  # noqa: E402
from snhc_gl.face.model import Face  # noqa: E402
from snhc_gl.face.pictures import load_photo  # noqa: E402

PHOTOS = [Path(__file__).resolve().parents[1] / "assets" / "grace_hopper.jpg",
          Path(__file__).parent / "fixtures" / "astronaut.jpg"]
PARTS = {"jaw": range(0, 17), "brows": range(17, 27), "nose": range(27, 36),
         "eyes": range(36, 48), "lips": range(48, 68)}


@pytest.mark.long
@pytest.mark.parametrize("photo", PHOTOS, ids=lambda p: p.stem)
def test_its_68_points_lie_where_dlibs_do(photo):
    image = load_photo(photo)
    mine, theirs = dense.find_faces(image)[0].ibug68(), landmarks.find_faces(image)[0]
    iod = np.linalg.norm(theirs[36:42].mean(0) - theirs[42:48].mean(0))
    apart = np.linalg.norm(mine - theirs, axis=1) / iod
    for part, idx in PARTS.items():  # means within 8% of the eye distance, each within 15%
        assert apart[list(idx)].mean() < 0.08 and apart[list(idx)].max() < 0.15, part


def test_a_fit_keeps_the_lips_and_irises_and_the_eye_layer_uses_them(tmp_path):
    fitted = fit.fit_photo(PHOTOS[1])
    assert fitted.quality.landmarks == landmarks.LANDMARK_MODELS[0]
    assert "landmarks by MediaPipe's face landmarker" in fitted.quality.summary()
    fitted.face.save(tmp_path / "astro.face.json")
    face = Face.load(tmp_path / "astro.face.json", PHOTOS[1])
    assert face.dense == fitted.face.dense and len(face.dense["inner_lips"]) == 20
    iod = np.linalg.norm(face.point("3.5") - face.point("3.6"))
    for k, eye in enumerate(eyes.of_face(face)):
        centre, radius = face.iris(k)
        assert np.allclose(eye.iris, centre) and eye.radius == radius
        assert 0.06 * iod < radius < 0.14 * iod  # a human iris: about 0.09 eye distances


def test_without_mediapipe_dlib_fits(monkeypatch):
    monkeypatch.setattr(dense, "available", lambda: False)
    fitted = fit.fit_photo(PHOTOS[1])
    assert fitted.quality.landmarks == landmarks.LANDMARK_MODELS[1] and fitted.face.dense is None


@pytest.mark.process
def test_the_runtimes_logging_stays_off_the_terminal(tmp_path):
    import subprocess
    r = subprocess.run([*CLI, "fit", str(PHOTOS[1]), "-o", str(tmp_path / "a.face.json")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert [ln for ln in r.stderr.splitlines() if not ln.startswith(("fit:", "wrote",
                                                                      "snhc-gl: warning"))] == []


def test_a_face_model_with_a_damaged_dense_entry_is_one_line(tmp_path):
    import json
    from snhc_gl.core.errors import SnhcError
    from snhc_gl.face.model import default_face
    src = default_face().photo.with_suffix(".face.json")
    data = json.loads(src.read_text())
    data.update(photo=str(default_face().photo), dense={"irises": "x"})
    (tmp_path / "bad.face.json").write_text(json.dumps(data))
    with pytest.raises(SnhcError, match='its "dense" entry is not 20 . 20 lip points'):
        Face.load(tmp_path / "bad.face.json")


def test_a_wide_photo_of_two_people_finds_both_the_larger_first():
    from PIL import Image
    one = load_photo(PHOTOS[1])
    two = Image.new("RGB", (one.width * 2, one.height))
    two.paste(one, (0, 0))
    two.paste(one.resize((one.width // 2, one.height // 2)), (one.width, 100))
    faces = dense.find_faces(two)
    widths = [np.ptp(f.points[:, 0]) for f in faces]
    assert len(faces) == 2 and 1.8 < widths[0] / widths[1] < 2.2
    assert faces[1].points[:, 0].min() > one.width  # the small one, in the right half


def test_fit_can_be_told_which_landmarks(tmp_path, monkeypatch, capsys):
    from snhc_gl.app.cli import main
    assert main(["fit", str(PHOTOS[1]), "-o", str(tmp_path / "a.json"), "--landmarks",
                 "dlib"]) == 0
    assert "landmarks by dlib's 68-point model" in capsys.readouterr().err
    assert Face.load(tmp_path / "a.json").dense is None  # dlib keeps no contours
    monkeypatch.setattr(dense, "available", lambda: False)
    assert main(["fit", str(PHOTOS[1]), "-o", str(tmp_path / "b.json"), "--landmarks",
                 "mediapipe"]) == 2
    assert capsys.readouterr().err.strip() == ("snhc-gl: the dense landmarks need mediapipe: "
                                               "pip install 'snhc-gl[fit]' (or fit with "
                                               "--landmarks dlib)")
    assert not (tmp_path / "b.json").exists()
