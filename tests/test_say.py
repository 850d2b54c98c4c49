"""End to end: the MP4, the frames and the trace of a real `say` run."""

import json
import subprocess
import wave

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

from conftest import SENTENCE, frames_of, psnr
from snhc_gl import pipeline
from snhc_gl.engine import SayOptions
from snhc_gl.engine.request import Look, Targets
from snhc_gl.face.model import default_face
from snhc_gl.render import FrameGeometry
from snhc_gl.render.gl import GlRenderer

VOWELS = {"IH", "EH", "AE", "OW", "AH", "UH", "AX", "IY", "EY", "AY", "OY", "UW", "AW", "ER",
          "AA", "AO"}


def probe(path):
    r = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(path)],
                       capture_output=True, text=True)
    return r.stderr


@pytest.mark.long
def test_mp4_is_30fps_h264_yuv420p_with_aac_audio(said):
    path = said["dir"] / "talk.mp4"
    meta = next(imageio_ffmpeg.read_frames(str(path)))
    assert meta["fps"] == 30.0
    assert meta["size"] == (512, 600)
    assert meta["codec"] == "h264" and meta["pix_fmt"].startswith("yuv420p")
    assert meta["audio_codec"] == "aac"
    assert "22050 Hz, mono" in probe(path)


def test_video_frame_count_matches_the_audio(said):
    n, _ = imageio_ffmpeg.count_frames_and_secs(str(said["dir"] / "talk.mp4"))
    with wave.open(str(said["dir"] / "talk.wav")) as w:
        audio = w.getnframes() / w.getframerate()
    assert n == said["trace"]["frame_count"] == len(said["trace"]["frames"])
    assert abs(n / 30 - audio) <= 1 / 30
    assert said["trace"]["audio_seconds"] == pytest.approx(audio, abs=1e-4)


def test_decoded_video_shows_the_rendered_frames(said):
    rendered = frames_of(said["dir"] / "frames")
    decoded = [f for f in imageio_ffmpeg.read_frames(str(said["dir"] / "talk.mp4"))][1:]
    assert len(decoded) == len(rendered)
    k = len(rendered) // 2
    video = np.frombuffer(decoded[k], np.uint8).reshape(rendered[k].shape)
    assert psnr(video, rendered[k]) > 35


def test_trace_has_every_field(said):
    t = said["trace"]
    assert t["fps"] == 30 and t["size"] == [512, 600]
    assert set(t["fapu"]) == {"MNS0", "MW0", "ES0", "ENS0", "IRISD0"}
    for p in t["phonemes"]:
        assert set(p) >= {"symbol", "viseme", "start", "end", "word"}
        assert 0 <= p["viseme"] <= 18 and p["start"] <= p["end"]
    names = set(t["frames"][0]["points"])
    assert {"2.2", "2.3", "8.3", "8.4", "3.1", "3.3", "4.1", "9.15"} <= names
    for i, f in enumerate(t["frames"]):
        assert f["time"] == pytest.approx(i / 30, abs=1e-5)
        assert 0 <= f["viseme_blend"] <= 63
        assert f["expression_select"] == 0 and f["expression_intensity"] == 0
        assert set(f["points"]) == names


def gap(frame):
    return frame["points"]["2.3"][1] - frame["points"]["2.2"][1]


def width(frame):
    return frame["points"]["8.3"][0] - frame["points"]["8.4"][0]


def frames_inside(trace, ph):
    """Frames shown while the phoneme sounds; the nearest one if it is shorter than a frame."""
    inside = [f for f in trace["frames"] if ph["start"] - 1e-9 <= f["time"] < ph["end"]]
    if inside:
        return inside
    mid = (ph["start"] + ph["end"]) / 2
    return [min(trace["frames"], key=lambda f: abs(f["time"] - mid))]


def test_lips_close_inside_every_bilabial(said):
    t = said["trace"]
    bilabials = [p for p in t["phonemes"] if p["symbol"] in ("p", "b", "m")]
    assert len(bilabials) >= 5
    for ph in bilabials:
        gaps = [gap(f) for f in frames_inside(t, ph)]
        assert min(gaps) <= 0.05 * t["fapu"]["MNS0"], (ph, gaps)


def test_widest_opening_is_on_AA(said):
    t = said["trace"]
    widest = {}
    for ph in t["phonemes"]:
        if ph["symbol"] in VOWELS and "part" not in ph:
            g = max(gap(f) for f in frames_inside(t, ph))
            widest[ph["symbol"]] = max(widest.get(ph["symbol"], 0), g)
    assert "AA" in widest and len(widest) >= 4
    assert widest["AA"] == max(widest.values())
    assert widest["AA"] > 0.3 * t["fapu"]["MNS0"]


def test_rounded_vowels_are_narrower_than_neutral(said):
    t = said["trace"]
    rounded = [p for p in t["phonemes"] if p["symbol"] in ("UW", "OW")]
    assert len(rounded) >= 4
    for ph in rounded:
        assert min(width(f) for f in frames_inside(t, ph)) < t["fapu"]["MW0"]


def test_the_neutral_frame_renders_the_photo_back():
    face = default_face()
    photo = np.asarray(Image.open(face.photo).convert("RGB"))
    r = GlRenderer(face, face.size)
    try:
        faps = np.zeros(69)
        img = r.render_frame(FrameGeometry.of(face, faps))  # the eye layer's irises at rest
        assert img.shape == (600, 512, 4) and (img[..., 3] == 255).all()
        assert psnr(img[..., :3], photo) >= 40
    finally:
        r.close()


def test_the_mouth_opening_shows_the_dark_interior_not_stretched_lips(said):
    t = said["trace"]
    frames = frames_of(said["dir"] / "frames")
    k = max(range(len(t["frames"])), key=lambda i: gap(t["frames"][i]))
    p = t["frames"][k]["points"]
    x = int(round(p["2.2"][0]))
    y_top, y_bottom = p["2.2"][1], p["2.3"][1]
    column = frames[k][int(np.ceil(y_top)) + 1:int(y_bottom) - 1, x - 2:x + 3, :3]
    lips = frames[0][int(y_top) - 4:int(y_top), x - 2:x + 3, :3]
    assert column.size and column.mean() < 0.75 * lips.mean()  # cavity or teeth, not skin


@pytest.mark.long
def test_same_text_and_seed_give_identical_frames(said, tmp_path):
    opts = SayOptions(seed=said["opts"].seed, targets=Targets(frames=tmp_path / "again"))
    pipeline.say(SENTENCE, opts)
    first, again = frames_of(said["dir"] / "frames"), frames_of(tmp_path / "again")
    assert len(first) == len(again)
    assert all(np.array_equal(a, b) for a, b in zip(first, again))


@pytest.mark.parametrize("size", [(256, 300), (640, 480)])
def test_size_option(tmp_path, size):
    out = tmp_path / "s.mp4"
    res = pipeline.say("Hi", SayOptions(targets=Targets(output=out), look=Look(size=size)))
    meta = next(imageio_ffmpeg.read_frames(str(out)))
    assert meta["size"] == size == res.size


@pytest.mark.parametrize("ending,codec,audio,least_psnr", [
    (".webm", "vp9", "opus", 30), (".gif", "gif", None, 22), (".mkv", "h264", "aac", 32)])
def test_the_outputs_ending_names_its_format(tmp_path, ending, codec, audio, least_psnr):
    """-o x.webm once wrote MP4 bytes under that name; each ending is its own format."""
    out = tmp_path / f"talk{ending}"
    opts = SayOptions(seed=1, look=Look(size=(256, 300)), targets=Targets(
        output=out, frames=tmp_path / "frames"))
    pipeline.say("Hi there.", opts)
    rendered = frames_of(tmp_path / "frames")
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    assert meta["codec"].startswith(codec) and meta["size"] == (256, 300)
    assert f"Audio: {audio}" in probe(out) if audio else "Audio:" not in probe(out)
    decoded = [np.frombuffer(f, np.uint8).reshape(rendered[0].shape) for f in reader]
    assert len(decoded) == len(rendered)
    k = len(rendered) // 2
    assert psnr(decoded[k], rendered[k]) > least_psnr


def test_a_transparent_person_is_the_same_face_matted_onto_nothing(tmp_path):
    small = Look(size=(256, 300))
    pipeline.say("Hi there.", SayOptions(seed=1, look=small, targets=Targets(
        frames=tmp_path / "opaque")))
    pipeline.say("Hi there.", SayOptions(
        seed=1, look=Look(size=(256, 300), transparent=True),
        targets=Targets(output=tmp_path / "head.webm", frames=tmp_path / "matted")))
    opaque, matted = frames_of(tmp_path / "opaque"), frames_of(tmp_path / "matted")
    assert len(opaque) == len(matted) and matted[0].shape == (300, 256, 4)
    for a, b in zip(opaque[::5], matted[::5]):
        alpha = b[..., 3]
        assert alpha[:20, :20].max() == 0 and alpha[150, 128] == 255  # corner off, nose on
        # the person itself: the opaque render's pixels, within 2 levels a pixel inside the
        # edge and 4 at it (where the shrunk frame's mipmaps mix in the cut-out's edge, whose
        # colour lacks the background's)
        inside = alpha == 255
        core = inside & np.roll(inside, 1, 0) & np.roll(inside, -1, 0) \
            & np.roll(inside, 1, 1) & np.roll(inside, -1, 1)
        differ = np.abs(a.astype(int) - b[..., :3]).max(2)
        assert inside.mean() > 0.05 and differ[core].max() <= 2 and differ[inside].max() <= 4
    r = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-c:v", "libvpx-vp9",
                        "-i", str(tmp_path / "head.webm"), "-frames:v", "1", "-f", "rawvideo",
                        "-pix_fmt", "rgba", "-"], capture_output=True, check=True)
    first = np.frombuffer(r.stdout, np.uint8).reshape(300, 256, 4)
    assert first[:20, :20, 3].max() < 10 and first[150, 128, 3] > 245  # WebM keeps the alpha


def test_two_renderers_on_one_thread_each_draw_their_own_frames():
    face = default_face()
    still = FrameGeometry.of(face, np.zeros(69))
    a = GlRenderer(face, (256, 300))
    first = a.render_frame(still).copy()
    b = GlRenderer(face, (128, 150))  # its context is current from its creation
    assert np.array_equal(a.render_frame(still), first)
    small = b.render_frame(still).copy()
    b.close()  # which leaves no context current
    assert np.array_equal(a.render_frame(still), first)
    assert small.shape == (150, 128, 4)
    a.close()


def test_on_twos_holds_every_pose_two_frames_and_exaggerate_scales_the_face(tmp_path):
    from snhc_gl.app.cli import main
    runs = {}
    for name, extra in (("plain", []), ("twos", ["--on-twos"]),
                        ("big", ["--exaggerate", "1.5", "--head", "none", "--gaze", "none"]),
                        ("still", ["--head", "none", "--gaze", "none"])):
        assert main(["say", "Bob put my map on the car.", "--trace",
                     str(tmp_path / f"{name}.json"), *extra]) == 0
        runs[name] = json.loads((tmp_path / f"{name}.json").read_text())["frames"]
    twos, plain = runs["twos"], runs["plain"]
    assert len(twos) == len(plain)
    assert all(twos[k]["points"] == twos[k + 1]["points"] for k in range(0, len(twos) - 1, 2))
    assert all(twos[k]["points"] == plain[k]["points"] for k in range(0, len(twos), 2))
    assert [f["time"] for f in twos] == [f["time"] for f in plain]  # the clock goes on

    def widest(frames):
        return max(f["points"]["2.3"][1] - f["points"]["2.2"][1] for f in frames)
    assert widest(runs["big"]) > 1.3 * widest(runs["still"])
    assert main(["say", "Hi.", "--exaggerate", "9", "--trace", str(tmp_path / "x.json")]) == 2


def test_quality_picks_x264s_settings_from_its_table(tmp_path):
    from snhc_gl.app.cli import main
    sizes = {}
    for q in ("draft", "normal", "best"):
        out = tmp_path / f"{q}.mp4"
        assert main(["say", "Hi there, my friend.", "-o", str(out), "--quality", q,
                     "--size", "256x300"]) == 0
        data = out.read_bytes()
        sizes[q] = len(data)
        crf = {"draft": b"crf=23.0", "normal": b"crf=18.0", "best": b"crf=16.0"}[q]
        assert crf in data  # x264 writes its settings into the stream
        assert len(frames_of_video(out)) == len(frames_of_video(tmp_path / "draft.mp4"))
    assert sizes["draft"] > sizes["normal"]


def frames_of_video(path):
    r = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(path),
                        "-f", "rawvideo", "-pix_fmt", "rgb24", "-"], capture_output=True,
                       check=True)
    return np.frombuffer(r.stdout, np.uint8).reshape(-1, 300, 256, 3)


def test_a_detailed_photo_drawn_small_is_its_own_picture_scaled_down(tmp_path):
    # A photo four times the output's size, with camera-resolution grain (skin, fabric,
    # hair): drawn at a quarter of its size from mipmaps it is near its own-size render
    # scaled down (39.7 dB; sampled without them it was 31.2 dB from it, and shimmered as
    # the head moved).
    from snhc_gl.face.model import Face
    small = default_face()
    w, h = small.size
    grain = np.random.default_rng(0).normal(0, 14, (4 * h, 4 * w, 1))
    big = np.asarray(Image.open(small.photo).convert("RGB").resize((4 * w, 4 * h),
                                                                     Image.LANCZOS))
    Image.fromarray(np.clip(big + grain, 0, 255).astype(np.uint8)).save(tmp_path / "big.png")
    face = Face.from_parts(tmp_path / "big.png", small.names, small.neutral * 4,
                           small.triangles, texture=small.texture * 4)
    faps = np.zeros(69)
    faps[[3, 48, 49]] = 200, 3000, 4000  # the jaw open, the head turned and nodding
    still = FrameGeometry.of(face, faps)
    drawn = []
    for size in ((w, h), (4 * w, 4 * h)):
        r = GlRenderer(face, size)
        drawn.append(r.render_frame(still)[..., :3].copy())
        r.close()
    scaled = np.asarray(Image.fromarray(drawn[1]).resize((w, h), Image.BOX))
    assert psnr(drawn[0], scaled) > 36
