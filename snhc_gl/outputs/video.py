"""Audio and video files by their ending: video (MP4, MOV or MKV: H.264 yuv420p + AAC;
WebM: VP9 + Opus; animated GIF; through the ffmpeg that imageio-ffmpeg ships), PNG
frames, WAV audio. Each is written under the name `core.files` gives it."""

from __future__ import annotations

import queue
import re
import subprocess
import threading
import wave
from dataclasses import dataclass
from pathlib import Path

import imageio_ffmpeg
import numpy as np

from ..core.errors import SnhcError
from ..core.files import destination, special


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


@dataclass(frozen=True)
class Container:
    """A video file format: ffmpeg's muxer and the encoders it gets."""

    muxer: str
    video: tuple[str, ...]  # encoder arguments, pixel format and any filter included
    audio: tuple[str, ...] | None  # None: the format carries no sound (it is left out)


#: x264's settings by --quality, chosen from bench/encoder_bench.py's table (README): draft
#: encodes about 2x as fast as normal at the same PSNR against a lossless encode, its file
#: 3-5x as large; best gains 1.5 dB for 4x the time and 1.7x the size.
QUALITY = {"draft": ("-preset", "ultrafast", "-crf", "23"),
           "normal": ("-preset", "veryfast", "-crf", "18"),
           "best": ("-preset", "slow", "-crf", "16")}
_H264 = ("-c:v", "libx264", *QUALITY["normal"], "-pix_fmt", "yuv420p")
_AAC = ("-c:a", "aac", "-b:a", "96k")
_VP9 = ("-c:v", "libvpx-vp9", "-crf", "32", "-b:v", "0", "-deadline", "realtime",
        "-cpu-used", "8", "-row-mt", "1")
_OPUS = ("-c:a", "libopus", "-b:a", "96k")
# A GIF's 256 colours come from the first frame (the photo, which every frame mostly is), so
# the palette is known at once and frames stream through instead of waiting for the last.
_GIF_PALETTE = "split[a][b];[a]trim=end_frame=1,palettegen=stats_mode=full[p];" \
               "[b][p]paletteuse=dither=bayer:bayer_scale=3"
_MP4 = Container("mp4", _H264 + ("-movflags", "+faststart"), _AAC)
CONTAINERS = {  # by the output's ending; a name without one is written as MP4
    ".mp4": _MP4,
    ".m4v": _MP4,
    ".mov": Container("mov", _H264 + ("-movflags", "+faststart"), _AAC),
    ".mkv": Container("matroska", _H264, _AAC),
    ".webm": Container("webm", _VP9 + ("-pix_fmt", "yuv420p"), _OPUS),
    ".gif": Container("gif", ("-filter_complex", f"[0:v]{_GIF_PALETTE}"), None),
}
# A matted head (say --transparent): the renderer's colours come premultiplied by its alpha
# (blended over nothing) and are straightened here; VP9 carries the alpha plane.
_STRAIGHT = ("-vf", "unpremultiply=inplace=1")
WEBM_ALPHA = Container("webm", _STRAIGHT + _VP9 + ("-pix_fmt", "yuva420p"), _OPUS)
# --frames: numbered PNGs; ffmpeg's encoder (Sub filter, fast deflate, a thread per frame)
# beside the renderer is 4x Pillow's speed in it for about the same size.
_PNG = ("-c:v", "png", "-pred", "sub", "-compression_level", "1", "-start_number", "0")
PNG_FRAMES = Container("image2", _PNG + ("-pix_fmt", "rgb24"), None)
PNG_FRAMES_ALPHA = Container("image2", _STRAIGHT + _PNG + ("-pix_fmt", "rgba"), None)
FRAME_NAME = "frame_%05d.png"


def container_of(path: Path, alpha: bool = False, quality: str = "normal") -> Container:
    """The format `path`'s ending names (MP4 for none, or a device); SnhcError for one that
    snhc-gl does not write, rather than MP4 bytes under another format's name. `alpha`:
    frames with a matte, which only WebM keeps; `quality` (QUALITY) sets x264's speed and
    quality (VP9 and GIF are as they are)."""
    chosen = _container(path, alpha)
    if quality == "normal" or "libx264" not in chosen.video:
        return chosen
    video, normal = list(chosen.video), list(QUALITY["normal"])
    at = video.index(normal[0])  # the H.264 formats carry normal's settings: swapped whole
    video[at:at + len(normal)] = QUALITY[quality]
    return Container(chosen.muxer, tuple(video), chosen.audio)


def _container(path: Path, alpha: bool) -> Container:
    suffix = Path(path).suffix.lower()
    if alpha:
        if suffix != ".webm":
            raise SnhcError(f"{path}: a transparent video is written as WebM (VP9 with "
                            "alpha); give the output the ending .webm")
        return WEBM_ALPHA
    if not suffix or special(destination(Path(path))):
        return CONTAINERS[".mp4"]
    if suffix not in CONTAINERS:
        raise SnhcError(f"{path}: snhc-gl writes video as {', '.join(CONTAINERS)}; give "
                        "the output one of those endings")
    return CONTAINERS[suffix]


class VideoWriter:
    """Streams RGBA frames into ffmpeg, which writes `path` in `container`'s format (the
    WAV's audio in it, where the format has sound): memory stays flat however long the
    video is.

    A thread of its own feeds ffmpeg's pipe from AHEAD frame buffers, so the caller draws
    the next frame while ffmpeg takes the last (on 2 cores a whole `say` ran 15% faster
    than with the pipe written in turn with the drawing); `write` waits only when every
    buffer is still on its way."""

    AHEAD = 3

    def __init__(self, path: Path, container: Container, size: tuple[int, int], fps: float,
                 wav: Path | None):
        w, h = size
        sound = wav is not None and container.audio is not None
        audio_in = ["-i", str(wav)] if sound else []
        audio_out = ["-map", "1:a", *container.audio] if sound else []
        video_map = [] if "-filter_complex" in container.video else ["-map", "0:v"]
        cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y",
               "-f", "rawvideo", "-pix_fmt", "rgba", "-s", f"{w}x{h}", "-r", f"{fps:g}",
               "-i", "-", *audio_in, *video_map, *audio_out, *container.video,
               "-f", container.muxer, str(path)]
        self._proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
        self._free: queue.Queue[np.ndarray] = queue.Queue()
        for _ in range(self.AHEAD):
            self._free.put(np.empty((h, w, 4), np.uint8))
        self._full: queue.Queue[np.ndarray | None] = queue.Queue()
        self._broken = False  # the pipe closed under the feeder: ffmpeg stopped
        self._feeder = threading.Thread(target=self._feed, daemon=True)
        self._feeder.start()

    def _feed(self) -> None:
        """Into the pipe, each frame as it comes, until the end (None); after a broken
        pipe the frames are only handed back, so no writer ever waits for a buffer."""
        while (frame := self._full.get()) is not None:
            if not self._broken:
                try:
                    self._proc.stdin.write(memoryview(frame).cast("B"))
                except (BrokenPipeError, ValueError):  # ValueError: closed by abort()
                    self._broken = True
            self._free.put(frame)

    def write(self, rgba: np.ndarray) -> None:
        if self._broken:
            raise self._failed()
        frame = self._free.get()
        np.copyto(frame, rgba)
        self._full.put(frame)

    def close(self) -> None:
        self._drain()
        if self._broken:
            raise self._failed()
        self._proc.stdin.close()
        err = self._proc.stderr.read()  # before waiting: a full pipe would block ffmpeg
        if self._proc.wait() != 0:
            raise self._failed(err)

    def _drain(self, wait: float | None = None) -> None:
        if self._feeder.is_alive():
            self._full.put(None)
            self._feeder.join(wait)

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
        # The feeder's write fails at once on the dead pipe; it is waited for a moment only:
        # a stop signal's exception, raised wherever the main thread was, can strike inside
        # a queue's put and leave the feeder never woken (seen once in 23 stopped runs), and
        # the feeder (a daemon) must not hold the run's end for it.
        self._drain(wait=1.0)
