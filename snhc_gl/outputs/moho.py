"""Moho switch data (`.dat`) in: a drawn character's lip-sync track (Rhubarb, Papagayo,
Moho), `MohoSwitch1` then `FRAME SHAPE` lines (frames from 1, each shape held until the
next), as a .fap-like performance: each frame's FAP 1 the shape's viseme, switched on its
frame (no tween), for `snhc-gl render`; a character with drawn mouths draws each frame's
shape itself.

Shapes are Preston Blair's as Rhubarb names them (A-H, X) or as Papagayo writes them (MBP,
etc, E, AI, O, U, FV, L, WQ, rest; a file with any of those names is read as Papagayo's, so
its E is Rhubarb's C); each is drawn as one of the paper's visemes
(phonetics.RHUBARB_TO_PAPER: the inverse of the table the Rhubarb cues are exported by).
"""

from __future__ import annotations

from pathlib import Path

from ..animation import sampling
from ..core.errors import SnhcError
from ..core.fap import BLEND_MAX
from ..core.limits import MAX_FAP_FRAMES
from ..core.phonetics import PAPER_TO_MPEG4, RHUBARB_TO_PAPER
from .fapfile import FapFrame, FapStream

PRESTON_BLAIR = {"MBP": "A", "ETC": "B", "E": "C", "AI": "D", "O": "E", "U": "F", "WQ": "F",
                 "FV": "G", "L": "H", "REST": "X"}
TAIL_SECONDS = 0.5  # the last shape is held this long when no audio gives the length


def read(path: Path, fps: float, seconds: float | None = None) -> FapStream:
    """The switch data at `path` at `fps` frames a second, `seconds` long (its audio's;
    None: to its last switch and TAIL_SECONDS more); SnhcError naming the line of a
    malformed one."""
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise SnhcError(f"cannot read {path}: {getattr(exc, 'strerror', None) or exc}") \
            from None
    if not lines or lines[0].strip() != "MohoSwitch1":
        raise SnhcError(f"{path} is not Moho switch data (its first line is not MohoSwitch1)")
    switches: list[tuple[int, str]] = []
    named = {line.split()[1].upper() for line in lines[1:] if len(line.split()) == 2}
    blair = bool(named - set(RHUBARB_TO_PAPER))  # E is Rhubarb's unless Papagayo's names are
    for n, line in enumerate(lines[1:], 2):
        if not line.strip():
            continue
        parts = line.split()
        shape = parts[1].upper() if len(parts) == 2 else ""
        shape = PRESTON_BLAIR.get(shape, shape) if blair else shape
        if not parts[0].isdigit() or shape not in RHUBARB_TO_PAPER or int(parts[0]) < 1 or \
                (switches and int(parts[0]) <= switches[-1][0]) or \
                int(parts[0]) > MAX_FAP_FRAMES:
            raise SnhcError(f"{path} line {n}: {line.strip()[:40]!r} is not a FRAME SHAPE "
                            "switch (frames from 1, increasing; shapes A-H, X or Preston "
                            "Blair's names)")
        switches.append((int(parts[0]), shape))
    if not switches:
        raise SnhcError(f"{path} has no switches to render")
    count = sampling.frame_count(seconds, fps) if seconds else \
        switches[-1][0] + sampling.frame_count(TAIL_SECONDS, fps)
    out, shapes, at = [], [], 0
    for k in range(count):
        while at + 1 < len(switches) and switches[at + 1][0] <= k + 1:
            at += 1
        shape = switches[at][1] if switches[at][0] <= k + 1 else "X"
        v = PAPER_TO_MPEG4[RHUBARB_TO_PAPER[shape]]
        out.append(FapFrame(k, {}, (v, v, BLEND_MAX), None))
        shapes.append(shape)
    return FapStream(fps, out, Path(path).stem, tuple(shapes))
