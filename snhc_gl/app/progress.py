"""The progress line long work shows on a terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable


def terminal_progress() -> Callable[[int, int, float, float], None] | None:
    """A progress line on stderr (frames, x real time) when it is a terminal; else None."""
    if not sys.stderr.isatty():
        return None

    def show(done: int, total: int, video_seconds: float, elapsed: float) -> None:
        end = "\n" if done == total else ""
        print(f"\rframe {done}/{total}  {video_seconds / max(elapsed, 1e-9):.1f}x real time",
              end=end, file=sys.stderr, flush=True)
    return show
