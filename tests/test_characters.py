"""Drawn characters: the bundled one as its script draws it, its mesh through every viseme
and expression, its drawn mouths (switched on the frame, Rhubarb's timing habits, on twos),
GL/CPU parity, SVG pictures and mouths, Moho tracks, batch, and bad character files."""

import importlib.util
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from snhc_gl.animation import mouth_shapes as ms
from snhc_gl.app.cli import main
from snhc_gl.core import expression as E
from snhc_gl.core.phonetics import RHUBARB_SHAPES
from snhc_gl.core.fap import constrain, viseme_faps
from snhc_gl.core.paths import asset_path
from snhc_gl.engine.performances import prepare
from snhc_gl.face.character import load_character
from snhc_gl.face.model import signed_areas
from snhc_gl.face.sources import load_face
from snhc_gl.render import FrameGeometry
from snhc_gl.render.cpu import CpuRenderer
from snhc_gl.render.gl import GlRenderer
from conftest import SENTENCE, psnr

ROOT = Path(__file__).resolve().parents[1]
OTTO = load_face("character:otto")


def _script():
    spec = importlib.util.spec_from_file_location("make_character",
                                                  ROOT / "scripts" / "make_character.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_bundled_character_is_what_its_script_draws(tmp_path):
    _script().write(tmp_path)
    bundled = asset_path("characters/otto")
    assert json.loads((tmp_path / "character.json").read_text()) == \
        json.loads((bundled / "character.json").read_text())
    for name in ["otto.png"] + [f"mouths/{s}.png" for s in RHUBARB_SHAPES]:
        a = np.asarray(Image.open(tmp_path / name), float)
        b = np.asarray(Image.open(bundled / name), float)
        assert a.shape == b.shape and np.abs(a - b).mean() < 1.0, name


def test_the_character_renders_every_viseme_and_expression_without_a_folded_triangle():
    poses = [viseme_faps()[v] for v in range(19)] + \
        [E.faps_of(E.Expression(s, 15)) for s in range(1, len(E.names()))]
    neutral = np.sign(signed_areas(OTTO.neutral, OTTO.triangles))
    assert len(set(neutral)) == 1
    for faps in poses:
        faps = constrain(faps)
        for mesh in (OTTO.deform(faps), FrameGeometry.of(OTTO, faps, "D").vertices):
            assert np.all(np.sign(signed_areas(mesh, OTTO.triangles)) == neutral[0])
        strip = FrameGeometry.of(OTTO, faps, "D").sprite
        assert np.all(signed_areas(strip.positions, strip.triangles) > 0)


def test_a_drawn_mouth_replaces_the_pictures_mouth_and_follows_the_lips():
    gl = GlRenderer(OTTO, OTTO.size)
    try:
        shut = gl.render_frame(FrameGeometry.of(OTTO, viseme_faps()[0], "A")).copy()
        wide = gl.render_frame(FrameGeometry.of(OTTO, constrain(viseme_faps()[10]), "D")).copy()
        smile = gl.render_frame(FrameGeometry.of(
            OTTO, constrain(E.faps_of(E.Expression(1, 15))), "X")).copy()
    finally:
        gl.close()
    m = OTTO.mouths
    x0, x1 = int(m.centre[0] - m.width / 2), int(m.centre[0] + m.width / 2)
    y0, y1 = int(m.centre[1] - m.height / 2), int(m.centre[1] + m.height / 2)
    dark = [(img[y0:y1, x0:x1, :3].sum(2) < 250).sum() for img in (shut, wide)]
    assert dark[1] > 3 * dark[0]  # D draws the open mouth the picture never had
    outside = np.ones(shut.shape[:2], bool)
    outside[y0:y1, x0:x1] = False
    # the picture is not deformed by the mouth's FAPs: outside the canvas nothing moved
    assert np.abs(shut[outside].astype(int) - wide[outside]).max() <= 1
    # a smile lifts the drawing's ends above its middle (rows below the nose)
    cy = int(m.centre[1])
    line = smile[cy - 25:cy + 25, x0:x1, :3].sum(2) < 250
    ys, xs = np.nonzero(line)
    across = np.abs(xs - line.shape[1] / 2)
    assert ys[across > 30].mean() < ys[across < 8].mean() - 2


@pytest.mark.parametrize("size", [(512, 600), (256, 300)])
@pytest.mark.long
def test_gl_and_cpu_draw_the_character_alike(size):
    gl = GlRenderer(OTTO, size)
    fwd, inv = CpuRenderer(OTTO, size, "forward"), CpuRenderer(OTTO, size, "inverse")
    try:
        for faps, shape in ((viseme_faps()[0], "X"), (viseme_faps()[1], "A"),
                            (viseme_faps()[10], "D"), (viseme_faps()[15], "F"),
                            (E.faps_of(E.Expression(9, 15)), "X")):
            g = FrameGeometry.of(OTTO, constrain(faps), shape)
            a = gl.render_frame(g)[..., :3].copy()
            assert psnr(a, fwd.render_frame(g)[..., :3]) >= 30, shape
            assert fwd.last_null_left == 0
            assert psnr(a, inv.render_frame(g)[..., :3]) >= 38, shape
    finally:
        gl.close()


def _track(*segments):
    return ms.ShapeTrack.of(segments)


def test_rhubarb_habits_hold_short_pauses_keep_shapes_and_close_slowly():
    # a 40 ms pause between two open vowels keeps the shape; a long one closes
    held = _track(("AA", 0.0, 0.3), ("_", 0.3, 0.34), ("AA", 0.34, 0.6), ("_", 0.6, 1.2))
    assert [s for _, s in held.switches] == ["D", "C", "X"]  # C: the closing in-between
    assert held.at(0.32) == "D"
    start = dict((s, t) for t, s in held.switches)
    assert start["X"] - start["C"] == pytest.approx(ms.TWEEN)
    # opening pops: X straight to D
    pop = _track(("_", 0.0, 0.3), ("AA", 0.3, 0.6), ("_", 0.6, 1.0))
    assert [s for _, s in pop.switches] == ["X", "D", "C", "X"]
    assert pop.switches[1][0] == pytest.approx(0.3)
    # a 30 ms /p/ between vowels still closes, for MIN_SHAPE
    closure = _track(("AA", 0.0, 0.3), ("p", 0.3, 0.33), ("AA", 0.33, 0.6))
    shapes = dict((s, t) for t, s in closure.switches if s == "A")
    assert "A" in shapes
    a_at = [i for i, (_, s) in enumerate(closure.switches) if s == "A"][0]
    assert closure.switches[a_at + 1][0] - closure.switches[a_at][0] >= ms.MIN_SHAPE - 1e-6


def test_no_drawn_shape_is_held_less_than_rhubarbs_minimum_in_real_speech():
    for text in (SENTENCE,
                 "It is a truth universally acknowledged that a single man in possession of a "
                 "good fortune must be in want of a wife."):
        timeline = prepare(text, 7).timeline
        raw = ms.runs((t.symbol, t.start, t.end) for t in timeline)
        switches = ms.ShapeTrack.of((t.symbol, t.start, t.end) for t in timeline).switches
        for (t, shape), (after, _) in zip(switches, switches[1:]):
            tween = shape in ms.IN_BETWEEN.values() and after - t == pytest.approx(ms.TWEEN)
            assert after - t >= ms.MIN_SHAPE - 1e-6 or tween, (text, t, shape)
        assert sum(e - s < ms.MIN_SHAPE for s, e, _ in raw) > 3  # the table alone flickers
        # every closure the table shows is drawn
        closures = [s for s, _, shape in raw if shape == "A"]
        drawn = [t for t, shape in switches if shape == "A"]
        assert all(any(abs(c - d) < ms.MIN_SHAPE for d in drawn) for c in closures)


def test_the_drawn_mouth_switches_on_the_frame_its_sound_starts(tmp_path):
    trace = tmp_path / "otto.json"
    assert main(["say", "Hello there, I am Otto. Bob eats apples and fish.", "--face",
                 "character:otto", "--trace", str(trace)]) == 0
    data = json.loads(trace.read_text())
    fps, frames = data["fps"], data["frames"]
    shapes = [f["mouth_shape"] for f in frames]
    timeline = prepare("Hello there, I am Otto. Bob eats apples and fish.").timeline
    track = ms.ShapeTrack.of((t.symbol, t.start, t.end) for t in timeline)
    for k in range(1, len(frames)):
        if shapes[k] != shapes[k - 1]:  # every switch lands on the first frame after it
            starts = [t for t, s in track.switches if s == shapes[k]]
            assert any((k - 1) / fps < t + 1e-9 <= k / fps for t in starts), k
    # where the table's switch survives the habits, the frame is the sound's own
    untouched = {round(s, 6) for s, _, _ in ms.runs((t.symbol, t.start, t.end)
                                                      for t in timeline)}
    kept = [(t, s) for t, s in track.switches if t in untouched and t > 0]
    assert len(kept) > 10
    for t, s in kept:
        k = int(np.ceil(t * fps - 1e-9))
        if k < len(frames):
            assert shapes[k] == s and (k == 0 or shapes[k - 1] != s), (t, s)
    assert {"A", "D"} <= set(shapes)  # Bob's closures, the open vowels


def test_on_twos_the_drawn_mouth_holds_two_frames(tmp_path):
    trace = tmp_path / "twos.json"
    assert main(["say", "Bob eats apples.", "--face", "character:otto", "--on-twos",
                 "--trace", str(trace)]) == 0
    shapes = [f["mouth_shape"] for f in json.loads(trace.read_text())["frames"]]
    assert all(shapes[k] == shapes[k + 1] for k in range(0, len(shapes) - 1, 2))
    assert len(set(shapes)) >= 3


def test_a_moho_track_draws_its_own_shapes_on_a_character(tmp_path):
    dat = tmp_path / "track.dat"
    dat.write_text("MohoSwitch1\n1 X\n4 E\n8 H\n12 D\n15 A\n20 X\n")
    trace = tmp_path / "moho.json"
    assert main(["render", str(dat), "--fps", "24", "--face", "character:otto", "--trace",
                 str(trace)]) == 0
    shapes = [f["mouth_shape"] for f in json.loads(trace.read_text())["frames"]]
    assert shapes[:22] == list("XXXEEEEHHHHDDDAAAAAXXX")


def _svg_character(folder: Path) -> Path:
    script = _script()
    folder.mkdir()
    (folder / "mouths").mkdir()
    (folder / "face.svg").write_text(script.picture_svg())
    for shape in "ABCDEF":  # the basic six: G, H and X fall back
        (folder / "mouths" / f"{shape}.svg").write_text(script.mouth_svg(shape))
    spec = script.character_json()
    spec["picture"] = "face.svg"
    (folder / "character.json").write_text(json.dumps(spec))
    return folder


def test_an_svg_character_with_svg_mouths_speaks(tmp_path):
    folder = _svg_character(tmp_path / "drawn")
    face = load_character(folder)
    assert face.size == (512, 600) and face.drawn
    atlas = face.mouths
    assert np.array_equal(atlas.atlas[:, _tile(atlas, "G")], atlas.atlas[:, _tile(atlas, "B")])
    assert np.array_equal(atlas.atlas[:, _tile(atlas, "X")], atlas.atlas[:, _tile(atlas, "A")])
    bundled = np.asarray(Image.open(asset_path("characters/otto/otto.png")), float)
    assert np.abs(_picture(face).astype(float) - bundled).mean() < 1.0  # cairosvg drew it
    out = tmp_path / "out"
    assert main(["say", "Hi there.", "--face", str(folder), "--frames", str(out)]) == 0
    assert len(list(out.glob("frame_*.png"))) > 10
    # fit --points reads the drawing too
    points = tmp_path / "points.json"
    points.write_text(json.dumps(json.loads((folder / "character.json").read_text())["points"]))
    assert main(["fit", str(folder / "face.svg"), "--points", str(points), "-o",
                 str(tmp_path / "face.json")]) == 0


def _tile(mouths, shape):
    x0, _, x1, _ = mouths.tile_box(shape)
    return slice(int(x0), int(x1))


def _picture(face):
    from snhc_gl.face.pictures import load_photo
    return np.asarray(load_photo(face.photo))


def test_bad_characters_are_one_line_and_exit_2(tmp_path, capsys):
    folder = _svg_character(tmp_path / "drawn")
    cases = []
    (folder / "mouths" / "C.svg").unlink()
    cases.append((folder, "has no mouth C"))
    nobody = "character:nobody"
    cases.append((nobody, "no bundled character 'nobody'; the bundled ones are otto"))
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "character.json").write_text('{"picture": "x.png"}')
    cases.append((broken, "no 'points'"))
    doctype = _svg_character(tmp_path / "doctype")
    svg = (doctype / "face.svg").read_text()
    (doctype / "face.svg").write_text('<!DOCTYPE svg [<!ENTITY x "y">]>' + svg)
    cases.append((doctype, "DOCTYPE"))
    huge = _svg_character(tmp_path / "huge")
    (huge / "face.svg").write_text(svg.replace('width="512" height="600"',
                                               'width="90000" height="600"', 1))
    cases.append((huge, "pixels a side"))
    for name, change, message in (
            ("far", {"points": {"2.1": [1e308, 0]}}, "the feature point 2.1 at [1e+308, 0]"),
            ("nan", {"points": {"2.1": [float("nan"), 0]}}, "NaN is not a number JSON allows"),
            ("list", None, 'it is not {"picture"'),
            ("absolute", {"picture": str(asset_path("characters/otto/otto.png"))},
             "is not inside the character's folder"),
            ("climbs", {"picture": "../otto/otto.png"}, "is not inside the character's folder"),
            ("linked", {"picture": "link.png"}, "is not inside the character's folder"),
            ("mouths", {"mouths": {"folder": "../../"}}, "is not inside the character's")):
        bad = tmp_path / name
        shutil.copytree(asset_path("characters/otto"), bad)
        (bad / "link.png").symlink_to(asset_path("characters/otto/otto.png"))
        spec = json.loads((bad / "character.json").read_text())
        if change is None:
            spec = [spec]
        else:
            spec["points"].update(change.get("points", {}))
            spec.update({k: v for k, v in change.items() if k != "points"})
        (bad / "character.json").write_text(json.dumps(spec))
        cases.append((bad, message))
    sizes = tmp_path / "sizes"
    shutil.copytree(asset_path("characters/otto"), sizes)
    Image.open(sizes / "mouths" / "B.png").resize((100, 50)).save(sizes / "mouths" / "B.png")
    cases.append((sizes, "not all one size"))
    for face, message in cases:
        capsys.readouterr()
        assert main(["say", "Hi.", "--face", str(face), "--trace",
                     str(tmp_path / "t.json")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], (face, err)
        assert not (tmp_path / "t.json").exists()


def test_say_help_names_the_bundled_characters(capsys):
    with pytest.raises(SystemExit):
        main(["say", "--help"])
    assert "character:otto" in capsys.readouterr().out


def test_a_transparent_png_picture_is_drawn_on_white(tmp_path):
    rgba = Image.open(asset_path("characters/otto/otto.png")).convert("RGBA")
    pixels = np.asarray(rgba).copy()
    pixels[:40, :, 3] = 0  # a clear band at the top, as a drawing exported without paper
    Image.fromarray(pixels).save(tmp_path / "clear.png")
    got = _picture(type("F", (), {"photo": tmp_path / "clear.png"}))
    assert (got[:40] == 255).all()
    assert np.array_equal(got[40:], np.asarray(rgba)[40:, :, :3])


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["_", "p", "AA", "IY", "UW", "f", "l", "s", "AY",
                                           "OW", "t", "m", "ER"]),
                          st.integers(1, 400)), min_size=1, max_size=40))
def test_any_timeline_gives_a_well_formed_track(segments):
    t, timeline = 0.0, []
    for symbol, ms_long in segments:
        timeline.append((symbol, t, round(t + ms_long / 1000, 3)))
        t = round(t + ms_long / 1000, 3)
    switches = ms.ShapeTrack.of(timeline).switches
    starts = [s for s, _ in switches]
    assert starts == sorted(starts) and len(set(starts)) == len(starts)
    assert all(shape in RHUBARB_SHAPES for _, shape in switches)
    assert all(a != b for (_, a), (_, b) in zip(switches, switches[1:]))
    for (s, shape), (after, _) in zip(switches, switches[1:]):
        tween = shape in ms.IN_BETWEEN.values() and after - s == pytest.approx(ms.TWEEN)
        assert after - s >= ms.MIN_SHAPE - 1e-6 or tween
