"""The head's motion in a frame (`HeadPose`), and the head-and-shoulder scene around the
85-vertex face that it moves: two rings of vertices outside the
face mesh's outer ring, so that the head turns and nods with its hair and ears while the
shoulders and the photo's border stay.

Estimated from the face alone (no segmentation), on 24 rays from the centre of the face's
outer ring c, each ring a distance beyond the face's ring along its ray, in units of the
eye separation ES0:

* the head's outline `H`, 0.35 ES0 beyond the face's ring at the sides (ears, the hair over
  them), 1.1 ES0 above it (hair, the top of the skull), 0.3 ES0 below the chin (the neck
  under the jaw): it moves with the head, rigidly above, less on the neck (a share
  `1 - 0.6 down^2`, down the ray's downward part);
* the still ring `B`, 0.9 ES0 beyond `H`: the background near the head and the neck down to
  the shoulders stretch smoothly between `H` and `B`; `B` and everything outside it (the
  shoulders, the photo's border) never move.

A ring vertex is kept inside the photo, STILL_MARGIN pixels off its border (no triangle
reaches those pixels: they are the photo's, always), and its share of the head's motion
falls to 0 within 0.5 ES0 of the border, so the border never moves even where the head
touches it; only where the face's own ring comes within MIN_BAND (0.25 ES0) of the border
(a face the photo cuts) do the rings go past it, and the border moves with the face there.
Triangles: the face's ring and `H` stitched by angle, `H` and `B` by quads. Indices below 85
are the face's vertices, from 85 the scene's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .meshfit import orientation

N_RAYS = 24
SIDE, TOP, NECK, BAND = 0.35, 1.1, 0.3, 0.9  # in ES0
BORDER_FADE = 0.5  # ES0
STILL_MARGIN = 3.0  # photo pixels along its border that no triangle reaches: they never move
MIN_BAND = 0.25  # ES0: the least band kept between the face's ring and the border


@dataclass(frozen=True, eq=False)
class Scene:
    """The scene layer: its vertices at rest (photo pixels), each one's share of the head's
    motion (1 moves with the head, 0 stays) and its triangles (indices: face vertices
    first, then these)."""

    vertices: np.ndarray  # (n, 2)
    weights: np.ndarray  # (n,)
    triangles: np.ndarray  # (m, 3) int32

    def as_dict(self) -> dict:
        return {"vertices": [[round(float(x), 3), round(float(y), 3)] for x, y in self.vertices],
                "weights": [round(float(w), 4) for w in self.weights],
                "triangles": self.triangles.tolist()}

    def fits(self, neutral: np.ndarray) -> bool:
        """Whether its triangles go round these face vertices, none flat or flipped."""
        if not len(self.triangles):
            return True
        around = 0.5 * orientation(np.concatenate([neutral, self.vertices]), self.triangles)
        return not np.any(np.abs(around) < 1e-3) and (np.all(around > 0) or np.all(around < 0))

    @classmethod
    def from_dict(cls, data: dict, n_face: int) -> Scene:
        v = np.asarray(data["vertices"], float).reshape(-1, 2)
        w = np.asarray(data["weights"], float)
        t = np.asarray(data["triangles"], np.int32).reshape(-1, 3)
        if len(w) != len(v) or (len(t) and (t.min() < 0 or t.max() >= n_face + len(v))) or \
                not np.all(np.isfinite(v)) or np.any((w < 0) | (w > 1)):
            raise ValueError("its scene layer is malformed (vertices, weights in 0-1, "
                             "triangles over the face's and the scene's vertices)")
        return cls(v, w, t)


@dataclass(frozen=True)
class HeadPose:
    """The head's motion in a frame: turned by `roll` radians about `pivot` (+ toward the
    face's right shoulder), then shifted by `shift` pixels times each point's depth."""

    pivot: np.ndarray
    roll: float
    shift: np.ndarray

    def apply(self, points: np.ndarray, depth: np.ndarray | float = 1.0) -> np.ndarray:
        c, s = np.cos(-self.roll), np.sin(-self.roll)
        d = points - self.pivot
        turned = self.pivot + np.stack([c * d[..., 0] - s * d[..., 1],
                                        s * d[..., 0] + c * d[..., 1]], -1)
        return turned + np.asarray(depth, float)[..., None] * self.shift


def ring_of(face) -> np.ndarray:
    """The face mesh's outer ring (its `ring.` vertices) at rest, in photo pixels."""
    return np.array([face.point(n) for n in face.names if n.startswith("ring.")])


def _ray_exit(polygon: np.ndarray, c: np.ndarray, u: np.ndarray) -> float:
    """How far along the ray c + t u it leaves the polygon (the largest crossing)."""
    best = 0.0
    a, b = polygon, np.roll(polygon, -1, axis=0)
    e = b - a
    for p, q in zip(a - c, e):
        den = u[0] * q[1] - u[1] * q[0]
        if abs(den) < 1e-12:
            continue
        t = (p[0] * q[1] - p[1] * q[0]) / den
        s = (p[0] * u[1] - p[1] * u[0]) / den
        if t > 0 and -1e-9 <= s <= 1 + 1e-9:
            best = max(best, t)
    return best


def _to_border(c: np.ndarray, u: np.ndarray, size: tuple[int, int], margin: float) -> float:
    """How far along the ray from c (inside the photo) it comes within `margin` of the
    photo's border."""
    ts = []
    for k, limit in ((0, size[0]), (1, size[1])):
        if u[k] > 1e-12:
            ts.append((limit - margin - c[k]) / u[k])
        elif u[k] < -1e-12:
            ts.append((margin - c[k]) / u[k])
    return min(ts)


def _stitch(inner_angles: np.ndarray, outer_angles: np.ndarray, inner_ids: list[int],
            outer_ids: list[int]) -> list[list[int]]:
    """Triangles between two closed rings around one centre, both in increasing angle."""
    n, m = len(inner_ids), len(outer_ids)
    tris, i, j = [], 0, 0
    unwrap_i = np.concatenate([inner_angles, inner_angles[:1] + 2 * math.pi])
    unwrap_j = np.concatenate([outer_angles, outer_angles[:1] + 2 * math.pi])
    while i < n or j < m:
        if j >= m or (i < n and unwrap_i[i + 1] <= unwrap_j[j + 1]):
            tris.append([inner_ids[i % n], outer_ids[j % m], inner_ids[(i + 1) % n]])
            i += 1
        else:
            tris.append([inner_ids[i % n], outer_ids[j % m], outer_ids[(j + 1) % m]])
            j += 1
    return tris


def build(ring: np.ndarray, ring_ids: list[int], es0: float, size: tuple[int, int],
          n_face: int) -> Scene:
    """The scene around a face whose outer ring (in order) is `ring`, vertex ids `ring_ids`."""
    c = ring.mean(axis=0)
    w, h = size
    inside_c = np.clip(c, STILL_MARGIN + 1.0, [w - STILL_MARGIN - 1.0, h - STILL_MARGIN - 1.0])
    ring_angles = np.arctan2(ring[:, 1] - c[1], ring[:, 0] - c[0]) % (2 * math.pi)
    order = np.argsort(ring_angles)
    start = float(ring_angles[order[0]])
    rays = (start + 2 * math.pi * (np.arange(N_RAYS) + 0.5) / N_RAYS) % (2 * math.pi)
    rays = np.sort(rays)
    head, still, weights_h = [], [], []
    for theta in rays:
        u = np.array([math.cos(theta), math.sin(theta)])
        up, down = max(0.0, -u[1]), max(0.0, u[1])
        r_face = _ray_exit(ring, c, u)
        border = _to_border(inside_c, u, size, STILL_MARGIN) + float(np.dot(inside_c - c, u))
        # each ring inside the one beyond it, and both inside the photo's still margin where
        # a band of MIN_BAND is left there beyond the face's own ring (a face the border cuts
        # moves its border with it: a thinner band would fold)
        r_head = r_face + es0 * (SIDE + (TOP - SIDE) * up - (SIDE - NECK) * down)
        if border - 2.0 >= r_face + MIN_BAND * es0:
            r_head = min(r_head, border - 2.0)
        r_still = max(min(r_head + BAND * es0, border), r_head + 2.0)
        p_head = c + r_head * u
        head.append(p_head)
        still.append(c + r_still * u)
        gap = min(p_head[0], p_head[1], w - p_head[0], h - p_head[1])
        fade = float(np.clip(gap / (BORDER_FADE * es0), 0.0, 1.0))
        weights_h.append((1.0 - 0.6 * down * down) * fade)
    head_ids = [n_face + k for k in range(N_RAYS)]
    still_ids = [n_face + N_RAYS + k for k in range(N_RAYS)]
    tris = _stitch(ring_angles[order], rays, [ring_ids[i] for i in order], head_ids)
    for k in range(N_RAYS):
        a, b = head_ids[k], head_ids[(k + 1) % N_RAYS]
        tris += [[a, still_ids[k], still_ids[(k + 1) % N_RAYS]],
                 [a, still_ids[(k + 1) % N_RAYS], b]]
    vertices = np.array(head + still, float)
    weights = np.array(weights_h + [0.0] * N_RAYS)
    return Scene(vertices, weights, np.array(tris, np.int32))
