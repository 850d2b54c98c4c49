"""Placing a triangle mesh's free vertices around fixed ones, so that no triangle folds.

Two steps, pure numpy, used by fit.py:

* `arap`: as-rigid-as-possible deformation (Sorkine & Alexa 2007, in 2-D): the fixed
  vertices are pinned where the landmarks put them and the free ones follow, each vertex's
  one-ring turned (not sheared) from the rest shape as far as the pins allow. It follows
  the landmarks locally, which one global affine plus interpolated residuals did not: a
  wide smile carries the cheeks and folds out with the lip corners, a turned head
  squeezes the free vertices of its far half.
* `relax`: no placement guarantees validity when pinned vertices lie inside the mesh
  (Tutte's and harmonic maps' guarantees need a convex pinned boundary). So each free
  vertex (or group of vertices that move as one, such as a closed mouth's upper and lower
  inner-lip points) is moved, one at a time, to the nearest point of the convex region where
  every triangle around it is positively oriented with angles of at least MIN_ANGLE at its
  other corners (within a reach; smaller angles where the landmarks allow no more): a 2-D
  projection onto a few half-planes. Vertices already inside their region do not move. Repeated until
  a pass moves nothing; an empty region means the pinned vertices themselves are
  inconsistent, and the error names them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The smallest angle the relaxation leaves at the corners opposite a free vertex, degrees.
MIN_ANGLE = 8.0
#: The smallest angle kept where the given points allow no more (degrees).
FLOOR_ANGLE = 0.05
ARAP_ITERATIONS = 30
MAX_PASSES = 50


def orientation(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Twice each triangle's signed area (positive: counter-clockwise in x-right, y-up)."""
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])


def min_angles(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Each triangle's smallest interior angle, in degrees (0 for a degenerate one)."""
    p = vertices[triangles]  # (m, 3, 2)
    out = np.full(len(triangles), 180.0)
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        w = p[:, (k + 2) % 3] - p[:, k]
        norm = np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1)
        cos = np.where(norm > 0, (u * w).sum(1) / np.where(norm > 0, norm, 1), 1.0)
        out = np.minimum(out, np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return out


def _edges(triangles: np.ndarray) -> np.ndarray:
    e = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    e = np.sort(e, axis=1)
    return np.unique(e, axis=0)


def arap(rest: np.ndarray, triangles: np.ndarray, pinned: dict[int, np.ndarray],
         start: np.ndarray) -> np.ndarray:
    """Vertex positions that keep the mesh's one-rings as rigid as possible from `rest`,
    with the `pinned` vertices (index -> position) exactly where given; iterated from
    `start` (any reasonable first guess, such as the rest shape under a global affine)."""
    n = len(rest)
    edges = _edges(triangles)
    i, j = edges[:, 0], edges[:, 1]
    lap = np.zeros((n, n))
    np.add.at(lap, (i, j), -1.0)
    np.add.at(lap, (j, i), -1.0)
    lap[np.arange(n), np.arange(n)] = -lap.sum(1)
    fixed = np.array(sorted(pinned), int)
    free = np.setdiff1d(np.arange(n), fixed)
    p = np.array(start, float)
    p[fixed] = np.array([pinned[k] for k in fixed], float)
    if not len(free):
        return p
    solve = np.linalg.inv(lap[np.ix_(free, free)])
    couple = lap[np.ix_(free, fixed)] @ p[fixed]
    d_rest = rest[i] - rest[j]  # (e, 2)
    for _ in range(ARAP_ITERATIONS):
        d = p[i] - p[j]
        cov = np.zeros((n, 2, 2))  # sum over each vertex's edges of rest_e x current_e^T
        outer = d_rest[:, :, None] * d[:, None, :]
        np.add.at(cov, i, outer)
        np.add.at(cov, j, outer)
        u, _, vt = np.linalg.svd(cov)
        rot = np.transpose(vt, (0, 2, 1)) @ np.transpose(u, (0, 2, 1))
        flip = np.linalg.det(rot) < 0  # a reflection: turn the weaker axis back
        if flip.any():
            vt[flip, 1] *= -1
            rot[flip] = np.transpose(vt[flip], (0, 2, 1)) @ np.transpose(u[flip], (0, 2, 1))
        target = 0.5 * np.einsum("eab,eb->ea", rot[i] + rot[j], d_rest)
        b = np.zeros((n, 2))
        np.add.at(b, i, target)
        np.add.at(b, j, -target)
        p[free] = solve @ (b[free] - couple)
    return p


def _project(x0: np.ndarray, normals: np.ndarray, bounds: np.ndarray) -> np.ndarray | None:
    """The point nearest x0 with normals @ x >= bounds (a 2-D convex region), or None if
    the region is empty. The nearest point is x0, or on one line, or where two meet."""
    slack = 1e-9 * (1 + np.abs(bounds))

    def nearest_inside(cands):
        ok = np.all(cands @ normals.T >= bounds - slack, axis=1)
        if not ok.any():
            return None
        cands = cands[ok]
        return cands[np.argmin(((cands - x0) ** 2).sum(1))]
    if np.all(normals @ x0 >= bounds - slack):
        return x0
    norm2 = (normals ** 2).sum(1)
    on_line = x0 + ((bounds - normals @ x0) / norm2)[:, None] * normals
    best = nearest_inside(on_line)
    if best is not None:
        return best
    k, m = np.triu_indices(len(normals), 1)
    det = normals[k, 0] * normals[m, 1] - normals[k, 1] * normals[m, 0]
    ok = np.abs(det) > 1e-12 * norm2[k] * norm2[m]
    k, m, det = k[ok], m[ok], det[ok]
    corners = np.stack([(bounds[k] * normals[m, 1] - bounds[m] * normals[k, 1]) / det,
                        (normals[k, 0] * bounds[m] - normals[m, 0] * bounds[k]) / det], 1)
    return nearest_inside(corners)


@dataclass(frozen=True)
class Relaxed:
    vertices: np.ndarray
    moved: np.ndarray  # (n,) how far each vertex was moved


class Inconsistent(ValueError):
    """The pinned vertices leave no valid place: `vertices` names the culprits (indices)."""

    def __init__(self, message: str, vertices: tuple[int, ...]):
        super().__init__(message)
        self.vertices = vertices


def _half_planes(v: np.ndarray, corners: np.ndarray, sign: float, min_angle: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(normals, bounds): normals @ x >= bounds where a point x makes every triangle
    (x, a, b) oriented by `sign` with angles of at least `min_angle` degrees at a and b:
    x beyond the line through each corner, turned that far from the edge toward x's side.
    `corners` holds the (a, b) vertex indices of the triangles around x, in order."""
    a, b = v[corners[:, 0]], v[corners[:, 1]]
    turn = np.radians(min_angle)
    normals, bounds = [], []
    for corner, edge, side in ((a, b - a, sign), (b, a - b, -sign)):
        c, s = np.cos(side * turn), np.sin(side * turn)
        ray = np.stack([c * edge[:, 0] - s * edge[:, 1], s * edge[:, 0] + c * edge[:, 1]], 1)
        nrm = side * np.stack([-ray[:, 1], ray[:, 0]], 1)  # side * cross(ray, x - corner)
        normals.append(nrm)
        bounds.append((nrm * corner).sum(1))
    return np.concatenate(normals), np.concatenate(bounds)


def _corners(triangles: np.ndarray, group: tuple[int, ...]) -> np.ndarray:
    """The (a, b) vertices of each triangle (x, a, b) around a group, in orientation order."""
    out = []
    for tri in triangles:
        k = next((i for i, x in enumerate(tri) if x in group), None)
        if k is not None:
            out.append((tri[(k + 1) % 3], tri[(k + 2) % 3]))
    return np.array(out, int).reshape(-1, 2)


def _place(v: np.ndarray, corners: np.ndarray, group: tuple[int, ...], sign: float,
           min_angle: float, reach: float) -> np.ndarray | None:
    """Where the relaxation puts a group: the nearest point of its region at `min_angle`
    if that is within `reach`; else of its region at the largest angle (found by
    bisection) whose nearest point is within reach; else the nearest point that is merely
    positively oriented, however far; None if there is none."""
    def nearest(angle):
        return _project(v[group[0]], *_half_planes(v, corners, sign, angle))
    x = nearest(min_angle)
    if x is not None and np.linalg.norm(x - v[group[0]]) <= reach:
        return x
    lo, hi, best = 0.0, min_angle, None
    for _ in range(12):
        mid = (lo + hi) / 2
        y = nearest(mid)
        if y is not None and np.linalg.norm(y - v[group[0]]) <= reach:
            lo, best = mid, y
        else:
            hi = mid
    return best if best is not None else nearest(FLOOR_ANGLE)


def relax(vertices: np.ndarray, triangles: np.ndarray, groups: list[tuple[int, ...]],
          sign: float, reach: float, min_angle: float = MIN_ANGLE) -> Relaxed:
    """Move each group of free vertices (the members of a group share one position) to the
    nearest point where every triangle around it has orientation `sign` (+1 or -1, as
    `orientation` reports) and angles of at least `min_angle` degrees at its two other
    corners; where that point is more than `reach` away (a lid middle between lid
    landmarks that leave it a sliver), a smaller angle is kept instead (`_place`).
    Raises Inconsistent when not even a positive orientation is possible."""
    v = np.array(vertices, float)
    start = v.copy()
    in_group = {k for g in groups for k in g}
    around = {g: _corners(triangles, g) for g in groups}
    for _ in range(MAX_PASSES):
        moved = False
        for g in groups:
            x = _place(v, around[g], g, sign, min_angle, reach)
            if x is None:
                pins = sorted({int(k) for k in around[g].ravel() if k not in in_group})
                raise Inconsistent("no valid place for a vertex between given points that "
                                   "cross each other", tuple(pins))
            if not np.array_equal(x, v[g[0]]):
                v[list(g)] = x
                moved = True
        if not moved:
            break
    bad = np.flatnonzero(sign * orientation(v, triangles) <= 0)
    if len(bad):
        raise Inconsistent("given points cross each other",
                           tuple(int(k) for k in triangles[bad[0]] if k not in in_group))
    return Relaxed(v, np.linalg.norm(v - start, axis=1))
