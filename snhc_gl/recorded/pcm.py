"""Audio decoded by the bundled ffmpeg into 16-bit PCM, read with a bound: ffmpeg's output is
read into a buffer of at most `most` samples and ffmpeg stopped there, so a few compressed
bytes that expand to hours (an Opus bomb, a header claiming 1 Hz) cost at most the bound,
never all of what they would decode to.

The buffer is allocated for the bound up front but the system commits only the pages
written, so a short recording costs its own length.
"""

from __future__ import annotations

import subprocess
import threading

import imageio_ffmpeg
import numpy as np


class DecodeFailed(Exception):
    """ffmpeg failed; its message (the last line it printed) is the exception's text."""


def decode(args: list[str], most: int, data: bytes | None = None) -> tuple[np.ndarray, bool]:
    """ffmpeg with `args` (input options and file, or '-' to read `data`; the output must
    be s16le on stdout): (its samples, at most `most` of them, and whether it had more)."""
    proc = subprocess.Popen([imageio_ffmpeg.get_ffmpeg_exe(), "-nostdin", "-v", "error",
                             *args], stdin=subprocess.DEVNULL if data is None else subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, bufsize=0)
    errors: list[bytes] = []
    helpers = [threading.Thread(target=_tail, args=(proc.stderr, errors), daemon=True)]
    if data is not None:
        helpers.append(threading.Thread(target=_feed, args=(proc.stdin, data), daemon=True))
    for t in helpers:
        t.start()
    out = np.empty(most + 1, "<i2")
    view, filled = memoryview(out).cast("B"), 0
    read = False
    try:
        while filled < len(view):
            n = proc.stdout.readinto(view[filled:])
            if not n:
                break
            filled += n
        read = True
    finally:
        more = filled == len(view)
        if more or not read:
            proc.kill()  # at the bound, or unwinding (a signal)
        proc.stdout.close()
        code = proc.wait()
        for t in helpers:
            t.join(5)
    if code != 0 and not more:
        text = b"".join(errors).decode(errors="replace").strip().splitlines()
        raise DecodeFailed(text[-1][:200] if text else f"ffmpeg exited with {code}")
    return out[:min(filled // 2, most)], more


def _tail(stream, into: list[bytes], keep: int = 4096) -> None:
    """Read a pipe to its end, keeping its last `keep` bytes (ffmpeg may warn endlessly)."""
    tail = b""
    for chunk in iter(lambda: stream.read(65536), b""):
        tail = (tail + chunk)[-keep:]
    into.append(tail)


def _feed(stream, data: bytes) -> None:
    try:
        stream.write(data)
    except (BrokenPipeError, ValueError, OSError):
        pass  # ffmpeg stopped reading: it was stopped, or it failed (its message says)
    finally:
        try:
            stream.close()
        except OSError:
            pass
