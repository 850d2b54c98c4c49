"""MPEG-4 facial animation parameters: the 68 FAPs, their units and directions.

FAP values are integers in FAP units (FAPU) relative to the neutral face, exactly as MPEG-4
defines them (reference/mpeg4_fba.md §1, §3). A frame's low-level FAPs are a numpy vector
indexed by FAP number (index 0 and the high-level FAPs 1-2 unused there).
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from .paths import asset_path

N_FAPS = 68  # FAP numbers 1..68; arrays have N_FAPS + 1 entries, index 0 unused
BLEND_MAX = 63  # FAP 1's viseme_blend runs 0-63 (63: viseme_select1 alone)
FAP2_MAX = 63  # FAP 2's expression intensities run 0-63 (the paper's: 0-15)


class Fap(IntEnum):
    """The low-level FAPs by their MPEG-4 names (ISO/IEC 14496-2 Annex C; unit, positive
    direction and the feature point moved, from assets/fap_table.json)."""

    VISEME = 1  # high-level: viseme_select1, viseme_select2, viseme_blend
    EXPRESSION = 2  # high-level: two expressions and their intensities
    OPEN_JAW = 3  # MNS, down, 2.1
    LOWER_T_MIDLIP = 4  # MNS, down, 2.2
    RAISE_B_MIDLIP = 5  # MNS, up, 2.3
    STRETCH_L_CORNERLIP = 6  # MW, left, 2.4
    STRETCH_R_CORNERLIP = 7  # MW, right, 2.5
    LOWER_T_LIP_LM = 8  # MNS, down, 2.6
    LOWER_T_LIP_RM = 9  # MNS, down, 2.7
    RAISE_B_LIP_LM = 10  # MNS, up, 2.8
    RAISE_B_LIP_RM = 11  # MNS, up, 2.9
    RAISE_L_CORNERLIP = 12  # MNS, up, 2.4
    RAISE_R_CORNERLIP = 13  # MNS, up, 2.5
    THRUST_JAW = 14  # MNS, forward, 2.1
    SHIFT_JAW = 15  # MW, right, 2.1
    PUSH_B_LIP = 16  # MNS, forward, 2.3
    PUSH_T_LIP = 17  # MNS, forward, 2.2
    DEPRESS_CHIN = 18  # MNS, up, 2.10
    CLOSE_T_L_EYELID = 19  # IRISD, down, 3.1
    CLOSE_T_R_EYELID = 20  # IRISD, down, 3.2
    CLOSE_B_L_EYELID = 21  # IRISD, up, 3.3
    CLOSE_B_R_EYELID = 22  # IRISD, up, 3.4
    YAW_L_EYEBALL = 23  # AU, left, 3.5
    YAW_R_EYEBALL = 24  # AU, left, 3.6
    PITCH_L_EYEBALL = 25  # AU, down, 3.5
    PITCH_R_EYEBALL = 26  # AU, down, 3.6
    THRUST_L_EYEBALL = 27  # ES, forward, 3.5
    THRUST_R_EYEBALL = 28  # ES, forward, 3.6
    DILATE_L_PUPIL = 29  # IRISD, growing, 3.5
    DILATE_R_PUPIL = 30  # IRISD, growing, 3.6
    RAISE_L_I_EYEBROW = 31  # ENS, up, 4.1
    RAISE_R_I_EYEBROW = 32  # ENS, up, 4.2
    RAISE_L_M_EYEBROW = 33  # ENS, up, 4.3
    RAISE_R_M_EYEBROW = 34  # ENS, up, 4.4
    RAISE_L_O_EYEBROW = 35  # ENS, up, 4.5
    RAISE_R_O_EYEBROW = 36  # ENS, up, 4.6
    SQUEEZE_L_EYEBROW = 37  # ES, right, 4.1
    SQUEEZE_R_EYEBROW = 38  # ES, left, 4.2
    PUFF_L_CHEEK = 39  # ES, left, 5.1
    PUFF_R_CHEEK = 40  # ES, right, 5.2
    LIFT_L_CHEEK = 41  # ENS, up, 5.3
    LIFT_R_CHEEK = 42  # ENS, up, 5.4
    SHIFT_TONGUE_TIP = 43  # MW, right, 6.1
    RAISE_TONGUE_TIP = 44  # MNS, up, 6.1
    THRUST_TONGUE_TIP = 45  # MW, forward, 6.1
    RAISE_TONGUE = 46  # MNS, up, 6.2
    TONGUE_ROLL = 47  # AU, concave_up, 6.3
    HEAD_PITCH = 48  # AU, down, 7.1
    HEAD_YAW = 49  # AU, left, 7.1
    HEAD_ROLL = 50  # AU, right, 7.1
    LOWER_T_MIDLIP_O = 51  # MNS, down, 8.1
    RAISE_B_MIDLIP_O = 52  # MNS, up, 8.2
    STRETCH_L_CORNERLIP_O = 53  # MW, left, 8.3
    STRETCH_R_CORNERLIP_O = 54  # MW, right, 8.4
    LOWER_T_LIP_LM_O = 55  # MNS, down, 8.5
    LOWER_T_LIP_RM_O = 56  # MNS, down, 8.6
    RAISE_B_LIP_LM_O = 57  # MNS, up, 8.7
    RAISE_B_LIP_RM_O = 58  # MNS, up, 8.8
    RAISE_L_CORNERLIP_O = 59  # MNS, up, 8.3
    RAISE_R_CORNERLIP_O = 60  # MNS, up, 8.4
    STRETCH_L_NOSE = 61  # ENS, left, 9.1
    STRETCH_R_NOSE = 62  # ENS, right, 9.2
    RAISE_NOSE = 63  # ENS, up, 9.3
    BEND_NOSE = 64  # ENS, right, 9.3
    RAISE_L_EAR = 65  # ENS, up, 10.1
    RAISE_R_EAR = 66  # ENS, up, 10.2
    PULL_L_EAR = 67  # ENS, left, 10.3
    PULL_R_EAR = 68  # ENS, right, 10.4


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


# ---- the rules every frame's FAPs obey ---------------------------------------------------

@functools.cache
def influence_asset() -> dict:
    """assets/fap_influence.json: the face model's influence weights (face/model.py) and limits."""
    return json.loads(asset_path("fap_influence.json").read_text(encoding="utf-8"))


@functools.cache
def model_limits() -> tuple[np.ndarray, np.ndarray]:
    """Per-FAP (min, max) vectors: the face model's limits where it sets them
    (assets/fap_influence.json), MPEG-4's elsewhere."""
    hi = limits()
    lo = -hi
    for k, (a, b) in influence_asset()["limits"].items():
        lo[int(k)], hi[int(k)] = a, b
    return lo, hi


#: The FAPs that open the lips: the jaw, the inner and outer lip heights.
LIP_OPENING_FAPS = (Fap.OPEN_JAW, Fap.LOWER_T_MIDLIP, Fap.RAISE_B_MIDLIP, Fap.LOWER_T_LIP_LM,
                    Fap.LOWER_T_LIP_RM, Fap.RAISE_B_LIP_LM, Fap.RAISE_B_LIP_RM,
                    Fap.LOWER_T_MIDLIP_O, Fap.RAISE_B_MIDLIP_O, Fap.LOWER_T_LIP_LM_O,
                    Fap.LOWER_T_LIP_RM_O, Fap.RAISE_B_LIP_LM_O, Fap.RAISE_B_LIP_RM_O)

#: (upper, lower) eyelid FAPs of each eye: together they can close the eye, no further.
EYELID_FAPS = ((Fap.CLOSE_T_L_EYELID, Fap.CLOSE_B_L_EYELID),
               (Fap.CLOSE_T_R_EYELID, Fap.CLOSE_B_R_EYELID))
EYE_CLOSED = 1024  # IRISD0 is the neutral lid gap, so 1024 IRISD closes it


def constrain(faps: np.ndarray) -> np.ndarray:
    """Summed FAPs clamped to the model's limits; an upper lid stops at the lower lid."""
    lo, hi = model_limits()
    f = np.clip(faps, lo, hi)
    for upper, lower in EYELID_FAPS:
        if f[upper] + f[lower] > EYE_CLOSED:
            f[upper] = EYE_CLOSED - f[lower]
    return f
