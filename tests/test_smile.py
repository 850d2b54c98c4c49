"""Smiling photos (issue 23): lips that close over the teeth, the photo's own teeth as the
mouth's interior, anti-aliased edges, no streaks. The teeth are found exactly by painting
the photo's mouth opening a marker colour: on a closed frame none of it may show, on an open
one only inside the frame's inner-lip loop."""

import json
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

pytest.importorskip("dlib")

from snhc_gl import pipeline  # noqa: E402
from snhc_gl.core.errors import SnhcError  # noqa: E402
from snhc_gl.core.fap import Fap, constrain, viseme_faps  # noqa: E402
from snhc_gl.engine import SayOptions  # noqa: E402
from snhc_gl.engine.request import Look, Targets  # noqa: E402
from snhc_gl.face import fit, lips
from snhc_gl.face.model import Face, LIP_PAIRS, MOUTH_LOOP, default_face  # noqa: E402
from snhc_gl.face.pictures import load_photo  # noqa: E402
from snhc_gl.face.shape import MAX_STRETCH, stretch  # noqa: E402
from snhc_gl.render import FrameGeometry, mouth  # noqa: E402
from snhc_gl.render.gl import GlRenderer  # noqa: E402
from conftest import psnr

ASTRONAUT = Path(__file__).parent / "fixtures" / "astronaut.jpg"
MARKER = np.array([225, 240, 250])  # light and unsaturated, as enamel is; no lip is this
TEXT = "Bob bought my mom a big bumpy pumpkin."
BILABIALS = {"p", "b", "m"}
OPEN = {"AA", "AH"}


@pytest.fixture(scope="module")
def smiling(tmp_path_factory):
    folder = tmp_path_factory.mktemp("smile")
    shutil.copy(ASTRONAUT, folder / "astronaut.jpg")
    return folder, fit.fit_photo(folder / "astronaut.jpg")


def parted(folder: Path, jaw: int) -> fit.Fitted:
    """The bundled (closed-mouth) face photographed with its jaw open by `jaw`: lips parted,
    synthetic teeth between them; fitted as any photo is."""
    face = default_face()
    renderer = GlRenderer(face, face.size)
    faps = np.zeros(69)
    faps[Fap.OPEN_JAW] = jaw
    frame = renderer.render_frame(FrameGeometry.of(face, constrain(faps)))[..., :3]
    renderer.close()
    Image.fromarray(frame).save(folder / f"parted{jaw}.png")
    return fit.fit_photo(folder / f"parted{jaw}.png")


def marked(face: Face, folder: Path, name: str) -> Path:
    """The face's model over a copy of its photo whose mouth opening (inside the inner-lip
    loop it is drawn from) is MARKER."""
    photo = np.asarray(load_photo(face.photo)).copy()
    loop = face.texture[[face.index[n] for n in MOUTH_LOOP]]
    # All but its outermost pixels: the lips are drawn from up to their edge, and bilinear
    # filtering at a moving head's sub-pixel positions reads a texel past it (a fitted
    # photo's lip edge stands lips.EDGE_MARGIN = 1.5 px off its teeth for this).
    photo[~dilated(~lips.polygon_mask(loop, photo.shape[:2]))] = MARKER
    Image.fromarray(photo).save(folder / f"{name}.png")
    model = Face.from_parts(folder / f"{name}.png", face.names, face.neutral, face.triangles,
                            texture=face.texture)
    model.save(folder / f"{name}.face.json")
    return folder / f"{name}.face.json"


def spoken(model: Path, folder: Path, renderer="gl"):
    out = Path(tempfile.mkdtemp(prefix=f"said-{renderer}-", dir=folder)) / "frames"
    pipeline.say(TEXT, SayOptions(seed=1, look=Look(face=model, renderer=renderer),
                                           targets=Targets(frames=out, trace=out.with_suffix(
                                               ".json"))))
    trace = json.loads(out.with_suffix(".json").read_text())
    frames = [np.asarray(Image.open(p))[..., :3].astype(int)
              for p in sorted(out.glob("frame_*.png"))]
    return trace, frames


def frames_inside(trace, symbols):
    """Indices of the frames in the middle half of a phoneme of `symbols`."""
    fps, out = trace["fps"], []
    for p in trace["phonemes"]:
        if p["symbol"] in symbols:
            q = (p["end"] - p["start"]) / 4
            out += [k for k in range(len(trace["frames"]))
                    if p["start"] + q <= k / fps <= p["end"] - q]
    return out


def marker_pixels(frame):
    return np.abs(frame - MARKER).max(-1) <= 12


def loop_of(trace, k, names):
    return np.array([trace["frames"][k]["points"][n] for n in names])


OUTER = ("8.4", "8.6", "8.1", "8.5", "8.3", "8.7", "8.2", "8.8")  # the trace's outer lip


def check_marked(trace, frames):
    closed, opened = frames_inside(trace, BILABIALS), frames_inside(trace, OPEN)
    assert len(closed) >= 6 and len(opened) >= 4
    for k in closed:  # lips together: nothing of the photo's mouth opening shows
        lip = lips.polygon_mask(loop_of(trace, k, OUTER), frames[k].shape[:2])
        assert not (marker_pixels(frames[k]) & lip).any(), f"frame {k}"
    seen = 0
    for k in opened:  # open: the photo's teeth show, only inside the frame's inner lips
        inside = dilated(lips.polygon_mask(loop_of(trace, k, MOUTH_LOOP), frames[k].shape[:2]))
        near = dilated(lips.polygon_mask(loop_of(trace, k, OUTER), frames[k].shape[:2]), 8)
        teeth = marker_pixels(frames[k]) & near  # (the sky behind the astronaut is as light)
        assert not (teeth & ~inside).any(), f"frame {k}"
        seen += int(teeth.sum())
    assert seen > 20


def dilated(mask, r=1):
    """The mask grown by r pixels (a square neighbourhood)."""
    out = mask.copy()
    padded = np.pad(mask, r)
    h, w = mask.shape
    for dy in range(2 * r + 1):
        for dx in range(2 * r + 1):
            out |= padded[dy:dy + h, dx:dx + w]
    return out


def test_a_smiling_photo_is_drawn_from_its_own_inner_lip(smiling):
    _, fitted = smiling
    face = fitted.face
    gaps = [np.linalg.norm(face.texture[face.index[u]] - face.texture[face.index[lo]])
            for u, lo in LIP_PAIRS]
    iod = np.linalg.norm(face.point("3.5") - face.point("3.6"))
    assert min(gaps) > 0.05 * iod  # the photo's lips are apart ...
    for u, lo in LIP_PAIRS:  # ... the neutral face's meet
        assert np.allclose(face.point(u), face.point(lo))
    moved = {face.names[i] for i in np.flatnonzero(np.any(face.texture != face.neutral, 1))}
    assert moved == {n for pair in LIP_PAIRS for n in pair}
    assert "mouth parted" in fitted.quality.summary() and "teeth shown" in fitted.quality.summary()
    bundled = default_face()
    assert bundled.texture is bundled.neutral  # a closed mouth: one place for each vertex


def test_the_model_file_carries_both_places_and_old_files_load(smiling, tmp_path):
    _, fitted = smiling
    fitted.face.save(tmp_path / "a.face.json")
    data = json.loads((tmp_path / "a.face.json").read_text())
    assert data["version"] == 3 and len(data["texture"]) == 85 and data["scene"]["triangles"]
    again = Face.load(tmp_path / "a.face.json", photo=fitted.face.photo)
    assert np.allclose(again.texture, fitted.face.texture, atol=1e-3)
    del data["texture"], data["version"]  # what an earlier snhc-gl wrote
    (tmp_path / "old.face.json").write_text(json.dumps(data))
    old = Face.load(tmp_path / "old.face.json", photo=fitted.face.photo)
    assert old.texture is old.neutral
    assert np.array_equal(old.scene.triangles, fitted.face.scene.triangles)
    data["version"] = 4
    (tmp_path / "new.face.json").write_text(json.dumps(data))
    with pytest.raises(SnhcError, match="version 4"):
        Face.load(tmp_path / "new.face.json", photo=fitted.face.photo)


@pytest.mark.long
def test_the_astronaut_closes_her_lips_over_her_teeth(smiling):
    folder, fitted = smiling
    check_marked(*spoken(marked(fitted.face, folder, "marked"), folder))


@pytest.mark.long
def test_the_cpu_reference_closes_them_too_and_matches_the_gpu(smiling):
    folder, fitted = smiling
    model = marked(fitted.face, folder, "marked")
    trace, cpu = spoken(model, folder, "cpu")
    check_marked(trace, cpu)
    _, gl = spoken(model, folder, "gl")
    assert min(psnr(a, b) for a, b in zip(gl, cpu)) >= 30


@pytest.mark.parametrize("jaw", [120, 300])
@pytest.mark.long
def test_a_photo_with_parted_lips_and_pasted_teeth_closes_them(tmp_path, jaw):
    fitted = parted(tmp_path, jaw)
    gap = lips.of_face(fitted.face).gap
    assert 0.02 < gap < 0.15 and "mouth parted" in fitted.quality.summary()
    check_marked(*spoken(marked(fitted.face, tmp_path, "teeth"), tmp_path))  # pasted


def test_a_wide_open_mouth_is_closed_with_one_warning(tmp_path):
    said = []
    face = default_face()
    renderer = GlRenderer(face, face.size)
    faps = np.zeros(69)
    faps[Fap.OPEN_JAW] = 900
    Image.fromarray(renderer.render_frame(FrameGeometry.of(face, constrain(faps)))[..., :3]) \
        .save(tmp_path / "talking.png")
    fitted = fit.fit_photo(tmp_path / "talking.png", warn=said.append)
    assert len(said) == 1 and "open" in said[0] and "closes" not in said[0]
    for u, lo in LIP_PAIRS:
        assert np.allclose(fitted.face.point(u), fitted.face.point(lo))


def test_the_open_mouth_is_anti_aliased(smiling):
    """The opening's edge is nearer the ideal (a 4x render averaged down) with the feather
    than with one hard edge, and nothing else changes."""
    _, fitted = smiling
    face = fitted.face
    geometry = FrameGeometry.of(face, constrain(viseme_faps()[10]))
    w, h = face.size
    big = GlRenderer(face, (4 * w, 4 * h), antialias=False).render_frame(
        FrameGeometry.of(face, constrain(viseme_faps()[10])))[..., :3].astype(float)
    ideal = big.reshape(h, 4, w, 4, 3).mean((1, 3))
    smooth = GlRenderer(face, (w, h)).render_frame(geometry)[..., :3].copy()
    sharp = GlRenderer(face, (w, h), antialias=False).render_frame(geometry)[..., :3]
    loop = geometry.vertices[[face.index[n] for n in MOUTH_LOOP]]
    edge = dilated(lips.polygon_mask(loop, (h, w))) & ~erode(lips.polygon_mask(loop, (h, w)))
    assert psnr(smooth[edge], ideal[edge]) > psnr(sharp[edge], ideal[edge]) + 1.5
    opening = lips.polygon_mask(loop, (h, w))  # the feather lies inside the opening only
    assert np.array_equal(smooth[~dilated(opening)], sharp[~dilated(opening)])
    closed = FrameGeometry.of(face, constrain(viseme_faps()[1]))  # and is nothing when shut
    assert np.array_equal(GlRenderer(face, (w, h)).render_frame(closed),
                          GlRenderer(face, (w, h), antialias=False).render_frame(closed))


def erode(mask):
    return ~dilated(~mask)


def test_no_triangle_beside_the_mouth_streaks(smiling):
    from snhc_gl.core import expression as E
    for face in (default_face(), smiling[1].face):
        for v, faps in viseme_faps().items():
            for ex in (None, E.Expression(1, 15), E.Expression(6, 15)):
                f = faps + (E.faps_of(ex) if ex else 0)
                frame = face.deform(constrain(f))
                tri = face._bounded
                assert stretch(face.neutral[tri], frame[tri]).max() <= MAX_STRETCH + 1e-6
    bundled = default_face()  # whose visemes the bound never had to touch
    for faps in viseme_faps().values():
        v = bundled.neutral + np.tensordot(constrain(faps), bundled.displacement_basis, 1)
        assert bundled._unstretch(v) is v


def test_a_closed_mouth_gets_the_bundled_interior_in_its_own_colours(smiling):
    bundled = default_face()
    assert mouth.photo_rows(bundled) is None and mouth.photo_rows(smiling[1].face) is not None
    tex = mouth.interior_texture(bundled).astype(float)
    skin, lip = lips.colours(bundled)
    for band in ("upper_teeth", "lower_teeth"):
        top, bottom = mouth.BANDS[band]
        teeth = tex[top:bottom][tex[top:bottom, :, 3] > 200][:, :3].mean(0)
        assert teeth[0] >= teeth[1] >= teeth[2]  # warm like the skin, not grey-green
    top, bottom = mouth.BANDS["cavity"]
    cavity = tex[top:bottom, :, :3].reshape(-1, 3).mean(0)
    assert cavity.sum() < 0.4 * lip.sum() and cavity[0] > cavity[1]  # dark, and red
