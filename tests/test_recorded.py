"""Recorded speech (say --audio): forced alignment against a second synthesizer's own
segment times (flite), the phone loop, the recording as the video's sound, a mismatched
transcript, bad recordings, and a human reader."""

import importlib.util
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pocketsphinx")

from conftest import envelope_match  # noqa: E402
from snhc_gl.app.cli import main  # noqa: E402

HERE = Path(__file__).parent
HUMAN = HERE / "fixtures" / "sense_and_sensibility_0880.wav"
HUMAN_TEXT = (HERE / "fixtures" / "sense_and_sensibility_0880.txt").read_text().strip()
HUMAN2 = HERE / "fixtures" / "sense_and_sensibility_0930.wav"
SMALL = ["--size", "128x150"]
CLI = [sys.executable, "-m", "snhc_gl.app.cli"]
needs_flite = pytest.mark.skipif(shutil.which("flite") is None,
                                 reason="flite is the ground truth (.ci/run installs it)")


def _bench():
    spec = importlib.util.spec_from_file_location("align_bench",
                                                  HERE.parent / "bench" / "align_bench.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def flite_wav(tmp_path_factory):
    wav = tmp_path_factory.mktemp("flite") / "slt.wav"
    subprocess.run(["flite", "-voice", "slt", "-t", "Bob put my map on the car.", "-o",
                    str(wav)], check=True)
    return wav


@needs_flite
@pytest.mark.long
def test_alignment_recovers_a_second_synthesizers_own_onsets():
    bench = _bench()
    t = bench.run(voices=("kal", "slt"), sentences=bench.SENTENCES[:3])
    n, matched, w20, w40 = t["aligned"]
    assert matched >= 0.97 * n
    assert w20 / n >= 0.70 and w40 / n >= 0.90  # measured 75.0%, 93.6% (kal, slt: the harder)
    closed, bilabials = t["closed"]
    assert bilabials > 5 and closed == bilabials  # every /p b m/ shut in a frame
    n, matched, w20, w40 = t["recognised"]
    assert w40 / n >= 0.45  # visemes from the audio alone, no transcript


@needs_flite
def test_the_video_carries_the_recording_itself(flite_wav, tmp_path):
    import imageio_ffmpeg
    out = tmp_path / "o.mp4"
    assert main(["say", "--audio", str(flite_wav), "Bob put my map on the car.", "-o",
                 str(out), "--trace", str(tmp_path / "t.json"), *SMALL]) == 0
    trace = json.loads((tmp_path / "t.json").read_text())
    assert trace["timing"] == "alignment"
    rate = 16000

    def decoded(path):
        raw = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(path),
                              "-f", "s16le", "-ac", "1", "-ar", str(rate), "-"],
                             capture_output=True, check=True).stdout
        return np.frombuffer(raw, "<i2").astype(float)
    src, got = decoded(flite_wav), decoded(out)
    assert abs(len(got) - len(src)) / rate < 1 / 30 + 0.03  # within a frame (and AAC's priming)
    best = max(range(0, 2000, 8), key=lambda lag: float(np.dot(src[:-2000], got[lag:lag + len(src) - 2000])))
    a, b = src[:-2000], got[best:best + len(src) - 2000]
    assert np.dot(a, b) / np.sqrt(np.dot(a, a) * np.dot(b, b)) > 0.95  # the same samples, AAC-coded


def test_without_a_transcript_the_phones_are_recognised(tmp_path):
    assert main(["say", "--audio", str(HUMAN), "--trace", str(tmp_path / "t.json"),
                 *SMALL]) == 0
    trace = json.loads((tmp_path / "t.json").read_text())
    assert trace["timing"] == "recognition"
    assert trace["frame_count"] == round(trace["audio_seconds"] * 30)
    spoken = [p for p in trace["phonemes"] if p["symbol"] != "_"]
    assert len(spoken) > 15 and {p["viseme"] for p in spoken} >= {1, 8, 10}


@needs_flite
@pytest.mark.long
def test_a_transcript_that_is_not_what_was_said_falls_back_with_a_warning(flite_wav,
                                                                             tmp_path):
    r = subprocess.run([*CLI, "say", "--audio", str(flite_wav),
                        "Seventeen elephants quietly disagree about thunderstorms tonight "
                        "in Philadelphia.", "--trace", str(tmp_path / "t.json"), *SMALL],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "recognised from the audio alone" in r.stderr and "Traceback" not in r.stderr
    assert json.loads((tmp_path / "t.json").read_text())["timing"] == "recognition"


@pytest.mark.parametrize("bad", ["missing", "not audio", "empty", "silent"])
def test_a_bad_recording_is_one_line_and_writes_nothing(tmp_path, bad):
    import wave
    path = tmp_path / "voice.wav"
    if bad == "not audio":
        path.write_text("these are words, not sound")
    elif bad in ("empty", "silent"):
        with wave.open(str(path), "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(16000)
            w.writeframes(b"\0\0" * (400 if bad == "empty" else 16000))
    out = tmp_path / "out"
    out.mkdir()
    r = subprocess.run([*CLI, "say", "--audio", str(path), "-o", str(out / "o.mp4")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "Traceback" not in r.stderr and not list(out.iterdir())


@pytest.mark.parametrize("name,args", [
    ("stereo24.wav", ["-ac", "2", "-ar", "44100", "-c:a", "pcm_s24le"]),
    ("float.wav", ["-ar", "48000", "-c:a", "pcm_f32le"]),
    ("voice.mp3", ["-c:a", "libmp3lame", "-b:a", "64k"]),
    ("voice.ogg", ["-c:a", "libopus", "-b:a", "32k"]),
    ("voice.flac", ["-ac", "2", "-c:a", "flac"]),
    ("voice.m4a", ["-c:a", "aac", "-b:a", "64k"]),
])
def test_any_recording_ffmpeg_reads_is_aligned(tmp_path, capsys, name, args):
    import imageio_ffmpeg
    path = tmp_path / name
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(HUMAN), *args,
                    str(path)], check=True)
    assert main(["phonemes", "--audio", str(path), HUMAN_TEXT, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["timing"] == "alignment" and out["audio_seconds"] == pytest.approx(3.0, abs=0.1)
    assert [w["word"] for w in out["words"]] == HUMAN_TEXT.split()


def test_a_transcript_the_front_end_cannot_speak_is_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "o.mp4"
    r = subprocess.run([*CLI, "say", "--audio", str(HUMAN), "Привет мир", "-o", str(out)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no words to speak" in r.stderr.strip().splitlines()[-1]
    assert "Traceback" not in r.stderr and not out.exists()


def test_on_a_human_reader_the_mouth_leads_the_sound_by_0_to_2_frames(tmp_path):
    """The mouth's opening against the loudness of the recording, frame by frame: the lag
    of their best cross-correlation (a reader's mouth opens just before the sound)."""
    assert main(["say", "--audio", str(HUMAN), HUMAN_TEXT, "--trace",
                 str(tmp_path / "t.json"), "--wav", str(tmp_path / "t.wav"), *SMALL]) == 0
    trace = json.loads((tmp_path / "t.json").read_text())
    assert trace["timing"] == "alignment"
    opening = np.array([f["points"]["8.2"][1] - f["points"]["8.1"][1] for f in trace["frames"]])
    import wave
    with wave.open(str(tmp_path / "t.wav")) as w:
        audio = np.frombuffer(w.readframes(w.getnframes()), "<i2").astype(float)
        per = w.getframerate() / 30
    loud = np.array([np.sqrt(np.mean(audio[int(k * per):int((k + 1) * per)] ** 2) + 1e-9)
                     for k in range(len(opening))])
    a, b = opening - opening.mean(), loud - loud.mean()

    def corr(lag):  # the mouth at frame k against the sound at frame k + lag
        x, y = (a[:len(a) - lag], b[lag:]) if lag >= 0 else (a[-lag:], b[:len(b) + lag])
        return float(np.dot(x, y) / np.sqrt(np.dot(x, x) * np.dot(y, y)))
    lag = max(range(-4, 5), key=corr)
    assert 0 <= lag <= 2 and corr(lag) > 0.3


def _peak_of(*args):
    """A CLI run in a fresh process: (its result, its peak memory in kB, printed last on
    its stderr from /proc/self/status)."""
    measured = ("import re, sys; from snhc_gl.app.cli import main; code = main(sys.argv[1:]); "
                "print(re.search(r'VmHWM:\\s+(\\d+)', open('/proc/self/status').read())[1], "
                "file=sys.stderr); sys.exit(code)")
    r = subprocess.run([sys.executable, "-c", measured, *args], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return r, int(r.stderr.strip().splitlines()[-1])


@pytest.mark.long
def test_a_long_recording_is_heard_in_bounded_memory(tmp_path):
    """The phone loop hears a long recording chunk by chunk (cut at pauses): from 1 to 3
    minutes its peak memory grows by little more than the audio itself (measured 4 MB a
    minute; heard whole it was 24)."""
    import wave
    with wave.open(str(HUMAN)) as w:
        clip = w.readframes(w.getnframes())
    peaks = []
    for repeats in (20, 60):  # 1 and 3 minutes of the reader
        path = tmp_path / f"long{repeats}.wav"
        with wave.open(str(path), "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(16000)
            w.writeframes(clip * repeats)
        r, peak = _peak_of("phonemes", "--audio", str(path), "--json")
        assert json.loads(r.stdout)["timing"] == "recognition"
        peaks.append(peak)
    growth_mb_per_minute = (peaks[1] - peaks[0]) / 1024 / 2
    assert growth_mb_per_minute < 10


@needs_flite
@pytest.mark.long
def test_a_long_recording_with_its_transcript_is_aligned_span_by_span(tmp_path):
    """Two minutes of flite telling a story, sentence by sentence (each sentence's own
    segment times the reference): aligned between pauses with no span failing, within the
    floors, and in bounded memory (one search over the whole recording peaked at 456 MB;
    span by span 92 MB)."""
    bench = _bench()
    wav = tmp_path / "story.wav"
    ref = bench.flite_sentences([("slt", s) for s in bench.sentences_of(
        bench.STORY.read_text())], wav)
    r, peak = _peak_of("phonemes", "--audio", str(wav), "-f", str(bench.STORY), "--json")
    assert r.stderr.strip().isdigit(), r.stderr  # no warning: every span aligned
    assert peak < 200 * 1024
    out = json.loads(r.stdout)
    assert out["timing"] == "alignment" and out["audio_seconds"] > 100
    got = [(p["symbol"], p["start"]) for w in out["words"] for p in w["phonemes"]]
    n, (matched, w20, w40) = len(ref), bench.score(ref, got)
    assert matched >= 0.95 * n and w20 / n >= 0.80 and w40 / n >= 0.92  # 83.4%, 93.0%


@pytest.mark.long
def test_a_recording_travels_as_a_stream_and_is_drawn_as_say_draws_it(tmp_path):
    """encode/decode and send/receive of recorded speech: the events as for text, the
    recording's own audio beside them (Opus); the receiver's trace is say's, exactly, and
    its sound the recording's within the codec's tolerance."""
    import re
    import wave
    clip, text = HUMAN2, HUMAN2.with_suffix(".txt")
    assert main(["say", "--audio", str(clip), "-f", str(text), "--trace",
                 str(tmp_path / "say.json"), *SMALL]) == 0
    said = json.loads((tmp_path / "say.json").read_text())
    r = subprocess.run([*CLI, "encode", "--audio", str(clip), "-f", str(text), "-o",
                        str(tmp_path / "r.snhc")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    events, opus = map(int, re.search(r"\((\d+) bit/s of events.*?(\d+) of Opus", r.stderr).groups())
    assert events < 2000 and 16_000 < opus < 32_000
    assert main(["decode", str(tmp_path / "r.snhc"), "--trace", str(tmp_path / "d.json"),
                 "--wav", str(tmp_path / "d.wav"), *SMALL]) == 0
    assert json.loads((tmp_path / "d.json").read_text()) == said
    with wave.open(str(clip)) as a, wave.open(str(tmp_path / "d.wav")) as b:
        assert b.getframerate() == a.getframerate() and b.getnframes() == a.getnframes()
        src, got = (np.frombuffer(w.readframes(w.getnframes()), "<i2") for w in (a, b))
    assert envelope_match(src, got, per=533) > 0.98
    # and over TCP, as it is sent
    rcv = subprocess.Popen([*CLI, "receive", "--listen", "127.0.0.1:0", "-o", str(tmp_path),
                            "--trace", *SMALL], stderr=subprocess.PIPE, text=True)
    port = int(re.search(r":(\d+)", rcv.stderr.readline())[1])
    snd = subprocess.run([*CLI, "send", "--to", f"127.0.0.1:{port}", "--audio", str(clip),
                          "-f", str(text)], capture_output=True, text=True, timeout=120)
    assert snd.returncode == 0, snd.stderr
    assert rcv.wait(120) == 0, rcv.stderr.read()
    assert json.loads((tmp_path / "0001.json").read_text()) == said


def test_phonemes_of_a_recording_prints_the_aligned_words_with_times(capsys):
    assert main(["phonemes", "--audio", str(HUMAN), HUMAN_TEXT, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["timing"] == "alignment" and out["audio_seconds"] == pytest.approx(3.0, abs=0.1)
    assert [w["word"] for w in out["words"]] == HUMAN_TEXT.split()
    starts = [p["start"] for w in out["words"] for p in w["phonemes"]]
    assert starts == sorted(starts) and 0 < starts[0] < 0.5 and starts[-1] < 3.0
    assert all(w["start"] < w["end"] for w in out["words"])
