"""The lips' inner edge as a curve: the mouth's opening is bounded by smooth curves through
the mesh's inner-lip vertices (centripetal Catmull-Rom, K points between two of them), not by
the 8-sided polygon the 85-vertex mesh has. The curve's points are extra vertices of the
drawn mesh (the stream and the FAPs are unchanged): each lip triangle on the opening becomes
a fan from its outer corner to the curve, so the lip's outer side stays the mesh's; the
photo's rows of teeth beneath follow the same curves (render/mouth.py).

    ids = layout(face)                  # the drawn loop, the fans
    extra = extras(face, vertices)      # (EXTRA, 2): the curve's points in this frame
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..face.derived import per_face
from ..face.model import LIP_PAIRS, Face

K = 4  # curve points between two of the mesh's inner-lip vertices
UPPER = ("2.5", *(u for u, _ in LIP_PAIRS), "2.4")  # corner to corner, over the top
LOWER = ("2.5", *(lo for _, lo in LIP_PAIRS), "2.4")
EXTRA = 2 * (len(UPPER) - 1) * K
BULGE = 0.5  # how far toward a fan's outer corner the curve may go (of that corner's height)


def through(points: np.ndarray, k: int = K) -> np.ndarray:
    """A centripetal Catmull-Rom curve through a chain of points, k more between each two
    (the ends' tangents by reflection): ((n - 1) * (k + 1) + 1, 2) points, the chain's own
    among them. (Barry and Goldman's pyramid, all segments at once: it runs every frame.)"""
    p = np.asarray(points, float)
    ext = np.concatenate([2 * p[:1] - p[1:2], p, 2 * p[-1:] - p[-2:-1]])
    p0, p1, p2, p3 = ext[:-3], ext[1:-2], ext[2:-1], ext[3:]  # each segment's four
    knot = np.maximum(np.linalg.norm(np.diff(ext, axis=0), axis=1), 1e-6) ** 0.5
    d0, d1, d2 = knot[:-2, None, None], knot[1:-1, None, None], knot[2:, None, None]
    u = np.linspace(0.0, 1.0, k + 2)[1:-1][None, :, None]  # the points between, per segment
    t = d0 + u * d1  # on the knots t0 = 0, t1 = d0, t2 = d0 + d1, t3 = d0 + d1 + d2
    t1, t2, t3 = d0, d0 + d1, d0 + d1 + d2
    a1 = ((t1 - t) * p0[:, None] + t * p1[:, None]) / t1
    a2 = ((t2 - t) * p1[:, None] + (t - t1) * p2[:, None]) / d1
    a3 = ((t3 - t) * p2[:, None] + (t - t2) * p3[:, None]) / d2
    b1 = ((t2 - t) * a1 + t * a2) / t2
    b2 = ((t3 - t) * a2 + (t - t1) * a3) / (t3 - t1)
    between = ((t2 - t) * b1 + (t - t1) * b2) / d1  # (segments, k, 2)
    out = np.concatenate([p[:-1, None], between], axis=1).reshape(-1, 2)
    return np.concatenate([out, p[-1:]])


def chains(upper: np.ndarray, lower: np.ndarray, k: int = K) -> tuple[np.ndarray, np.ndarray]:
    """The upper and lower curves through two chains that share their ends (the corners),
    the lower nowhere above the upper (where they would cross, both meet halfway)."""
    top, bottom = through(upper, k), through(lower, k)
    crossed = bottom[:, 1] < top[:, 1]
    mid = (top[crossed] + bottom[crossed]) / 2
    top[crossed], bottom[crossed] = mid, mid
    return top, bottom


@dataclass(frozen=True)
class Layout:
    """The drawn mesh around the opening: `upper`, `lower`: the mesh's vertex ids of the two
    chains; `loop`: the opening's boundary as ids into the face's vertices followed by the
    EXTRA curve points (85 + i), in MOUTH_LOOP's order; `across`: each loop point's partner
    on the other lip (a corner its own); `fans`: for each of the loop's 8 edges, the mesh
    triangle it belonged to, its outer corner and its curve points' ids."""

    upper: tuple[int, ...]
    lower: tuple[int, ...]
    loop: tuple[int, ...]
    across: tuple[int, ...]
    fans: tuple[tuple[int, int, tuple[int, ...]], ...]


@per_face
def layout(face: Face) -> Layout:
    nv = len(face.neutral)
    upper = tuple(face.index[n] for n in UPPER)
    lower = tuple(face.index[n] for n in LOWER)
    seg = len(UPPER) - 1
    up = [[upper[s]] + [nv + s * K + j for j in range(K)] for s in range(seg)] + [[upper[-1]]]
    lo = [[lower[s]] + [nv + (seg + s) * K + j for j in range(K)] for s in range(seg)] + \
        [[lower[-1]]]
    top, bottom = sum(up, []), sum(lo, [])
    loop = top + bottom[-2:0:-1]  # over the top, then back along the bottom
    u = len(top)  # loop[u + j] is bottom[u - 2 - j]; each lip point faces its partner
    across = [i if i in (0, u - 1) else 2 * u - 2 - i for i in range(u)] + \
        [u - 2 - j for j in range(u - 2)]
    fans = []
    inner = set(upper) | set(lower)
    for chain, ids in ((upper, up), (lower, lo)):
        for s in range(seg):
            a, b = chain[s], chain[s + 1]
            # the lip triangle on this edge: its third corner outside the opening (none in
            # a hand-made mesh that does not have the edge: there the chord is drawn)
            t = next((i for i, tri in enumerate(face.triangles.tolist()) if a in tri and b in tri
                      and not set(tri) <= inner), -1)
            c = next(v for v in face.triangles[t].tolist() if v not in (a, b)) if t >= 0 else a
            fans.append((t, c, tuple([a, *ids[s][1:], b])))
    return Layout(upper, lower, tuple(loop), tuple(across), tuple(fans))


def refine(face: Face, triangles: np.ndarray, base: int) -> np.ndarray:
    """`triangles` (some of the face's, by vertex id) with each lip triangle on the opening
    replaced by its fan to the curve, whose points are vertices base, base + 1, ..."""
    lay, nv = layout(face), len(face.neutral)
    fan_of = {tuple(sorted(face.triangles[t].tolist())): (c, ids) for t, c, ids in lay.fans
              if t >= 0}
    out = []
    for tri in np.asarray(triangles).tolist():
        fan = fan_of.get(tuple(sorted(tri)))
        if fan is None:
            out.append(tri)
            continue
        c, ids = fan
        ids = [i if i < nv else i - nv + base for i in ids]
        out += [[ids[j], ids[j + 1], c] for j in range(len(ids) - 1)]
    return np.array(out, np.int32).reshape(-1, 3)


def extras(face: Face, vertices: np.ndarray) -> np.ndarray:
    """(EXTRA, 2): the curve's points between the mesh's inner-lip vertices at `vertices`,
    none farther toward a fan's outer corner than BULGE of its height, and none where the
    fan would fold (there the chord's). All 8 fans at once: it runs every frame."""
    lay = layout(face)
    fans, missing = _fan_ends(face)
    v = np.asarray(vertices, float)
    top, bottom = chains(v[list(lay.upper)], v[list(lay.lower)])
    inner = np.concatenate([curve.reshape(-1, 2)[:-1].reshape(-1, K + 1, 2)[:, 1:]
                            for curve in (top, bottom)])  # (8, K, 2)
    a, b, c = (v[fans[:, i]] for i in range(3))
    d = b - a
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.maximum(np.linalg.norm(d, axis=1), 1e-9)[:, None]
    height = ((c - a) * n).sum(1)
    across = ((inner - a[:, None]) * n[:, None]).sum(2)  # (8, K) signed, toward c if > 0
    off = across / np.where(np.abs(height) < 1e-9, 1.0, height)[:, None]
    flat = (np.abs(height) < 1e-9)[:, None]  # a flat fan: onto its chord
    allowed = np.where(flat, 0.0, np.minimum(off, BULGE)) * height[:, None]
    pts = inner + ((allowed - across)[..., None] * n[:, None])
    chain = np.concatenate([a[:, None], pts, b[:, None]], 1) - c[:, None]
    turn = chain[:, :-1, 0] * chain[:, 1:, 1] - chain[:, :-1, 1] * chain[:, 1:, 0]
    whole = (a - c)[:, 0] * (b - c)[:, 1] - (a - c)[:, 1] * (b - c)[:, 0]
    folds = ~(turn * whole[:, None] > 0).all(1)  # there the chord: always in order
    folds |= missing  # no fan: the mesh's own edge
    chord = a[:, None] + np.arange(1, K + 1)[None, :, None] / (K + 1) * d[:, None]
    pts[folds] = chord[folds]
    return pts.reshape(-1, 2)


@per_face
def _fan_ends(face: Face) -> tuple[np.ndarray, np.ndarray]:
    """(8, 3): each fan's chord ends and outer corner, in the order of extras' points; and
    (8,): which edges have no lip triangle (a hand-made mesh's: drawn as their chord)."""
    fans = layout(face).fans
    return (np.array([[ids[0], ids[-1], c] for _, c, ids in fans]),
            np.array([t < 0 for t, _, _ in fans]))
