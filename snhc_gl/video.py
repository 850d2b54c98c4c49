"""Writing files: MP4 (H.264 yuv420p + AAC, through the ffmpeg that imageio-ffmpeg ships),
PNG frames and WAV audio, and the publisher every output goes through (`Outputs`).

Every output is written to a temporary name beside its target and renamed when finished,
so a failed run leaves nothing half-written and never destroys a file the user had.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import shutil
import signal
import stat
import subprocess
import tempfile
import wave
from pathlib import Path

import imageio_ffmpeg
import numpy as np
from PIL import Image

from .errors import SnhcError


def check_writable(path: Path) -> None:
    """Raise SnhcError unless a file can be created at `path` (checked before any work)."""
    path = destination(path)
    if path.is_dir():
        raise SnhcError(f"{path} is a folder; give a file name for the output")
    if _special(path):
        if not os.access(path, os.W_OK):
            raise SnhcError(f"cannot write {path}: it is not writable")
        return
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise SnhcError(f"cannot write {path}: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise SnhcError(f"cannot write {path}: the folder {parent} is not writable")


def destination(path: Path) -> Path:
    """Where writing `path` really goes: through a symbolic link to the file it names (as a
    shell's `>` does), so that the link stays a link."""
    return Path(os.path.realpath(path)) if Path(path).is_symlink() else Path(path)


def _special(path: Path) -> bool:
    """A device, FIFO or socket: written into, never renamed over."""
    return path.exists() and not path.is_file() and not path.is_dir()


def _same(a: Path, b: Path) -> bool:
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return Path(os.path.abspath(a)) == Path(os.path.abspath(b))


def _temp_beside(path: Path, suffix: str) -> Path:
    folder = None if _special(path) else path.parent  # /dev is not a place for our files
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=folder)
    os.close(fd)
    return Path(name)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def publish(tmp: Path, path: Path, mode: int = 0o666) -> None:
    """Give a finished temporary file or folder its final name (`path` already through its
    links: `destination`). An existing file keeps its permissions, a new one gets those a
    plainly created one would have (mkstemp makes them private); a device or FIFO is written
    into, not replaced."""
    if _special(path):
        with open(tmp, "rb") as src, open(path, "wb") as out:
            shutil.copyfileobj(src, out)
        tmp.unlink()
        return
    os.chmod(tmp, stat.S_IMODE(path.stat().st_mode) if path.is_file() else mode & ~_umask())
    os.replace(tmp, path)


@contextlib.contextmanager
def replacing(path: Path, suffix: str = ""):
    """A temporary file beside `path` to write; renamed onto `path` when the block
    completes, removed if it fails (so `path` is never half-written or lost)."""
    path = destination(path)
    path = Path(path)
    tmp = _temp_beside(path, suffix or path.suffix)
    try:
        yield tmp
        publish(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: Path, text: str) -> None:
    with replacing(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_bytes(path: Path, data: bytes) -> None:
    with replacing(path) as tmp:
        tmp.write_bytes(data)


def write_wav(path: Path, samples: np.ndarray, rate: int) -> None:
    with replacing(path, ".wav") as tmp:
        write_wav_to(tmp, samples, rate)


def write_wav_to(target, samples: np.ndarray, rate: int) -> None:
    """16-bit mono WAV written in place: to a path (a name the caller publishes) or an open
    binary file."""
    with wav_writer(target, rate) as w:
        w.writeframes(np.asarray(samples, "<i2").tobytes())


def wav_writer(target, rate: int) -> wave.Wave_write:
    """A 16-bit mono WAV open for writing frames (`target`: a path or a binary file)."""
    w = wave.open(str(target) if isinstance(target, Path) else target, "wb")
    w.setnchannels(1)
    w.setsampwidth(2)
    w.setframerate(rate)
    return w


def read_wav(path: Path) -> tuple[np.ndarray, int]:
    """(int16 mono samples, rate) of a PCM WAV file; stereo is mixed down."""
    try:
        with wave.open(str(path), "rb") as w:
            if w.getsampwidth() != 2:
                raise SnhcError(f"{path}: only 16-bit PCM WAV audio is read")
            data = np.frombuffer(w.readframes(w.getnframes()), "<i2")
            channels, rate = w.getnchannels(), w.getframerate()
    except (OSError, EOFError, wave.Error) as exc:
        raise SnhcError(f"cannot read the audio {path}: {exc}") from None
    if channels > 1:
        data = data.reshape(-1, channels).mean(axis=1).astype(np.int16)
    return data, rate


class Outputs:
    """Every output of one run, published together: each is written under a temporary name
    beside its target (`file`, `folder`), and `commit` renames them all into place once
    every one is complete; `abort` (or leaving the `with` block by an exception) removes
    them. A failed run leaves nothing half-written and replaces no file the user had."""

    def __init__(self, keep=()) -> None:
        self._pending: list[tuple[Path, Path, int]] = []  # (temporary, target, mode)
        self._keep = [Path(p) for p in keep if p is not None]  # the run's inputs

    def _claim(self, target: Path) -> Path:
        target = destination(target)
        if any(_same(target, p) for p in self._keep):
            raise SnhcError(f"the output {target} is one of this run's inputs; name another "
                            "file")
        if any(_same(target, t) for _, t, _ in self._pending):
            raise SnhcError(f"two outputs are the same file {target}; give each its own name")
        return target

    def file(self, target: Path, suffix: str = "") -> Path:
        target = self._claim(Path(target))
        tmp = _temp_beside(target, suffix or target.suffix)
        self._pending.append((tmp, target, 0o666))
        return tmp

    def folder(self, target: Path) -> Path:
        target = self._claim(Path(target))
        if target.exists() and (not target.is_dir() or any(target.iterdir())):
            raise SnhcError(f"the frames folder {target} already exists and is not empty; "
                            "remove it or name a new one")
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
        self._pending.append((tmp, target, 0o777))
        return tmp

    def commit(self) -> None:
        """Rename every output into place, holding a lock on each of their folders, so that
        of two runs writing the same outputs at once one run's set wins whole; Ctrl+C and
        termination wait until all are renamed."""
        with contextlib.ExitStack() as locks:
            before = signal.pthread_sigmask(signal.SIG_BLOCK,
                                            {signal.SIGINT, signal.SIGTERM, signal.SIGHUP})
            locks.callback(signal.pthread_sigmask, signal.SIG_SETMASK, before)
            for folder in sorted({t.parent.resolve() for _, t, _ in self._pending}):
                fd = os.open(folder, os.O_RDONLY)
                locks.callback(os.close, fd)
                fcntl.flock(fd, fcntl.LOCK_EX)
            for tmp, target, mode in self._pending:
                if tmp.is_dir() and target.is_dir():
                    target.rmdir()  # empty, checked in folder()
                publish(tmp, target, mode)
        self._pending.clear()

    def abort(self) -> None:
        for tmp, _, _ in self._pending:
            if tmp.is_dir():
                shutil.rmtree(tmp, ignore_errors=True)
            else:
                tmp.unlink(missing_ok=True)
        self._pending.clear()

    def __enter__(self) -> Outputs:
        return self

    def __exit__(self, kind, *_) -> None:
        self.abort()  # after commit() there is nothing left to remove


class Mp4Writer:
    """Streams RGBA frames into ffmpeg, which writes `path` (H.264 yuv420p, the WAV's audio
    as AAC): memory stays flat however long the video is."""

    def __init__(self, path: Path, size: tuple[int, int], fps: float, wav: Path | None):
        w, h = size
        audio_in = ["-i", str(wav)] if wav is not None else []
        audio_out = ["-map", "1:a", "-c:a", "aac", "-b:a", "96k"] if wav is not None else []
        cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y",
               "-f", "rawvideo", "-pix_fmt", "rgba", "-s", f"{w}x{h}", "-r", f"{fps:g}",
               "-i", "-", *audio_in, "-map", "0:v", *audio_out,
               "-c:v", "libx264", "-preset", "veryfast", "-crf", "18", "-pix_fmt", "yuv420p",
               "-movflags", "+faststart", "-f", "mp4", str(path)]
        self._proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)

    def write(self, rgba: np.ndarray) -> None:
        try:
            self._proc.stdin.write(memoryview(np.ascontiguousarray(rgba)).cast("B"))
        except BrokenPipeError:
            raise self._failed() from None

    def close(self) -> None:
        self._proc.stdin.close()
        err = self._proc.stderr.read()  # before waiting: a full pipe would block ffmpeg
        if self._proc.wait() != 0:
            raise self._failed(err)

    def _failed(self, err: bytes | None = None) -> SnhcError:
        """Why ffmpeg stopped (a full disk, say), from the last line it printed."""
        self.abort()
        err = self._proc.stderr.read() if err is None else err
        lines = err.decode(errors="replace").strip().splitlines()
        last = re.sub(r"^\[[^]]*\] ", "", lines[-1] if lines else "no message")
        return SnhcError(f"ffmpeg could not write the video: {last}")

    def abort(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()


def write_png(path: Path, rgba: np.ndarray) -> None:
    Image.fromarray(rgba[..., :3]).save(path, compress_level=1)
