"""CPU reference renderers: forward mapping + NSAT, inverse mapping, and GPU parity."""

import numpy as np
import pytest
from PIL import Image

from snhc_gl import pipeline
from snhc_gl.core import expression as E
from snhc_gl.core.fap import constrain, viseme_faps
from snhc_gl.engine import SayOptions
from snhc_gl.engine.request import Look, Targets
from snhc_gl.face.model import default_face
from snhc_gl.render import FrameGeometry
from snhc_gl.render.cpu import CpuRenderer, nsat
from snhc_gl.render.gl import GlRenderer
from conftest import psnr

FACE = default_face()
PHOTO = np.asarray(Image.open(FACE.photo).convert("RGB"))


def geometry(faps):
    return FrameGeometry.of(FACE, constrain(faps))


FRAMES = ([("neutral", np.zeros(69))] + [(f"viseme {v}", viseme_faps()[v]) for v in range(1, 19)]
          + [("joy 15", E.faps_of(E.Expression(1, 15))),
             ("surprise 15", E.faps_of(E.Expression(6, 15)))])


@pytest.fixture(scope="module")
def renderers():
    gl = GlRenderer(FACE, FACE.size)
    fwd = CpuRenderer(FACE, FACE.size, "forward")
    inv = CpuRenderer(FACE, FACE.size, "inverse")
    yield gl, fwd, inv
    gl.close()


def face_box():
    ring = np.array([FACE.point(n) for n in FACE.names if n.startswith("ring.")])
    (x0, y0), (x1, y1) = np.floor(ring.min(0)).astype(int), np.ceil(ring.max(0)).astype(int)
    return slice(y0, y1), slice(x0, x1)


def grey(a):
    return a[..., :3].astype(float) @ [0.299, 0.587, 0.114]


@pytest.mark.parametrize("name,faps", FRAMES, ids=[n for n, _ in FRAMES])
@pytest.mark.long
def test_gpu_and_cpu_frames_agree(renderers, name, faps):
    gl, fwd, inv = renderers
    g = geometry(faps)
    box = face_box()
    a = gl.render_frame(g)[box][..., :3].copy()
    b = fwd.render_frame(g)[box][..., :3].copy()
    assert fwd.last_null_left == 0
    assert psnr(a, b) >= 30, name
    assert np.mean(np.abs(grey(a) - grey(b)) <= 12) >= 0.99, name
    c = inv.render_frame(g)[box][..., :3].copy()
    assert psnr(a, c) >= 38, name


@pytest.mark.parametrize("splat", ["nearest", "bilinear"])
def test_forward_mapping_of_the_identity_mesh_reproduces_the_photo_exactly(splat):
    r = CpuRenderer(FACE, FACE.size, "forward", splat=splat)
    img = r.render_frame(geometry(np.zeros(69)))
    assert r.last_null_fraction == 0.0
    assert np.array_equal(img[..., :3], PHOTO)


def test_the_papers_rounding_leaves_holes_that_nsat_fills():
    r = CpuRenderer(FACE, FACE.size, "forward", splat="nearest")
    r.render_frame(geometry(E.faps_of(E.Expression(6, 15))))
    assert r.last_null_fraction > 0.01 and r.last_null_left == 0


def test_cpu_renderer_output_layout_matches_gl():
    r = CpuRenderer(FACE, (256, 300))
    img = r.render_frame(geometry(viseme_faps()[10]))
    assert img.shape == (300, 256, 4) and img.dtype == np.uint8 and (img[..., 3] == 255).all()


# ---- NSAT -----------------------------------------------------------------------------

def test_nsat_fills_a_single_hole_with_the_5x5_mean_and_touches_nothing_else():
    rng = np.random.default_rng(3)
    img = rng.uniform(0, 255, (11, 11, 3))
    null = np.zeros((11, 11), bool)
    null[5, 5] = True
    before = img.copy()
    nsat(img, null, np.ones_like(null))
    window = before[3:8, 3:8].reshape(-1, 3)
    expected = (window.sum(0) - before[5, 5]) / 24
    assert np.allclose(img[5, 5], expected)
    keep = np.ones((11, 11), bool)
    keep[5, 5] = False
    assert np.array_equal(img[keep], before[keep])
    assert not null.any()


def test_nsat_runs_5x5_then_3x3_on_what_remains():
    rng = np.random.default_rng(4)
    img = rng.uniform(0, 255, (15, 15, 3))
    null = np.zeros((15, 15), bool)
    null[4:11, 4:11] = True  # a 7x7 hole
    region = np.ones_like(null)
    original = img.copy()
    # What the specification says, written out by hand.
    exp, exp_null = original.copy(), null.copy()

    def average(size):
        r = size // 2
        fills = {}
        for y, x in zip(*np.nonzero(exp_null)):
            win = ~exp_null[y - r:y + r + 1, x - r:x + r + 1]
            if win.any():
                fills[y, x] = exp[y - r:y + r + 1, x - r:x + r + 1][win].mean(0)
        for (y, x), v in fills.items():
            exp[y, x] = v
            exp_null[y, x] = False
    average(5)
    assert exp_null[6:9, 6:9].all() and exp_null.sum() == 9  # the 5x5 pass leaves the core
    average(3)
    assert exp_null.sum() == 1  # the 3x3 pass fills all but the centre
    average(5)
    nsat(img, null, region)
    assert not null.any()
    assert np.allclose(img, exp)
    outside = np.ones((15, 15), bool)
    outside[4:11, 4:11] = False
    assert np.array_equal(img[outside], original[outside])


def test_nsat_stays_inside_its_region():
    img = np.zeros((9, 9, 3))
    img[:, :4] = 100
    null = np.zeros((9, 9), bool)
    null[:, 4:] = True
    region = np.zeros_like(null)
    region[:, 4:6] = True
    nsat(img, null, region)
    assert not null[:, 4:6].any() and null[:, 6:].all()
    assert (img[:, 6:] == 0).all()


@pytest.mark.long
def test_say_with_the_cpu_renderer(tmp_path):
    res = pipeline.say("Hi Bob", SayOptions(targets=Targets(frames=tmp_path / "f"), look=Look(renderer="cpu")))
    assert res.frame_count == len(list((tmp_path / "f").glob("*.png")))
