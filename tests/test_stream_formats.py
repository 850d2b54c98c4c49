"""Every stream snhc-gl ever wrote still decodes (issue 36, item 4): one stream written by
the last commit of each older layout (tests/fixtures/streams, made by
scripts/make_stream_fixtures.py with those commits' own code), decoded now, gives the
phonemes that commit's decode gave and the same frames: every field that commit's trace
had in every frame (a newer trace has more) but what the face model draws from them where
it has changed since: the points (format 1: the head-and-shoulder scene changed the mesh;
every one: the openings and the expressions of issue 37 moved the lips, the cheeks and the
lids) and the lids' gap measured on them; the phonemes, visemes, expressions, blinks, brow
raises, head and gaze are the release's."""

import hashlib
import json
from pathlib import Path

import pytest

from snhc_gl.app.cli import main
from snhc_gl.stream import session

FIXTURES = Path(__file__).parent / "fixtures" / "streams"
EXPECTED = json.loads((FIXTURES / "expected.json").read_text())
#: The streams whose release drew them with another face model (the visemes' openings and
#: the expressions before issue 37): the fields measured on the drawn mesh differ (format3b
#: was written after them).
MODEL_CHANGED = set(EXPECTED) - {"format3b"}
DRAWN = ("points", "eyelid_gap")


def frames_digest(trace: dict, keys) -> str:
    """A digest of a trace's frames, the fields `keys` (those an older trace had)."""
    frames = [{k: f.get(k) for k in keys} for f in trace["frames"]]
    return hashlib.sha256(json.dumps(frames, sort_keys=True).encode()).hexdigest()


def digest_of(name: str, keys) -> str:
    """The release's digest of its frames' fields `keys` (all, all but the points, or all
    but the points and the lids' gap: scripts/make_stream_fixtures.py)."""
    want = EXPECTED[name]
    full = want["frame_keys"]
    return want["frames_sha256"][1 if keys == full else 0 if "eyelid_gap" in keys else 2]


@pytest.mark.long
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_a_stream_of_an_older_layout_decodes_as_its_release_drew_it(name, tmp_path):
    want = EXPECTED[name]
    assert main(["decode", str(FIXTURES / f"{name}.snhc"), "--trace", str(tmp_path / "t.json"),
                 "--size", want["size"]]) == 0
    drawn = json.loads((tmp_path / "t.json").read_text())
    assert [[p["symbol"], p["start"], p["end"]] for p in drawn["phonemes"]] == want["phonemes"]
    assert len(drawn["frames"]) == want["frames"]
    keys = [k for k in want["frame_keys"] if k not in DRAWN or name not in MODEL_CHANGED]
    assert frames_digest(drawn, keys) == digest_of(name, keys)


def test_each_older_layout_is_read_with_the_defaults_it_implied():
    got = {name: session.read_all((FIXTURES / f"{name}.snhc").read_bytes())[0][0][1].gestures
           for name in EXPECTED}
    one = got["format1"]  # no head or eye motion, linear tweens, no loudness
    assert (one.nods, one.saccades, one.sway, one.gaze, one.tween, one.loudness) == \
        ((), (), None, "none", "linear", ())
    assert got["format2a"].tween == "linear" and got["format2a"].nods
    assert all(got[n].tween == "coarticulated" for n in EXPECTED if n >= "format2b")
    assert {(g.changes[0].expression.select, g.changes[0].expression.intensity)
            for g in got.values()} == {(1, 12)}  # [joy 12] in every one
    # none planned to end as it begins (format 4): each plays as its release planned it
    assert not any(g.seamless for g in got.values())
