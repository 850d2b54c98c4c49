"""Where the person goes in a scene: `--place` presets that frame head and shoulders as a
newsroom does, or the user's own X, Y, SCALE.

* `left`, `right`, `centre` (the default): the head about a third of the frame's height
  (HEAD_SHARE; the head is the face's outer ring and the hair over it, HAIR), its centre at
  0.3, 0.7 or 0.5 of the width, the photo's lower edge (the shoulders) on the frame's;
* `full`: the photo covering the frame, the head in its middle where the photo allows.

A preset never enlarges the photo past its own resolution (it would look soft): it is drawn
at its own size then, with one warning; so is a SCALE over 1 asked for by hand.

    x, y, scale = framing(face, (w, h), "left")   # the head's centre in the scene, the scale
"""

from __future__ import annotations

import logging

import numpy as np

from ..face.scene import ring_of

log = logging.getLogger("snhc_gl")

PRESETS = {"left": 0.3, "centre": 0.5, "right": 0.7, "full": None}
HEAD_SHARE = 1 / 3  # of the frame's height
HAIR = 0.3  # the head reaches this share of the face ring's height above the ring
HEADROOM = 0.06  # of the frame's height: the least space above the head


def framing(face, size: tuple[int, int], place) -> tuple[float, float, float]:
    """(x, y, scale): where the head's centre (its outer ring's centroid) goes in a scene of
    `size`, and the photo's scale, for a preset's name or the user's (x, y, scale)."""
    if not isinstance(place, str):
        x, y, scale = place
        if scale > 1:
            log.warning("the photo is enlarged %.2gx past its own resolution (--place ...,%g): "
                        "it will look soft; a larger photo of the face looks sharper",
                        scale, scale)
        return x, y, scale
    w, h = size
    pw, ph = face.size
    ring = ring_of(face)
    cx, cy = ring.mean(axis=0)
    top, bottom = ring[:, 1].min(), ring[:, 1].max()
    head = (bottom - top) * (1 + HAIR)
    share = PRESETS[place]
    wanted = max(w / pw, h / ph) if share is None else HEAD_SHARE * h / head
    scale = min(wanted, 1.0)
    if wanted > 1.0:
        log.warning("the photo is too small for --place %s (it would be enlarged %.2gx); it "
                    "is drawn at its own size: a larger photo of the face fills the framing",
                    place, wanted)
    if share is None:  # covering: the head centred where the photo allows
        ox = np.clip(w / 2 - cx * scale, min(w - pw * scale, 0), max(w - pw * scale, 0))
        oy = h - ph * scale
    else:
        ox = share * w - cx * scale
        oy = h - ph * scale  # the shoulders on the frame's lower edge
        head_top = oy + (top - (bottom - top) * HAIR) * scale
        oy += max(0.0, HEADROOM * h - head_top)
    return cx * scale + ox, cy * scale + oy, scale
