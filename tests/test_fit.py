"""Fitting the model to photos, hand-given feature points, and composing into a scene."""

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageOps

pytest.importorskip("dlib")

from snhc_gl import pipeline  # noqa: E402
from snhc_gl.app.cli import main  # noqa: E402
from snhc_gl.core.errors import SnhcError  # noqa: E402
from snhc_gl.engine import SayOptions  # noqa: E402
from snhc_gl.engine.request import Look, Targets
from snhc_gl.face import fit, landmarks, sources
from snhc_gl.face.model import Face, default_face  # noqa: E402

PHOTO = default_face().photo


@pytest.fixture(scope="module")
def base():
    face = fit.fit_photo(PHOTO).face
    iod = np.linalg.norm(face.point("3.5") - face.point("3.6"))
    return face, iod


def mpeg(face):
    return [n for n in face.names if n[0].isdigit()]


@pytest.mark.long
def test_fitted_points_lie_on_the_landmarks_they_come_from(base):
    face, iod = base
    lm = landmarks.find_landmarks(Image.open(PHOTO))[0][0]  # the model the fit used
    expected = fit.known_from_landmarks(lm)
    for name, p in expected.items():
        assert np.linalg.norm(face.point(name) - p) <= 0.03 * iod, name


def test_the_bundled_model_is_what_fit_makes():
    # made with dlib's landmarks (its identity names it in every stream written for it)
    face = fit.fit_photo(PHOTO, model=landmarks.LANDMARK_MODELS[1]).face
    assert np.allclose(face.neutral, default_face().neutral, atol=0.01)


def transformed_fit(tmp_path, image, name):
    path = tmp_path / name
    image.save(path)
    return fit.fit_photo(path).face


def test_mirrored_photo_gives_the_mirrored_model(base, tmp_path):
    face, iod = base
    w = face.size[0]
    m = transformed_fit(tmp_path, ImageOps.mirror(Image.open(PHOTO)), "m.png")
    for n in mpeg(face):
        x, y = face.point(n)
        assert np.linalg.norm(m.point(fit.mirror_name(n)) - [w - x, y]) <= 0.03 * iod, n


@pytest.mark.parametrize("k", [0.5, 2.0])
def test_scaled_photo_gives_the_scaled_model(base, tmp_path, k):
    face, iod = base
    im = Image.open(PHOTO)
    s = transformed_fit(tmp_path, im.resize((round(im.width * k), round(im.height * k)),
                                            Image.LANCZOS), "s.png")
    for n in mpeg(face):  # brows included: the landmark-derived box steadies them
        assert np.linalg.norm(s.point(n) - face.point(n) * k) <= 0.03 * iod * k, n


def test_rotated_photo_gives_the_rotated_model(base, tmp_path):
    face, iod = base
    im = Image.open(PHOTO)
    r = transformed_fit(tmp_path, im.rotate(10, resample=Image.BICUBIC), "r.png")
    a = np.radians(10)
    centre = np.array(im.size) / 2
    rot = np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])  # y down, ccw turn
    for n in mpeg(face):
        assert np.linalg.norm(r.point(n) - ((face.point(n) - centre) @ rot.T + centre)) \
            <= 0.03 * iod, n


@pytest.mark.long
def test_greyscale_rgba_exif_small_and_large_photos(base, tmp_path):
    face, iod = base
    im = Image.open(PHOTO)
    names = mpeg(face)

    def gap(f, k=1.0):
        return max(np.linalg.norm(f.point(n) - face.point(n) * k) for n in names)
    for name, img in (("g.png", im.convert("L")), ("a.png", im.convert("RGBA"))):
        assert gap(transformed_fit(tmp_path, img, name)) <= 0.03 * iod
    turned = im.rotate(90, expand=True)  # stored on its side, EXIF says turn it back
    exif = Image.Exif()
    exif[0x0112] = 6
    turned.save(tmp_path / "e.jpg", exif=exif, quality=95)
    f = fit.fit_photo(tmp_path / "e.jpg").face
    assert f.size == face.size
    assert gap(f) <= 0.03 * iod
    small = transformed_fit(tmp_path, im.resize((200, 234)), "small.png")
    assert small.size == (200, 234)
    big = transformed_fit(tmp_path, im.resize((3400, 3984)), "big.png")
    k = 3400 / 512
    for n in ("3.5", "3.6", "2.2", "8.3"):
        assert np.linalg.norm(big.point(n) - face.point(n) * k) <= 0.03 * iod * k


@pytest.mark.long
def test_several_faces_the_largest_by_default_with_a_warning(tmp_path, caplog, capsys):
    im = Image.open(PHOTO)
    two = Image.new("RGB", (512 + 256, 600), (90, 120, 160))
    two.paste(im, (0, 0))
    two.paste(im.resize((256, 300)), (512, 150))
    two.save(tmp_path / "two.png")
    assert main(["fit", str(tmp_path / "two.png"), "-o", str(tmp_path / "a.json")]) == 0
    err = capsys.readouterr().err
    assert "found 2 faces" in err
    first = Face.load(tmp_path / "a.json")
    assert first.point("3.5")[0] < 512
    assert main(["fit", str(tmp_path / "two.png"), "--face-index", "1", "-o",
                 str(tmp_path / "b.json")]) == 0
    assert Face.load(tmp_path / "b.json").point("3.5")[0] > 512
    assert main(["fit", str(tmp_path / "two.png"), "--face-index", "2", "-o",
                 str(tmp_path / "c.json")]) == 2
    assert "out of range" in capsys.readouterr().err


def test_no_face_is_bad_input(tmp_path, capsys):
    Image.new("RGB", (300, 300), (40, 90, 160)).save(tmp_path / "sky.png")
    assert main(["fit", str(tmp_path / "sky.png"), "-o", str(tmp_path / "f.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no face found" in err
    assert not (tmp_path / "f.json").exists()


def test_feature_points_by_hand(tmp_path, base, capsys):
    face, iod = base
    given = {n: face.point(n).tolist() for n in ("2.1", "2.2", "2.3", "2.4", "2.5", "3.5",
                                                 "3.6", "4.1", "4.2", "4.5", "4.6", "8.1",
                                                 "8.2", "8.3", "8.4", "9.15", "9.3")}
    (tmp_path / "p.json").write_text(json.dumps(given))
    assert main(["fit", str(PHOTO), "--points", str(tmp_path / "p.json"), "-o",
                 str(tmp_path / "hand.json")]) == 0
    hand = Face.load(tmp_path / "hand.json")
    for n, p in given.items():
        assert np.allclose(hand.point(n), p, atol=0.01) or n in ("2.2", "2.3")
    assert np.abs(hand.neutral - face.neutral).max() < 0.5 * iod  # a plausible whole face
    (tmp_path / "bad.json").write_text(json.dumps({"nose": [1, 2]}))
    assert main(["fit", str(PHOTO), "--points", str(tmp_path / "bad.json"), "-o",
                 str(tmp_path / "x.json")]) == 2
    assert "nose" in capsys.readouterr().err


def test_preview_png_draws_the_fit(tmp_path):
    assert main(["fit", str(PHOTO), "--preview-png", str(tmp_path / "fit.png")]) == 0
    img = np.asarray(Image.open(tmp_path / "fit.png").convert("RGB")).astype(int)
    green = (img[..., 1] > 200) & (img[..., 0] < 120) & (img[..., 2] < 120)
    assert green.sum() > 2000  # the mesh lines


def test_a_degenerate_hand_edited_model_is_rejected_by_name(tmp_path):
    face = default_face()
    face.save(tmp_path / "f.json")
    (tmp_path / face.photo.name).write_bytes(face.photo.read_bytes())
    data = json.loads((tmp_path / "f.json").read_text())
    a, b, c = data["triangles"][40]
    data["vertices"][c] = [(data["vertices"][a][0] + data["vertices"][b][0]) / 2,
                           (data["vertices"][a][1] + data["vertices"][b][1]) / 2]
    (tmp_path / "f.json").write_text(json.dumps(data))
    with pytest.raises(SnhcError) as err:
        Face.load(tmp_path / "f.json")
    msg = str(err.value)
    assert "triangle" in msg and data["names"][c] in msg


def test_say_with_a_photo_fits_it_once_and_caches_it(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    photo = tmp_path / "someone.jpg"
    Image.open(PHOTO).resize((384, 450)).save(photo)
    pipeline.say("Hi.", SayOptions(targets=Targets(trace=tmp_path / "t.json"), look=Look(face=photo)))
    cached = list((tmp_path / "cache" / "snhc-gl" / "faces").glob("*.face.json"))
    assert len(cached) == 1
    assert cached[0].name.endswith(f"-v{fit.FIT_VERSION}.face.json")  # refit when fit changes
    assert json.loads((tmp_path / "t.json").read_text())["size"] == [384, 450]
    stamp = cached[0].stat().st_mtime
    pipeline.say("Hi.", SayOptions(targets=Targets(trace=tmp_path / "t.json"), look=Look(face=photo)))
    assert cached[0].stat().st_mtime == stamp  # used, not refitted
    # the entry is the photo's bytes: a copy draws itself, whatever became of the first
    copy = tmp_path / "copy.jpg"
    copy.write_bytes(photo.read_bytes())
    Image.open(PHOTO).resize((384, 450)).transpose(Image.FLIP_LEFT_RIGHT).save(photo)
    assert sources.load_face(copy).photo == copy


def test_composition_bad_input(tmp_path, capsys):
    Image.new("RGB", (320, 240)).save(tmp_path / "s.png")
    for args, msg in ((["--place", "1,2,3"], "needs --background"),
                      (["--background", str(tmp_path / "s.png"), "--place", "a,b"], "X,Y,SCALE"),
                      (["--background", str(tmp_path / "nope.png")], "does not exist"),
                      (["--background", str(tmp_path / "s.png"), "--renderer", "cpu"],
                       "needs --renderer gl")):
        assert main(["say", "hi", "-o", str(tmp_path / "o.mp4")] + args) == 2
        assert msg in capsys.readouterr().err


@pytest.mark.long
def test_a_small_face_in_a_large_scene_is_found(base, tmp_path):
    face, iod = base
    scene = Image.new("RGB", (2600, 2000), (100, 130, 160))
    k = 170 / 512
    scene.paste(Image.open(PHOTO).resize((170, 199), Image.LANCZOS), (1800, 1300))
    f = transformed_fit(tmp_path, scene, "scene.png")
    for n in ("9.3", "3.5", "3.6", "2.2"):
        want = face.point(n) * k + [1800, 1300]
        assert np.linalg.norm(f.point(n) - want) <= 0.05 * iod * k + 1, n


ASTRONAUT = Path(__file__).parent / "fixtures" / "astronaut.jpg"


@pytest.mark.long
def test_a_second_face_fits_invariantly_under_mirror_scale_and_turn(tmp_path):
    """The NASA astronaut portrait (public domain): mirrored, 0.5x, 2x and 10-degree turned
    copies give the correspondingly transformed model within 3% of the eye distance."""
    im = Image.open(ASTRONAUT)
    face = fit.fit_photo(ASTRONAUT).face
    iod = np.linalg.norm(face.point("3.5") - face.point("3.6"))
    w = im.width
    m = transformed_fit(tmp_path, ImageOps.mirror(im), "m.png")
    a = np.radians(10)
    centre = np.array(im.size) / 2
    rot = np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
    r = transformed_fit(tmp_path, im.rotate(10, resample=Image.BICUBIC), "r.png")
    scaled = {k: transformed_fit(tmp_path, im.resize((round(w * k), round(im.height * k)),
                                                     Image.LANCZOS), f"s{k}.png")
              for k in (0.5, 2.0)}
    for n in mpeg(face):
        x, y = face.point(n)
        assert np.linalg.norm(m.point(fit.mirror_name(n)) - [w - x, y]) <= 0.03 * iod, n
        assert np.linalg.norm(r.point(n) - ((face.point(n) - centre) @ rot.T + centre)) \
            <= 0.03 * iod, n
        for k, s in scaled.items():
            assert np.linalg.norm(s.point(n) - face.point(n) * k) <= 0.03 * iod * k, (k, n)


def test_a_face_cut_by_the_frame_fits(base, tmp_path):
    face, iod = base
    im = Image.open(PHOTO)
    cut = transformed_fit(tmp_path, im.crop((175, 0, im.width, im.height)), "cut.png")
    assert cut.neutral[:, 0].min() < 0  # its left side reaches off the photo
    for n in ("3.5", "3.6", "2.2", "9.3", "8.3"):
        assert np.linalg.norm(cut.point(n) - face.point(n) + [175, 0]) <= 0.03 * iod, n


def test_fit_prints_its_quality_and_marks_what_the_relaxation_moved(tmp_path, capsys):
    face = default_face()
    lm = face.landmarks.copy()
    c = (lm[48] + lm[54]) / 2
    lm[48:68, 0] = c[0] + 1.5 * (lm[48:68, 0] - c[0])  # a far wider smile than the photo's
    points = {n: p.tolist() for n, p in fit.known_from_landmarks(lm).items()}
    (tmp_path / "p.json").write_text(json.dumps(points))
    assert main(["fit", str(PHOTO), "--points", str(tmp_path / "p.json"), "-o",
                 str(tmp_path / "f.json"), "--preview-png", str(tmp_path / "fit.png")]) == 0
    line = next(x for x in capsys.readouterr().err.splitlines() if x.startswith("fit:"))
    assert "minimum angle" in line and "largest correction" in line
    moved = int(line.split("(")[1].split()[0])
    assert moved >= 1
    img = np.asarray(Image.open(tmp_path / "fit.png").convert("RGB")).astype(int)
    orange = (img[..., 0] > 230) & (np.abs(img[..., 1] - 150) < 20) & (img[..., 2] < 40)
    assert orange.sum() > 20 * moved  # a ring round each moved vertex
    red = (img[..., 0] > 150) & (img[..., 1] < 90) & (img[..., 2] < 90)
    assert red.sum() > 10  # the thinnest triangles filled
