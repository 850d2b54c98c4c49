"""How far the mouth opens, as users see it (coarticulated, the default tween): the inner
lips' gap at each /AA/ and /IY/ against the mouth's width at rest, on the bundled face and
on a fitted photo. Lip-position studies of American English vowels (Fromkin 1964) put /a/
near 0.3 of the width and /i/ near 0.15 (scripts/make_visemes.py calibrates to them)."""

from pathlib import Path

import numpy as np
import pytest

from snhc_gl.animation import animate
from snhc_gl.engine import GestureOptions, prepare
from snhc_gl.face.model import default_face

OPEN_A = "Bob, father, want a hot pot of coffee?"
CLOSE_I = "See me eat the cheese, please, Lee."
ASTRONAUT = Path(__file__).parent / "fixtures" / "astronaut.jpg"


def peaks(face, text: str, symbol: str) -> np.ndarray:
    """The widest inner-lip gap (2.2 to 2.3) during each `symbol`, in rest mouth widths
    (8.3 to 8.4)."""
    perf = prepare(text, 0, gestures=GestureOptions(head="none", gaze="none", blinks=False,
                                                    brows=False))
    frames = animate.animate(perf.timeline, perf.duration, 30, perf.gestures)
    top, low = face.index["2.2"], face.index["2.3"]
    rest = face.deform(np.zeros_like(frames[0].faps))
    width = np.linalg.norm(rest[face.index["8.3"]] - rest[face.index["8.4"]])
    gap = np.array([(lambda v: v[low, 1] - v[top, 1])(face.deform(f.faps)) for f in frames])
    return np.array([gap[[k for k in range(len(frames)) if s.start <= k / 30 <= s.end]].max()
                     for s in perf.timeline if s.symbol == symbol]) / width


@pytest.fixture(scope="module")
def astronaut():
    pytest.importorskip("dlib")
    from snhc_gl.face.fit import fit_photo
    return fit_photo(ASTRONAUT).face


def test_the_bundled_face_opens_as_people_do():
    a, i = peaks(default_face(), OPEN_A, "AA"), peaks(default_face(), CLOSE_I, "IY")
    assert len(a) == 6 and len(i) == 6
    assert 0.25 <= a.min() and a.max() <= 0.40, a
    assert 0.08 <= i.min() and i.max() <= 0.20, i
    assert np.median(a) > 2 * np.median(i)  # an open vowel against a close one


def test_a_fitted_photo_opens_as_far_for_its_size(astronaut):
    # A smiling photo's mouth is wide at rest: its openings are a smaller share of it, but
    # the typical /AA/ and /IY/ still part as far as people's.
    a, i = peaks(astronaut, OPEN_A, "AA"), peaks(astronaut, CLOSE_I, "IY")
    assert 0.25 <= np.median(a) <= 0.40 and 0.08 <= np.median(i) <= 0.20, (a, i)
    assert a.min() >= 0.2 and a.max() <= 0.40


def test_the_cavity_is_darkest_at_the_back_and_lit_toward_the_lips():
    """An open /AA/ on the bundled face: inside the opening, away from the teeth, the middle
    (the back of the mouth) is darker than the ring just inside the lips (not flat black)."""
    from snhc_gl.core.fap import constrain, viseme_faps
    from snhc_gl.face.affine import polygon_mask
    from snhc_gl.render import FrameGeometry, lip_curve
    from snhc_gl.render.gl import GlRenderer
    face = default_face()
    geometry = FrameGeometry.of(face, constrain(viseme_faps()[10]))
    renderer = GlRenderer(face, face.size)
    grey = renderer.render_frame(geometry)[..., :3].astype(float).mean(2)
    renderer.close()
    loop = np.concatenate([geometry.vertices, geometry.lips])[list(lip_curve.layout(face).loop)]
    centre = loop.mean(0)
    h, w = grey.shape
    opening = polygon_mask(loop, (h, w))
    inner = polygon_mask(centre + (loop - centre) * 0.45, (h, w))
    rim = opening & ~polygon_mask(centre + (loop - centre) * 0.8, (h, w))
    dark = grey < 90  # the teeth are lighter than any of the cavity
    back, lit = grey[inner & dark].mean(), grey[rim & dark].mean()
    assert (inner & dark).sum() > 50 and (rim & dark).sum() > 50
    assert back < 25 and lit > back + 12, (back, lit)


@pytest.mark.parametrize("shape", [(256, 256, 4), (64, 256, 4), (256, 32, 4)])
def test_the_mouths_mipmaps_made_here_are_the_ones_gl_makes(shape):
    from snhc_gl.render.gl import create_context
    from snhc_gl.render.texels import mip_levels
    picture = np.random.default_rng(sum(shape)).integers(0, 256, shape, np.uint8)
    ctx = create_context()
    try:
        tex = ctx.texture(shape[1::-1], 4, picture.tobytes())
        tex.build_mipmaps()
        levels = mip_levels(picture)
        assert len(levels) == 9 and levels[-1].shape == (1, 1, 4)
        for i, level in enumerate(levels):
            gl = np.frombuffer(tex.read(level=i), np.uint8).reshape(level.shape)
            assert np.array_equal(gl, level), f"level {i}"
    finally:
        ctx.release()
    assert [m.shape[:2] for m in mip_levels(np.zeros((6, 9, 3)))] == [(6, 9), (3, 4), (1, 2),
                                                                      (1, 1)]  # as GL's


def parting(face, jaw: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`face` drawn at its photo's size with the jaw dropped `jaw` units and with it shut
    (luminance of each, head, eyes and all else still), and the pixels inside the lips'
    opening when dropped."""
    from snhc_gl.render import FrameGeometry, lip_curve
    from snhc_gl.face.affine import polygon_mask
    from snhc_gl.render.gl import GlRenderer
    r = GlRenderer(face, face.size)
    try:
        lum = []
        for value in (0, jaw):
            faps = np.zeros(69)
            faps[3] = value  # open_jaw
            g = FrameGeometry.of(face, faps)
            lum.append(r.render_frame(g)[..., :3] @ [.299, .587, .114])
    finally:
        r.close()
    loop = np.concatenate([g.vertices, g.lips])[list(lip_curve.layout(face).loop)]
    return lum[0], lum[1], polygon_mask(loop, lum[0].shape)


def test_lips_parted_a_pixel_show_the_mouths_shadow_not_its_teeth():
    shut, parted, opening = parting(default_face(), 40)  # the inner lips 1 pixel apart
    assert opening.sum() >= 20 and (parted < shut - 20)[opening].sum() >= 20  # a dark line
    assert (parted - shut)[opening].max() < 10  # not light dashes of teeth along it


def test_a_smiling_photos_own_teeth_stay_in_the_shadow_too(astronaut):
    shut, parted, opening = parting(astronaut, 40)
    assert opening.sum() >= 10 and (parted - shut)[opening].max() < 10
