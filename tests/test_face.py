"""The face object: mesh counts, validation, FAPU, FAP influence."""

import json

import numpy as np
import pytest

from snhc_gl.core.errors import SnhcError
from snhc_gl.core.fap import fap_vector, viseme_faps
from snhc_gl.face.model import Face, default_face, signed_areas, validate_mesh


@pytest.fixture(scope="module")
def face():
    return default_face()


def test_mesh_has_the_papers_counts(face):
    assert face.neutral.shape == (85, 2)
    assert face.triangles.shape == (144, 3)
    assert len(set(map(tuple, np.sort(face.triangles, axis=1)))) == 144


def test_every_vertex_is_used_and_triangles_share_one_orientation(face):
    assert set(face.triangles.ravel()) == set(range(85))
    area = signed_areas(face.neutral, face.triangles)
    assert np.all(area < 0) or np.all(area > 0)


REQUIRED = ["2.1", "2.2", "2.3", "2.4", "2.5", "8.1", "8.2", "8.3", "8.4", "3.1", "3.2", "3.3",
            "3.4", "3.5", "3.6", "4.1", "4.2", "4.3", "4.4", "4.5", "4.6", "9.15"]


def test_feature_points_carry_mpeg4_names(face):
    pts = face.feature_points(face.neutral)
    assert set(REQUIRED) <= set(pts)
    p = {k: np.array(v) for k, v in pts.items()}
    # the face's left is the image's right
    assert p["3.5"][0] > p["3.6"][0] and p["8.3"][0] > p["8.4"][0]
    assert p["4.1"][1] < p["3.1"][1] < p["3.3"][1] < p["9.15"][1] < p["2.2"][1] < p["2.1"][1]


def test_fapu_from_the_feature_points(face):
    f = face.fapu
    p = face.point
    assert f.MNS0 == pytest.approx(p("2.2")[1] - p("9.15")[1])
    assert f.MW0 == pytest.approx(p("8.3")[0] - p("8.4")[0])
    assert f.ES0 == pytest.approx(p("3.5")[0] - p("3.6")[0])
    for v in f.as_dict().values():
        assert v > 0
    assert 0.3 < f.MW0 / f.ES0 < 1.2  # a human face's proportions


def test_neutral_mouth_is_closed(face):
    for upper, lower in (("2.2", "2.3"), ("2.6", "2.8"), ("2.7", "2.9")):
        assert np.allclose(face.point(upper), face.point(lower))


def test_open_jaw_moves_the_chin_down_by_value_times_mns(face):
    v = face.deform(fap_vector({3: 512}))
    moved = v - face.neutral
    assert moved[face.index["2.1"]] == pytest.approx([0, face.fapu.MNS0 / 2])
    assert np.allclose(moved[[face.index[n] for n in ("ring.00", "ring.09")]], 0)


def test_stretch_left_corner_moves_the_image_right(face):
    v = face.deform(fap_vector({53: 100}))
    d = v[face.index["8.3"]] - face.point("8.3")
    assert d == pytest.approx([face.fapu.MW0 * 100 / 1024, 0])


def test_no_viseme_folds_the_mesh(face):
    area0 = np.sign(signed_areas(face.neutral, face.triangles))
    for v, faps in viseme_faps().items():
        area = signed_areas(face.deform(faps), face.triangles)
        assert np.all(np.sign(area) == area0), f"viseme {v} flips a triangle"


def test_validation_rejects_broken_models(tmp_path, face):
    model = tmp_path / "face.json"
    face.save(model)
    data = json.loads(model.read_text())
    (tmp_path / face.photo.name).write_bytes(face.photo.read_bytes())
    Face.load(model)  # a faithful copy loads

    def broken(change):
        d = json.loads(json.dumps(data))
        change(d)
        model.write_text(json.dumps(d))
        with pytest.raises(SnhcError):
            Face.load(model)

    broken(lambda d: d["vertices"].pop())
    broken(lambda d: d["triangles"].pop())
    broken(lambda d: d["triangles"][0].reverse())
    broken(lambda d: d["vertices"].__setitem__(0, [-5, 10]))
    broken(lambda d: d.pop("names"))
    model.write_text("{not json")
    with pytest.raises(SnhcError):
        Face.load(model)


def test_degenerate_triangle_is_rejected(face):
    v = face.neutral.copy()
    a, b, c = face.triangles[0]
    v[c] = (v[a] + v[b]) / 2
    with pytest.raises(SnhcError):
        validate_mesh(v, face.triangles, face.size)


def test_what_is_worked_out_from_a_face_goes_with_it():
    # A server loads a face for every clip: what is made from one (its photo's pixels, the
    # matte, the eye layer, the mouth's interior) must not outlive it in a cache.
    import gc
    import weakref
    from snhc_gl.core.paths import asset_path
    from snhc_gl.face import lips, matte
    from snhc_gl.face.model import Face
    from snhc_gl.render import FrameGeometry
    from snhc_gl.render.gl import GlRenderer
    face = Face.load(asset_path("grace_hopper.face.json"))
    r = GlRenderer(face, (128, 150), matte=matte.matte_of(face))
    r.render_frame(FrameGeometry.of(face, np.zeros(69)))
    r.close()
    assert lips.colours(face) is lips.colours(face)  # made once a face
    gone = weakref.ref(face)
    del face, r
    gc.collect()
    assert gone() is None
