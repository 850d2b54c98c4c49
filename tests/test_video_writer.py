"""The video writer feeds ffmpeg from a thread of its own, a few frame buffers ahead of the
caller (outputs/video.VideoWriter): the frames arrive whole and in order, the caller's
array is its own again as soon as write() returns, and an ffmpeg that stops is one error,
not a hang."""

import threading

import imageio_ffmpeg
import numpy as np
import pytest

from snhc_gl.core.errors import SnhcError
from snhc_gl.outputs.video import CONTAINERS, VideoWriter

SIZE = (64, 48)


def test_frames_arrive_in_order_though_the_callers_array_is_reused(tmp_path):
    out = tmp_path / "levels.mkv"
    writer = VideoWriter(out, CONTAINERS[".mkv"], SIZE, 30, None)
    frame = np.empty((SIZE[1], SIZE[0], 4), np.uint8)  # one array, as the renderer's
    levels = list(range(20, 240, 10))  # more frames than the writer holds ahead
    assert len(levels) > 4 * VideoWriter.AHEAD
    for level in levels:
        frame[...] = level
        frame[..., 3] = 255
        writer.write(frame)
        frame[...] = 0  # the caller draws the next frame into it at once
    writer.close()
    decoded = list(imageio_ffmpeg.read_frames(str(out)))[1:]
    got = [int(np.frombuffer(f, np.uint8).mean().round()) for f in decoded]
    assert len(got) == len(levels)
    assert max(abs(g - want) for g, want in zip(got, levels)) <= 2, got


def test_an_ffmpeg_that_cannot_write_is_one_error_and_no_thread_is_left(tmp_path):
    before = threading.active_count()
    writer = VideoWriter(tmp_path / "no" / "such" / "folder.mp4", CONTAINERS[".mp4"], SIZE,
                         30, None)
    frame = np.zeros((SIZE[1], SIZE[0], 4), np.uint8)
    with pytest.raises(SnhcError, match="ffmpeg could not write the video"):
        for _ in range(200):  # ffmpeg exits at once: the pipe breaks under the feeder
            writer.write(frame)
        writer.close()
    writer.abort()  # as a failed run does; harmless after the error
    assert threading.active_count() == before
