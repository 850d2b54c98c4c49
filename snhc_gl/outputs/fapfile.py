"""The MPEG-4 `.fap` text format (version 2.1, as Xface and Greta write and read it).

Layout (reference/mpeg4_fba.md §4a): `#` comment lines; a header `version name fps nframes`;
then two lines per frame: a mask of 68 0/1 flags (FAPs 1-68), and the frame number followed
by one entry per masked FAP in FAP order. FAP 1 takes 4 tokens (viseme_select1,
viseme_select2, viseme_blend, viseme_def), FAP 2 takes 6 (expression_select1,
expression_intensity1, expression_select2, expression_intensity2, init_face,
expression_def); the others one number each, in FAPU. Fractional frame rates and float
values are read (Xface); every malformed line is bad input with its line number.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ..core.errors import SnhcError
from ..core.fap import BLEND_MAX, FAP2_MAX, N_FAPS
from ..core.limits import MAX_FAP_FPS, MAX_FAP_FRAMES

VERSION = "2.1"


@dataclass
class FapFrame:
    number: int
    values: dict[int, float] = field(default_factory=dict)  # low-level FAPs 3-68, FAPU
    viseme: tuple[int, int, int] | None = None  # FAP 1: select1, select2, blend (0-63)
    expression: tuple[int, int, int, int] | None = None  # FAP 2: sel1, int1, sel2, int2


@dataclass
class FapStream:
    fps: float
    frames: list[FapFrame]
    name: str = "snhc-gl"
    shapes: tuple[str, ...] = ()  # each frame's drawn mouth, where the source names it (Moho)


def write(stream: FapStream) -> str:
    lines = [f"# written by snhc-gl: MPEG-4 FAP stream, {len(stream.frames)} frames",
             f"{VERSION} {stream.name} {stream.fps:g} {len(stream.frames)}"]
    for fr in stream.frames:
        mask = [0] * N_FAPS
        entries = [str(fr.number)]
        if fr.viseme is not None:
            mask[0] = 1
            entries += [str(v) for v in fr.viseme] + ["0"]
        if fr.expression is not None:
            mask[1] = 1
            entries += [str(v) for v in fr.expression] + ["0", "0"]
        for n in sorted(fr.values):
            mask[n - 1] = 1
            v = fr.values[n]
            entries.append(str(int(v)) if float(v).is_integer() else f"{v:g}")
        lines.append(" ".join(map(str, mask)))
        lines.append(" ".join(entries))
    return "\n".join(lines) + "\n"


def read(path: Path) -> FapStream:
    """The .fap file at `path`, read a line at a time: a file that holds more frames than
    its header says is refused at the first extra frame, not after reading it all."""
    try:
        with open(path, encoding="utf-8", newline=None) as f:
            return parse(f, str(path))
    except UnicodeDecodeError:
        raise SnhcError(f"{path} is not a text .fap file (it has bytes that are not UTF-8)") \
            from None
    except OSError as exc:
        raise SnhcError(f"cannot read {path}: {exc}") from None


def parse(text: str | Iterable[str], name: str = "the .fap file") -> FapStream:
    lines = text.splitlines() if isinstance(text, str) else text

    def rows_of():
        for i, line in enumerate(lines):
            if "\x00" in line:
                raise SnhcError(f"{name} is not a text .fap file (it holds binary data)")
            if line.strip() and not line.lstrip().startswith("#"):
                yield i + 1, line.split()
    rows = rows_of()

    def bad(line: int, what: str) -> SnhcError:
        return SnhcError(f"{name} line {line}: {what}")

    line, head = next(rows, (0, None))
    if head is None:
        raise SnhcError(f"{name} is empty: a .fap file starts with 'version name fps frames'")
    if len(head) != 4:
        raise bad(line, "the header must be 'version name fps frames', e.g. '2.1 talk 25 100'")
    fps = _number(head[2], line, bad, "the frame rate")
    count = _number(head[3], line, bad, "the frame count")
    if not 0 < fps <= MAX_FAP_FPS:
        raise bad(line, f"frame rate {head[2]} is out of range (0-1000)")
    if count != int(count) or not 0 <= count <= MAX_FAP_FRAMES:
        raise bad(line, f"frame count {head[3]} is not a whole number 0-{MAX_FAP_FRAMES}")
    frames = []
    for mline, mask_tokens in rows:
        if len(frames) == int(count):
            raise bad(line, f"the header says {int(count)} frames, the file has more")
        vline, values = next(rows, (None, None))
        if values is None:
            raise bad(mline, "a mask line without its value line")
        frames.append(_frame(mline, mask_tokens, vline, values, bad))
    if len(frames) != int(count):
        raise bad(line, f"the header says {int(count)} frames, the file has {len(frames)}")
    return FapStream(fps, frames, head[1])


def _number(token: str, line: int, bad, what: str) -> float:
    try:
        v = float(token)
    except ValueError:
        raise bad(line, f"{what} {token!r} is not a number") from None
    if not math.isfinite(v):
        raise bad(line, f"{what} {token!r} is not a finite number")
    return v


def _frame(mline: int, mask_tokens: list[str], vline: int, values: list[str], bad) -> FapFrame:
    if len(mask_tokens) != N_FAPS or any(t not in ("0", "1") for t in mask_tokens):
        raise bad(mline, f"a mask line holds {N_FAPS} flags of 0 or 1 "
                         f"(this one has {len(mask_tokens)} tokens)")
    mask = [t == "1" for t in mask_tokens]
    need = 1 + 4 * mask[0] + 6 * mask[1] + sum(mask[2:])
    if len(values) != need:
        raise bad(vline, f"the mask asks for {need} tokens (frame number and values), "
                         f"the line has {len(values)}")
    nums = [_number(t, vline, bad, "value") for t in values]
    frame = FapFrame(int(nums[0]))
    at = 1
    if mask[0]:
        s1, s2, blend = (int(round(x)) for x in nums[at:at + 3])
        if not (0 <= s1 <= 14 and 0 <= s2 <= 14 and 0 <= blend <= BLEND_MAX):
            raise bad(vline, "FAP 1 needs visemes 0-14 and a blend 0-63")
        frame.viseme = (s1, s2, blend)
        at += 4
    if mask[1]:
        e1, i1, e2, i2 = (int(round(x)) for x in nums[at:at + 4])
        if not (0 <= e1 <= 6 and 0 <= e2 <= 6 and 0 <= i1 <= FAP2_MAX and 0 <= i2 <= FAP2_MAX):
            raise bad(vline, "FAP 2 needs expressions 0-6 and intensities 0-63")
        frame.expression = (e1, i1, e2, i2)
        at += 6
    for n in range(3, N_FAPS + 1):
        if mask[n - 1]:
            frame.values[n] = nums[at]
            at += 1
    return frame
