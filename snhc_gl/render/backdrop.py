"""A scene that moves: `--background clip.mp4` composes the person into a video, looped for
as long as the speech lasts, each output frame over the clip's frame of its time.

The clip is read by ffmpeg as it plays (one frame in memory), only from a file and only by
a video container's demuxer (no playlists, lists of other files or URLs); its sides are
64-4096 pixels like a still scene's.

    clip = LoopedVideo(path)       # probed: SnhcError, one line, for what is not such a video
    clip.size, clip.at(t)          # (w, h); the RGB frame showing at t seconds
    clip.close()
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import imageio_ffmpeg
import numpy as np

from ..core.errors import SnhcError
from ..core.limits import MAX_SIDE, MIN_SIDE

ENDINGS = (".mp4", ".m4v", ".mov", ".mkv", ".webm", ".avi")
DEMUXERS = ("mov", "matroska", "avi")  # mov: .mp4 .m4v .mov; matroska: .mkv .webm


def is_video(path: Path) -> bool:
    return Path(path).suffix.lower() in ENDINGS


class LoopedVideo:
    def __init__(self, path: Path):
        self.path = Path(path)
        if not self.path.is_file():
            raise SnhcError(f"--background {path} does not exist or is not a file")
        probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-nostdin",
                                "-protocol_whitelist", "file", "-format_whitelist",
                                ",".join(DEMUXERS), "-i", str(self.path)],
                               capture_output=True, text=True, errors="replace")
        demuxer = re.search(r"^Input #0, ([^,\s]+)", probe.stderr, re.M)
        video = re.search(r"Video:.*?(\d{2,5})x(\d{2,5})", probe.stderr)
        rate = re.search(r"(\d+(?:\.\d+)?) (?:fps|tbr)", probe.stderr)
        if demuxer is None or video is None:
            raise SnhcError(f"--background {path}: no video ffmpeg can read in it; give an "
                            "MP4, MOV, MKV, WebM or AVI clip, or a still picture")
        self.size = (int(video.group(1)), int(video.group(2)))
        if not all(MIN_SIDE <= side <= MAX_SIDE for side in self.size):
            raise SnhcError(f"--background {path} is {self.size[0]}x{self.size[1]}; a scene's "
                            f"sides must be {MIN_SIDE}-{MAX_SIDE} pixels")
        self.fps = float(rate.group(1)) if rate else 25.0
        self._demuxer = demuxer.group(1)
        self._proc = None  # ffmpeg decoding it, from the first frame asked for
        self._offset = 0.0  # where the current loop began, in output seconds
        self._current, self._count = None, 0

    def _start(self) -> None:
        self._proc = subprocess.Popen(
            [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-nostdin", "-loglevel", "error",
             "-protocol_whitelist", "file", "-f", self._demuxer, "-i", str(self.path),
             "-map", "0:v:0", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)

    def _read(self) -> np.ndarray | None:
        w, h = self.size
        data = self._proc.stdout.read(w * h * 3)
        if len(data) < w * h * 3:
            return None
        return np.frombuffer(data, np.uint8).reshape(h, w, 3)

    def at(self, t: float) -> np.ndarray:
        """The clip's frame showing at t seconds of the output (t never goes back)."""
        if self._proc is None and self._current is None:
            self._start()
        while self._current is None or t - self._offset >= self._count / self.fps:
            frame = self._read()
            if frame is None and not self._count:
                raise SnhcError(f"--background {self.path} has no frames ffmpeg can decode")
            if frame is None:  # the clip's end: from its start again
                self._offset += self._count / self.fps
                self.close()
                self._start()
                frame, self._count = self._read(), 0
                if frame is None:
                    raise SnhcError(f"--background {self.path} stopped decoding")
            self._current, self._count = frame, self._count + 1
        return self._current

    def close(self) -> None:
        if self._proc is not None:
            self._proc.kill()
            self._proc.wait()
            if self._proc.stdout:
                self._proc.stdout.close()
            self._proc = None
