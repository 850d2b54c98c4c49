"""Hardening (issue 15): what a careless or hostile user does to the CLI. Outputs never
replace devices, links or a file's mode; a failed or stopped run publishes nothing and
destroys nothing; every failure is one line."""

import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

CLI = [sys.executable, "-m", "snhc_gl.cli"]
LINE = "Bob put my map on the car."


def cli(*args, **kw):
    return subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True,
                          timeout=300, **kw)


def one_line(r, code=2):
    lines = r.stderr.strip().splitlines()
    assert r.returncode == code, r.stderr
    assert "Traceback" not in r.stderr and len([ln for ln in lines if "warning" not in ln]) == 1
    return lines[-1]


# ---- outputs: devices, links, modes, collisions ------------------------------------------

@pytest.mark.skipif(os.geteuid() != 0, reason="mknod needs root")
def test_an_output_that_is_a_device_is_written_into_not_replaced(tmp_path):
    null = tmp_path / "mynull"
    os.mknod(null, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    r = cli("say", "Hello.", "-o", null, "--trace", null.with_name("t.json"))
    assert r.returncode == 0, r.stderr
    assert stat.S_ISCHR(null.lstat().st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mynull", "t.json"]


def test_an_output_through_a_symlink_keeps_the_link(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    (tmp_path / "link.json").symlink_to("real.json")
    (tmp_path / "frames_here").mkdir()
    (tmp_path / "fr").symlink_to("frames_here")
    r = cli("say", "Hi.", "--trace", tmp_path / "link.json", "--frames", tmp_path / "fr")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "link.json").is_symlink() and (tmp_path / "fr").is_symlink()
    assert real.read_text().startswith("{")
    assert len(list((tmp_path / "frames_here").glob("frame_*.png"))) > 5


def test_overwriting_keeps_the_files_mode(tmp_path):
    wav = tmp_path / "private.wav"
    wav.write_bytes(b"x")
    wav.chmod(0o600)
    assert cli("say", "Hi.", "--wav", wav).returncode == 0
    assert stat.S_IMODE(wav.stat().st_mode) == 0o600 and wav.stat().st_size > 1000


@pytest.mark.parametrize("clash", ["same", "input", "text"])
def test_outputs_never_land_on_each_other_or_on_an_input(tmp_path, clash):
    photo = tmp_path / "me.jpg"
    photo.write_bytes(Path(__file__).with_name("fixtures").joinpath("astronaut.jpg")
                      .read_bytes())
    text = tmp_path / "t.txt"
    text.write_text("Hello there.")
    before = photo.read_bytes()
    args = {"same": ["Hi.", "-o", tmp_path / "x.mp4", "--wav", tmp_path / "x.mp4"],
            "input": ["Hi.", "--face", photo, "--wav", photo],
            "text": ["-f", text, "--trace", text]}[clash]
    line = one_line(cli("say", *args))
    assert ("same file" if clash == "same" else "inputs") in line
    assert photo.read_bytes() == before and text.read_text() == "Hello there."
    assert not (tmp_path / "x.mp4").exists()


# ---- a full disk: one line, nothing replaced ---------------------------------------------

@pytest.fixture
def full_folder(tmp_path):
    """A folder with 64 KiB of room: a tmpfs where one can be mounted, else the same folder
    under a 64 KiB file-size limit for the command (`limit` is passed to cli)."""
    small = tmp_path / "small"
    small.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(small)],
                             capture_output=True).returncode == 0
    if mounted:
        yield small, {}
        subprocess.run(["umount", str(small)])
        return
    import resource

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (64 * 1024, 64 * 1024))
    yield small, {"preexec_fn": limit}


@pytest.mark.parametrize("sink", ["-o", "--trace", "--wav", "--frames", "--fap", "--visemes"])
def test_a_full_disk_is_one_line_and_replaces_nothing(tmp_path, full_folder, sink):
    small, kw = full_folder
    good = tmp_path / "good"
    good.mkdir()
    (good / "out.mp4").write_bytes(b"the user's old video")
    name = {"-o": "a.mp4", "--trace": "a.json", "--wav": "a.wav", "--frames": "fr",
            "--fap": "a.fap", "--visemes": "a.csv"}[sink]
    long = "The quick brown fox jumps over the lazy dog, and five wizards box quickly. " * 6
    r = cli("say", long, "-o" if sink != "-o" else "--wav",
            good / ("out.mp4" if sink != "-o" else "out.wav"), sink, small / name, **kw)
    line = one_line(r)
    assert "space" in line.lower() or "too large" in line.lower()
    assert (good / "out.mp4").read_bytes() == b"the user's old video"
    assert [p.name for p in good.iterdir()] == ["out.mp4"]
    assert list(small.iterdir()) == [] or not kw  # nothing left on the full one either


# ---- stopping: signals, closed pipes -----------------------------------------------------

@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_a_stopped_run_leaves_nothing_behind(tmp_path, sig):
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    text = tmp_path / "t.txt"
    text.write_text("The quick brown fox jumps over the lazy dog. " * 40)
    proc = subprocess.Popen([*CLI, "say", "-f", str(text), "-o", str(out / "o.mp4"),
                             "--frames", str(out / "fr"), "--wav", str(out / "o.wav")],
                            stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "TMPDIR": str(scratch)})
    deadline = time.time() + 60
    while not any(out.iterdir()) and time.time() < deadline:  # rendering has begun
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == (130 if sig == signal.SIGINT else 128 + sig)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert list(out.iterdir()) == [] and list(scratch.iterdir()) == []
    ffmpeg = subprocess.run(["pgrep", "-f", str(out / "o.mp4")], capture_output=True)
    assert ffmpeg.stdout == b""


def test_a_reader_that_goes_away_ends_the_command_quietly():
    proc = subprocess.Popen([*CLI, "phonemes", "word " * 20000], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    first = proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read()
    assert proc.wait(timeout=120) == 128 + signal.SIGPIPE
    assert first.startswith(b"word") and err == b""
