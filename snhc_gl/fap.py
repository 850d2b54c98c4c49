"""MPEG-4 facial animation parameters: the 68 FAPs, their units and directions.

FAP values are integers in FAP units (FAPU) relative to the neutral face, exactly as MPEG-4
defines them (reference/mpeg4_fba.md §1, §3). A frame's low-level FAPs are a numpy vector
indexed by FAP number (index 0 and the high-level FAPs 1-2 unused there).
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass

import numpy as np

from .paths import asset_path

N_FAPS = 68  # FAP numbers 1..68; arrays have N_FAPS + 1 entries, index 0 unused

#: The positive direction of a FAP in image coordinates (x right, y down). "Left" is the
#: face's own left, which is the image's right for an unmirrored frontal photo.
_DIRECTION = {"down": (0.0, 1.0), "up": (0.0, -1.0), "left": (1.0, 0.0),
              "right": (-1.0, 0.0)}


@dataclass(frozen=True)
class FapSpec:
    number: int
    name: str
    unit: str  # MNS, MW, ES, ENS, IRISD or AU
    direction: str  # "down", "up", "left", "right", "forward", ...
    point: str  # the feature point it moves
    limit: int  # |value| limit in FAPU (I-frame max x QP, §5)

    @property
    def image_direction(self) -> tuple[float, float] | None:
        """Unit vector of a positive value in the image plane; None where a 2-D head cannot
        show it (thrusts; rotations, whose unit is an angle)."""
        return None if self.unit == "AU" else _DIRECTION.get(self.direction)


@functools.cache
def fap_table() -> dict[int, FapSpec]:
    """FAPs 3-68 from assets/fap_table.json (a copy of reference/mpeg4_fba.md §1)."""
    rows = json.loads(asset_path("fap_table.json").read_text(encoding="utf-8"))["faps"]
    return {r[0]: FapSpec(r[0], r[1], r[2], r[3], r[4], r[5] * r[6]) for r in rows}


def fap_number(name_or_number: str | int) -> int:
    """3 -> 3; "open_jaw" -> 3."""
    if isinstance(name_or_number, int) or str(name_or_number).isdigit():
        n = int(name_or_number)
        if n not in fap_table():
            raise KeyError(f"FAP {n} is not a low-level FAP (3-68)")
        return n
    for spec in fap_table().values():
        if spec.name == name_or_number:
            return spec.number
    raise KeyError(f"no FAP named {name_or_number!r}")


def fap_vector(values: dict[int, float]) -> np.ndarray:
    """A FAP vector (index = FAP number) from {number: value}."""
    vec = np.zeros(N_FAPS + 1)
    for number, value in values.items():
        vec[fap_number(number)] = value
    return vec


def limits() -> np.ndarray:
    """Per-FAP |value| limits as a vector (index = FAP number)."""
    lim = np.full(N_FAPS + 1, np.inf)
    for n, spec in fap_table().items():
        lim[n] = spec.limit
    return lim


@functools.cache
def viseme_faps() -> dict[int, np.ndarray]:
    """Viseme number (0-18, Table 2) -> its low-level FAP vector (assets/visemes.json)."""
    data = json.loads(asset_path("visemes.json").read_text(encoding="utf-8"))["visemes"]
    return {int(v): fap_vector({int(k): x for k, x in d["faps"].items()})
            for v, d in data.items()}
