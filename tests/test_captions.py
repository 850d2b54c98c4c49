"""What the compositor draws over the frames (issue 39): a newsroom's lower third
(--caption) and burned-in subtitles (--burn-subtitles), in opaque and transparent video."""

import numpy as np
import pytest
from PIL import Image

from snhc_gl import pipeline
from snhc_gl.core.errors import SnhcError
from snhc_gl.engine import SayOptions
from snhc_gl.engine.request import Look, Targets
from snhc_gl.render.captions import CAPTION_SECONDS, Captions

TEXT = "Good evening. The bridge opens on Monday, the mayor said, after years of delays."


def frames(folder):
    return [np.asarray(Image.open(p)) for p in sorted(folder.glob("*.png"))]


@pytest.fixture(scope="module")
def plain_and_captioned(tmp_path_factory):
    d = tmp_path_factory.mktemp("captions")
    for name, look in (("plain", Look(size=(320, 376))),
                       ("captioned", Look(size=(320, 376), caption="Grace Hopper | Admiral",
                                          burn_subtitles=True))):
        pipeline.say(TEXT, SayOptions(look=look, targets=Targets(frames=d / name)))
    return frames(d / "plain"), frames(d / "captioned")


@pytest.mark.long
def test_the_lower_third_shows_in_a_short_clip(plain_and_captioned):
    plain, captioned = plain_and_captioned
    assert len(plain) == len(captioned) < CAPTION_SECONDS * 30
    band = (slice(int(0.66 * 376), int(0.75 * 376)), slice(0, 100))  # above the subtitles
    for k in (0, len(plain) // 2, len(plain) - 1):  # a short clip's all through
        assert np.abs(captioned[k][band].astype(int) - plain[k][band]).mean() > 20


def test_the_lower_third_fades_in_and_goes_after_its_seconds():
    long_clip = Captions((320, 200), "Jane Doe | Reporter", duration=20.0)
    assert long_clip.strength(0.0) == 0.0 and long_clip.strength(0.15) == pytest.approx(0.5)
    assert long_clip.strength(3.0) == 1.0 and long_clip.strength(CAPTION_SECONDS + 0.1) == 0.0
    frame = np.zeros((200, 320, 4), np.uint8)
    long_clip.apply(frame, CAPTION_SECONDS + 1)
    assert not frame.any()


@pytest.mark.long
def test_the_subtitles_follow_the_speech(plain_and_captioned):
    plain, captioned = plain_and_captioned
    bottom = slice(int(0.85 * 376), 376)
    white = [((f[bottom, :, :3].min(-1) > 235) & (p[bottom, :, :3].min(-1) <= 235)).sum()
             for f, p in zip(captioned, plain)]
    speaking = [w for w in white[30:-30]]
    assert min(speaking[::15]) > 40  # letters all the while it speaks
    first_words = np.asarray(captioned[45][bottom])
    later_words = np.asarray(captioned[len(captioned) - 45][bottom])
    assert not np.array_equal(first_words, later_words)  # the cues change


def test_a_caption_raises_the_alpha_of_a_transparent_frame():
    frame = np.zeros((200, 320, 4), np.uint8)
    Captions((320, 200), "Jane Doe | Reporter", duration=3.0).apply(frame, 1.0)
    band = frame[int(0.77 * 200):int(0.9 * 200), :60]
    assert band[..., 3].min() > 200 and frame[:100, :, 3].max() == 0


def test_a_caption_too_long_is_one_line():
    from snhc_gl.app.options import OPTIONS
    with pytest.raises(SnhcError, match="at most 120"):
        OPTIONS["caption"].read("x" * 200)


def test_the_lower_third_keeps_off_a_face_framed_low():
    from snhc_gl.render.captions import lower_third
    size = (1000, 900)
    plain = lower_third(size, "Jane Doe | Reporter", above_subtitles=True)
    assert plain.y == int(0.64 * 900)
    face = (200.0, 450.0, 380.0, 620.0)  # over the band's place
    moved = lower_third(size, "Jane Doe | Reporter", above_subtitles=True, face=face)
    assert moved.y >= 620 and moved.y + moved.alpha.shape[0] <= 0.86 * 900  # below the chin
    low = (200.0, 520.0, 380.0, 760.0)  # no room below it above the subtitles: to the top
    assert lower_third(size, "Jane Doe | Reporter", True, low).y == 45
    aside = (700.0, 450.0, 900.0, 640.0)  # a head framed right leaves the band where it is
    assert lower_third(size, "Jane Doe | Reporter", True, aside).y == plain.y
