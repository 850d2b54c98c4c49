"""A run's performances written as a parameter stream beside its video (`say --stream`): the
same bytes `encode` writes for the same request, made from the performances the frames are
drawn from, so nothing is transcribed or synthesised twice.

The tap sees each performance as the take prepares it (`through`); its sink is one of the
frame loop's, so the stream is published with the run's other outputs, whole or not at all.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from pathlib import Path

from ..core.files import Outputs
from ..core.performance import Performance
from ..face.model import Face
from ..stream.session import TIMINGS, StreamWriter
from .request import SayOptions, stream_header


class StreamTap:
    """The stream of the performances that pass `through` it."""

    def __init__(self, target: Path | None, face: Face, opts: SayOptions):
        self.target, self.face, self.opts = target, face, opts
        self.writer: StreamWriter | None = None
        self.data = bytearray()

    def through(self, perfs: Iterable[Performance]) -> Iterator[Performance]:
        for perf in perfs:
            if self.writer is None:  # a recording's header carries its own rate
                recorded = perf if perf.timing in TIMINGS else None
                self.writer = StreamWriter(stream_header(self.face, self.opts, recorded))
            self.data += self.writer.utterance(perf)
            yield perf

    def stream(self) -> bytes:
        """The whole stream: what has passed, and the end."""
        return bytes(self.data + self.writer.end())

    def sink(self, outputs: Outputs) -> "_StreamSink":
        return _StreamSink(self, outputs.file(Path(self.target), ".snhc"))


class _StreamSink:
    draws = False

    def __init__(self, tap: StreamTap, path: Path):
        self._tap, self._path = tap, path

    def start(self, placement) -> None:
        pass

    def frame(self, fr, image, points) -> None:
        pass

    def finish(self) -> None:  # every performance has passed the tap by now
        self._path.write_bytes(self._tap.stream())

    def abort(self) -> None:
        pass
