"""The person matte (issue 39): MediaPipe's selfie segmentation on a head-and-shoulders box,
refined at the photo's resolution, checked against points labelled by hand on two real
portraits (deep inside the person: hair, face, neck, shoulders, clothes; and background:
flags, sky, wall, a model shuttle), and the cut-out it makes of --transparent and composed
frames."""

import json
from pathlib import Path
import shutil

import numpy as np
import pytest
from PIL import Image

from snhc_gl import pipeline
from snhc_gl.engine import SayOptions
from snhc_gl.engine.request import Look, Targets
from snhc_gl.face import matte
from snhc_gl.face.model import default_face
from snhc_gl.face.pictures import load_photo

FIXTURES_DIR = Path(__file__).parent / "fixtures"


#: (x, y) photo pixels, labelled by looking at the photos on a 50-px grid.
LABELLED = {
    "grace_hopper": {
        "person": [(250, 100), (320, 110), (260, 45), (260, 160), (220, 260), (260, 330),
                   (230, 380), (255, 430), (100, 500), (420, 480), (250, 570), (70, 450),
                   (460, 470)],
        "background": [(40, 100), (20, 250), (100, 300), (450, 80), (480, 250), (420, 300),
                       (400, 30), (60, 340), (500, 150), (120, 150)],
    },
    "astronaut": {
        "person": [(230, 40), (180, 70), (280, 80), (225, 120), (210, 190), (90, 300),
                   (100, 450), (320, 300), (170, 380), (240, 330), (60, 400)],
        "background": [(20, 100), (30, 150), (120, 60), (330, 60), (340, 150), (400, 150),
                       (470, 100), (480, 200), (120, 20), (480, 300)],
    },
}


@pytest.fixture(scope="module")
def faces(tmp_path_factory):
    pytest.importorskip("mediapipe")
    from snhc_gl.face.fit import fit_photo
    folder = tmp_path_factory.mktemp("matte")
    shutil.copy(FIXTURES_DIR / "astronaut.jpg", folder / "astronaut.jpg")
    return {"grace_hopper": default_face(), "astronaut": fit_photo(folder / "astronaut.jpg").face}


@pytest.mark.parametrize("name", LABELLED)
def test_the_matte_keeps_the_person_and_clears_the_background(faces, name):
    face = faces[name]
    alpha = matte.person(np.asarray(load_photo(face.photo)), face)
    at = LABELLED[name]
    kept = [alpha[y, x] >= 0.9 for x, y in at["person"]]
    cleared = [alpha[y, x] <= 0.1 for x, y in at["background"]]
    assert all(kept), [p for p, k in zip(at["person"], kept) if not k]
    assert all(cleared), [p for p, c in zip(at["background"], cleared) if not c]
    edge = (alpha > 0.05) & (alpha < 0.95)
    assert 0.002 < edge.mean() < 0.05  # a soft edge along the outline, not a blur


def test_the_bundled_matte_is_what_the_segmenter_makes_now(faces):
    face = faces["grace_hopper"]
    shipped = np.asarray(Image.open(matte.beside(face.photo)), float) / 255
    made = matte.person(np.asarray(load_photo(face.photo)), face)
    assert np.abs(shipped - made).mean() < 0.01  # scripts/make_matte.py is up to date


@pytest.mark.long
def test_transparent_frames_carry_the_person_and_its_shoulders(tmp_path):
    face = default_face()
    pipeline.say("Hi there.", SayOptions(look=Look(transparent=True), targets=Targets(
        frames=tmp_path / "f")))
    first = np.asarray(Image.open(sorted((tmp_path / "f").glob("*.png"))[0]))
    alpha = first[..., 3] / 255
    at = LABELLED["grace_hopper"]
    assert all(alpha[y, x] >= 0.9 for x, y in at["person"])  # shoulders, clothes, cap
    assert all(alpha[y, x] <= 0.1 for x, y in at["background"])
    ring = np.array([face.point(n) for n in face.names if n.startswith("ring.")])
    below = alpha[int(ring[:, 1].max()) + 40:]  # under the face mesh: the person's shoulders
    assert (below >= 0.9).mean() > 0.6


@pytest.mark.long
def test_composed_frames_are_the_person_over_the_scene(tmp_path):
    y, x = np.mgrid[0:360, 0:640]
    scene = np.stack([60 + x / 6, 80 + y / 4, 150 + 0 * x], -1).astype(np.uint8)
    Image.fromarray(scene).save(tmp_path / "scene.png")
    opts = SayOptions(targets=Targets(frames=tmp_path / "f", trace=tmp_path / "t.json"),
                      look=Look(background=tmp_path / "scene.png", place=(420, 180, 0.55)))
    pipeline.say("Hello from the meeting room.", opts)
    trace = json.loads((tmp_path / "t.json").read_text())
    face = default_face()
    alpha = matte.matte_of(face)
    ring = np.array([face.point(n) for n in face.names if n.startswith("ring.")])
    scale, centre = 0.55, ring.mean(0)
    offset = np.array([420, 180]) - centre * scale
    sx = np.clip(((x + 0.5 - offset[0]) / scale).astype(int), -1, face.size[0])
    sy = np.clip(((y + 0.5 - offset[1]) / scale).astype(int), -1, face.size[1])
    on = (sx >= 0) & (sx < face.size[0]) & (sy >= 0) & (sy < face.size[1])
    placed = np.zeros((360, 640))
    placed[on] = alpha[sy[on], sx[on]]
    near = placed > 0
    for _ in range(12):  # the head's motion carries the hair a few pixels
        near[1:] |= near[:-1]
        near[:-1] |= near[1:]
        near[:, 1:] |= near[:, :-1]
        near[:, :-1] |= near[:, 1:]
    frames = sorted((tmp_path / "f").glob("*.png"))
    assert len(frames) == trace["frame_count"]
    shoulders = (placed > 0.99) & (y > offset[1] + ring[:, 1].max() * scale + 10)
    assert shoulders.sum() > 1000
    for f in frames[::7]:
        img = np.asarray(Image.open(f))
        assert np.array_equal(img[~near], scene[~near])  # the scene, untouched
        assert np.abs(img[shoulders].astype(int) - scene[shoulders]).mean() > 30  # a person


@pytest.mark.parametrize("preset,share", [("left", 0.3), ("right", 0.7), ("centre", 0.5)])
def test_a_preset_frames_head_and_shoulders_as_a_newsroom_does(preset, share):
    from snhc_gl.render.framing import HAIR, HEAD_SHARE, framing
    face = default_face()
    x, y, scale = framing(face, (640, 360), preset)
    ring = np.array([face.point(n) for n in face.names if n.startswith("ring.")])
    head = (np.ptp(ring[:, 1]) * (1 + HAIR)) * scale
    assert abs(head / 360 - HEAD_SHARE) < 0.01 and abs(x / 640 - share) < 0.01
    centre = ring.mean(0)
    assert abs((y - centre[1] * scale) + face.size[1] * scale - 360) < 0.5  # shoulders: the edge


def test_a_preset_never_enlarges_the_photo_and_says_so(caplog):
    from snhc_gl.render.framing import framing
    face = default_face()
    _, _, scale = framing(face, (3840, 2160), "centre")
    assert scale == 1.0 and "too small for --place centre" in caplog.text
    caplog.clear()
    framing(face, (640, 360), (320, 180, 2.0))  # asked for by hand: done, with a warning
    assert "enlarged 2x" in caplog.text


def test_the_person_is_lit_like_the_scene_unless_asked_not_to():
    face = default_face()
    cut = matte.cutout(np.asarray(load_photo(face.photo)), matte.matte_of(face))
    warm = np.zeros((100, 100, 3), np.uint8)
    warm[...] = (200, 140, 80)
    lit = matte.lit_like(cut, warm)
    person = cut[..., 3] > 128
    before, after = (c[person][:, :3].astype(float).mean(0) for c in (cut, lit))
    assert after[0] / after[2] > before[0] / before[2] * 1.05  # warmer, as the scene
    assert abs(after.mean() - before.mean()) < 0.06 * before.mean()  # about as bright
    assert np.all(np.abs(after / before - 1) <= matte.LIGHT_LIMIT + 0.01)
    assert np.array_equal(lit[..., 3], cut[..., 3])


@pytest.mark.long
def test_a_video_scene_plays_looped_behind_the_person(tmp_path):
    import imageio_ffmpeg
    clip = tmp_path / "scene.mp4"
    writer = imageio_ffmpeg.write_frames(str(clip), (320, 180), fps=10, macro_block_size=1,
                                         codec="libx264", output_params=["-qp", "0"])
    writer.send(None)
    for k in range(10):  # one second, its colour stepping frame by frame
        writer.send(np.full((180, 320, 3), (20 * k + 30, 90, 200 - 15 * k), np.uint8).tobytes())
    writer.close()
    pipeline.say("Good evening, and welcome to the news at nine.", SayOptions(
        look=Look(background=clip, place="right"), targets=Targets(frames=tmp_path / "f")))
    shots = [np.asarray(Image.open(p))[5, 5].astype(int)
             for p in sorted((tmp_path / "f").glob("*.png"))]
    assert len(shots) > 45
    red = [s[0] for s in shots]
    assert len({r // 10 for r in red[:30]}) >= 8  # the clip's frames, one after another
    assert abs(red[3] - red[33]) <= 3 and abs(red[3] - red[63 % len(red)]) <= 3  # looped


def test_a_background_that_is_no_video_is_one_line(tmp_path, capsys):
    from snhc_gl.app.cli import main
    bad = tmp_path / "scene.mp4"
    bad.write_text("#EXTM3U\nhttp://example.com/x.ts\n")  # a playlist, not a video
    assert main(["say", "Hi.", "--background", str(bad), "-o", str(tmp_path / "o.mp4")]) == 2
    err = capsys.readouterr().err.strip()
    assert "no video ffmpeg can read" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o.mp4").exists()


@pytest.mark.long
def test_the_cut_out_nods_with_the_head_and_keeps_its_edge(tmp_path):
    """Every frame of a lively head's nods: the top of the head's silhouette moves with
    the head's pitch (the matte is carried by the mesh, not left behind), the person's
    solid area stays within 2% (no cut) and its soft edge within 10% (no halo)."""
    from snhc_gl.engine.request import GestureOptions
    pipeline.say("Good evening. Here is the news: the bridge opens on Monday, after years of "
                 "delays.", SayOptions(gestures=GestureOptions(head="lively"),
                                       look=Look(size=(256, 300), transparent=True),
                                       targets=Targets(frames=tmp_path / "f",
                                                       trace=tmp_path / "t.json")))
    pitch = np.array([f["head"][0] for f in json.loads((tmp_path / "t.json").read_text())
                      ["frames"]])
    tops, solid, soft = [], [], []
    for p in sorted((tmp_path / "f").glob("*.png")):
        a = np.asarray(Image.open(p))[..., 3] / 255
        tops.append(float(np.argmax(a[:, 100:160].mean(1) >= 0.5)))  # across the cap
        solid.append((a >= 0.9).sum())
        soft.append(((a > 0.1) & (a < 0.9)).sum())
    assert np.abs(pitch).max() > 2  # it nods
    assert np.ptp(tops) >= 1 and np.corrcoef(tops, pitch)[0, 1] > 0.6
    assert np.ptp(solid) / solid[0] < 0.02 and np.ptp(soft) / soft[0] < 0.10
