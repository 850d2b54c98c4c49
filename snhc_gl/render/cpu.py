"""CPU reference renderers: the paper's forward affine mapping with NSAT hole filling, and an
inverse-mapping variant. Same interface, layers and frame layout as the GPU path
(render/gl.py), and numpy only: no OpenGL at all.

Both draw what the GPU draws, in the same order: the photo as background (its irises taken
out), the eye layer (sclera and irises, sampled back from their textures as the inverse
method does), the mouth interior quads (alpha-blended), the photo's own rows of teeth where
it shows them, the face triangles (all but those inside a layered eye's opening) and the
scene layer's around them, and a drawn character's mouth over them (sampled back from its
atlas). Nothing outside the scene layer's still
outer ring ever moves, so the background outside it is the photo itself.

* forward (the paper's method): every source pixel of a triangle is carried with its colour
  through that triangle's affine (Eq. 2-4) to the destination frame. Where a small triangle
  maps onto a larger one, destination pixels receive nothing: they stay null and the
  Neighbourhood Spatial Averaging Technique fills them (`nsat`). `splat` says how a carried
  pixel lands: "nearest" rounds it to one destination pixel, exactly as the paper does (on a
  detailed face this resamples like nearest-neighbour: moire, 0.4-7% null pixels, 28-36 dB
  against the GPU); "bilinear" (the default) shares it among the four pixels around where it
  lands, by overlap, and normalises, which keeps sub-pixel positions (35-49 dB).
* inverse: every destination pixel finds its triangle, goes back through the inverse affine
  and samples the source bilinearly, the way a modern CPU warper (or the GPU) works.
"""

from __future__ import annotations

import numpy as np

from ..face import affine
from ..face.model import Face
from ..face.scene import ring_of
from ..face.pictures import load_photo
from . import FrameGeometry, Placement, lip_curve
from ..face.eyes import without_irises
from .eyes import hidden, iris_atlas, layered_eyes
from .mouth import BANDS, TEXTURE_HEIGHT, interior_texture
from .texels import bilinear, mip_levels, trilinear

QUAD_TRIANGLES = ((0, 1, 2), (0, 2, 3))


def nsat(image: np.ndarray, null: np.ndarray, region: np.ndarray) -> int:
    """Neighbourhood Spatial Averaging (the paper's hole filling), in place.

    Each null pixel inside `region` takes the mean colour of the non-null pixels of its 5x5
    neighbourhood; then each one still null, of its 3x3 neighbourhood; the two passes repeat
    until no null pixel is left in the region (or none can be reached). Pixels that are not
    null are never changed. Returns the number of passes run."""
    passes = 0
    while True:
        progress = False
        for size in (5, 3):
            todo = null & region
            if not todo.any():
                return passes
            passes += 1
            ys, xs = np.nonzero(todo)
            r = size // 2
            y0, y1 = max(ys.min() - r, 0), min(ys.max() + r + 1, null.shape[0])
            x0, x1 = max(xs.min() - r, 0), min(xs.max() + r + 1, null.shape[1])
            valid = ~null[y0:y1, x0:x1]
            sums = _box_sum(image[y0:y1, x0:x1] * valid[..., None], r)
            counts = _box_sum(valid.astype(np.float64), r)
            fill = todo[y0:y1, x0:x1] & (counts > 0)
            if fill.any():
                progress = True
                patch = image[y0:y1, x0:x1]
                patch[fill] = sums[fill] / counts[fill][:, None]
                null[y0:y1, x0:x1][fill] = False
        if not progress:
            return passes


def _box_sum(a: np.ndarray, r: int) -> np.ndarray:
    """Sum over the (2r+1)^2 window around each pixel (zero outside), by integral image."""
    pad = np.pad(a, ((r + 1, r), (r + 1, r)) + ((0, 0),) * (a.ndim - 2))
    c = pad.cumsum(0).cumsum(1)
    k = 2 * r + 1
    return c[k:, k:] - c[:-k, k:] - c[k:, :-k] + c[:-k, :-k]


def _inside(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Which points (n, 2) lie inside the triangle (3, 2), edges included."""
    a, b, c = tri
    def side(p, q):
        return (q[0] - p[0]) * (points[:, 1] - p[1]) - (q[1] - p[1]) * (points[:, 0] - p[0])
    s1, s2, s3 = side(a, b), side(b, c), side(c, a)
    eps = 1e-9
    return ((s1 >= -eps) & (s2 >= -eps) & (s3 >= -eps)) | ((s1 <= eps) & (s2 <= eps) & (s3 <= eps))


def rasterise(triangles: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Index of the triangle whose inside holds each pixel centre; -1 where none does.
    Later triangles win on shared edges."""
    h, w = shape
    ids = np.full((h, w), -1, np.int32)
    for t, tri in enumerate(triangles):
        x0, y0 = np.floor(tri.min(axis=0) - 0.5).astype(int)
        x1, y1 = np.ceil(tri.max(axis=0) + 0.5).astype(int)
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
        if x0 >= x1 or y0 >= y1:
            continue
        gy, gx = np.mgrid[y0:y1, x0:x1]
        pts = np.stack([gx.ravel() + 0.5, gy.ravel() + 0.5], axis=1)
        hit = _inside(pts, tri).reshape(gy.shape)
        ids[y0:y1, x0:x1][hit] = t
    return ids


class CpuRenderer:
    """`method` is "forward" (the paper's forward mapping + NSAT) or "inverse"; `splat` is
    "bilinear" or "nearest" (forward only)."""

    def __init__(self, face: Face, out_size: tuple[int, int], method: str = "forward",
                 photo: np.ndarray | None = None, splat: str = "bilinear"):
        if method not in ("forward", "inverse") or splat not in ("bilinear", "nearest"):
            raise ValueError(f"unknown CPU method {method!r} / splat {splat!r}")
        self.face, self.method, self.splat = face, method, splat
        self.placement = p = Placement.fit(face.size, out_size)
        w, h = out_size
        if photo is None:
            photo = np.asarray(load_photo(face.photo))
        self._photo = without_irises(face, photo).astype(np.float64)
        self._atlas = iris_atlas(face)[0].astype(np.float64)
        self._eye_loops = [list(e.loop) for _, e in layered_eyes(face)]
        self._mips = _float_mips(interior_texture(face))
        self._row_source = None  # the photo's pixels inside its rows, found at first use
        self._sprites = None if face.mouths is None else \
            _float_mips(face.mouths.atlas)
        # The background: the photo placed in the frame, black around it (letterbox).
        gy, gx = np.mgrid[0:h, 0:w]
        sx = (gx.ravel() + 0.5 - p.offset[0]) / p.scale
        sy = (gy.ravel() + 0.5 - p.offset[1]) / p.scale
        inside = (sx >= 0) & (sx < face.size[0]) & (sy >= 0) & (sy < face.size[1])
        bg = np.zeros((h * w, 3))
        bg[inside] = bilinear(self._photo, sx[inside], sy[inside])
        self._background = bg.reshape(h, w, 3)
        # The face's triangles and the scene layer's, drawn as one mesh from the photo; the
        # lips' curve points (lip_curve.py) after the scene's vertices.
        base = len(face.neutral) + len(face.scene.vertices)
        self._triangles = np.concatenate([lip_curve.refine(face, face.triangles[~hidden(face)],
                                                           base), face.scene.triangles])
        self._src_triangles = np.concatenate([face.texture, face.scene.vertices,
                                              lip_curve.extras(face, face.texture)])[
            self._triangles]  # photo pixels drawn from
        # The region the meshes and the mouth layer cover: inside the face's outer ring (its
        # mouth opening included) and the scene layer's triangles.
        ring = p.apply(ring_of(face))
        at_rest = p.apply(np.concatenate([face.neutral, face.scene.vertices]))
        self._region = affine.polygon_mask(ring, (h, w)) | \
            (rasterise(at_rest[face.scene.triangles], (h, w)) >= 0)
        self._loop = list(lip_curve.layout(face).loop)
        if method == "forward":
            self._prepare_forward()
        self._out = np.empty((h, w, 4), np.uint8)
        self._out[..., 3] = 255
        self.last_null_fraction = 0.0  # share of the ring's pixels null before NSAT
        self.last_null_mask = np.zeros((h, w), bool)  # which ones
        self.last_null_left = 0  # null pixels NSAT could not fill (always 0 in practice)

    # ---- set-up ---------------------------------------------------------------------------
    def _prepare_forward(self) -> None:
        """Source pixels of every face triangle (photo pixel centres and colours), and the
        texels of every mip level of the mouth texture."""
        ids = rasterise(self._src_triangles, (self.face.size[1], self.face.size[0]))
        ys, xs = np.nonzero(ids >= 0)
        self._src_xy = np.stack([xs + 0.5, ys + 0.5], axis=1)
        self._src_tri = ids[ys, xs]
        self._src_rgb = self._photo[ys, xs]

    # ---- per frame ------------------------------------------------------------------------
    def submit(self, geometry: FrameGeometry) -> None:
        self._submitted = geometry  # drawn when collected: this renderer draws in turn

    def collect(self) -> np.ndarray:
        return self.render_frame(self._submitted)

    def render_frame(self, geometry: FrameGeometry) -> np.ndarray:
        frame = self._background.copy()
        dst = self.placement.apply(np.concatenate([geometry.vertices, geometry.scene,
                                                   geometry.lips]))[self._triangles]
        quads = self.placement.apply(geometry.mouth.positions)
        if self.method == "forward":
            # A pixel is null unless a face pixel landed on it, or it lies in the mouth
            # opening and the mouth layer reached it: the mouth layer drawn under the lips
            # must not plug holes in the lip triangles.
            mouth_hit = np.zeros(self._region.shape, bool)
            face_hit = np.zeros(self._region.shape, bool)
            eye_hit = self._eyes(frame, geometry)
            self._forward_mouth(frame, mouth_hit, quads, geometry.mouth)
            self._forward_rows(frame, mouth_hit, geometry)
            self._forward_face(frame, face_hit, dst)
            loop = self.placement.apply(np.concatenate([geometry.vertices,
                                                        geometry.lips])[self._loop])
            opening = affine.polygon_mask(loop, self._region.shape)  # none while lips meet
            for eye in self._eye_loops:
                opening |= affine.polygon_mask(
                    self.placement.apply(geometry.vertices[eye]), self._region.shape) & eye_hit
            null = self._region & ~face_hit & ~(opening & (mouth_hit | eye_hit))
            self.last_null_fraction = float(null.sum()) / max(int(self._region.sum()), 1)
            self.last_null_mask = null.copy()
            nsat(frame, null, self._region)
            self.last_null_left = int((null & self._region).sum())
        else:
            self._inverse(frame, dst, quads, geometry)
        if geometry.sprite is not None:
            self._sprite(frame, geometry.sprite)
        np.clip(np.rint(frame), 0, 255, out=frame)
        self._out[..., :3] = frame
        return self._out

    def _scatter(self, frame, hit, xy, rgb, alpha=None) -> None:
        """The paper's mapping: each carried pixel lands on the one pixel it falls in."""
        h, w = hit.shape
        ix, iy = np.floor(xy[:, 0]).astype(int), np.floor(xy[:, 1]).astype(int)
        ok = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        ix, iy, rgb = ix[ok], iy[ok], rgb[ok]
        if alpha is None:
            frame[iy, ix] = rgb
            hit[iy, ix] = True
            return
        a = alpha[ok][:, None]
        frame[iy, ix] = rgb * a + frame[iy, ix] * (1 - a)
        hit[iy[a[:, 0] > 0.5], ix[a[:, 0] > 0.5]] = True

    def _forward_face(self, frame, hit, dst) -> None:
        T, _ = affine.local_transforms(self._src_triangles, dst)
        moved = np.einsum("ni,nij->nj", affine.homogeneous(self._src_xy), T[self._src_tri])
        if self.splat == "nearest":
            self._scatter(frame, hit, moved, self._src_rgb)
        else:
            self._splat(frame, hit, moved, self._src_rgb)

    def _splat(self, frame, hit, xy, rgb, opacity: float = 1.0) -> None:
        """Carry each source pixel to the four destination pixels around where it lands,
        weighted by overlap (bilinear), and normalise: sub-pixel positions are kept instead
        of rounded away (laid over what is there at `opacity`). Pixels no source pixel
        reaches stay null."""
        h, w = hit.shape
        fx, fy = xy[:, 0] - 0.5, xy[:, 1] - 0.5
        x0, y0 = np.floor(fx).astype(int), np.floor(fy).astype(int)
        ax, ay = fx - x0, fy - y0
        weight = np.zeros(h * w)
        acc = np.zeros((h * w, 3))
        for dx, dy, wt in ((0, 0, (1 - ax) * (1 - ay)), (1, 0, ax * (1 - ay)),
                           (0, 1, (1 - ax) * ay), (1, 1, ax * ay)):
            cx, cy = x0 + dx, y0 + dy
            ok = (cx >= 0) & (cx < w) & (cy >= 0) & (cy < h) & (wt > 1e-9)
            idx = cy[ok] * w + cx[ok]
            weight += np.bincount(idx, wt[ok], h * w)
            for c in range(3):
                acc[:, c] += np.bincount(idx, wt[ok] * rgb[ok, c], h * w)
        flat = frame.reshape(-1, 3)
        reached = weight > 1e-6
        flat[reached] = opacity * (acc[reached] / weight[reached][:, None]) \
            + (1 - opacity) * flat[reached]
        hit.reshape(-1)[reached] = True

    def _mip_for(self, quad: np.ndarray, band: tuple[int, int]) -> int:
        tex_w, tex_h = 256, band[1] - band[0]
        dst_w = np.linalg.norm(quad[1] - quad[0])
        dst_h = np.linalg.norm(quad[3] - quad[0])
        rho = max(tex_w / max(dst_w, 1e-6), tex_h / max(dst_h, 1e-6))
        return int(np.clip(np.floor(np.log2(max(rho, 1.0))), 0, len(self._mips) - 1))

    def _band_quad(self, level: int, band: tuple[int, int]) -> np.ndarray:
        """The band's corners in texel coordinates of mip `level` (same order as the quad)."""
        th, tw = self._mips[level].shape[:2]
        v0, v1 = band[0] / TEXTURE_HEIGHT * th, band[1] / TEXTURE_HEIGHT * th
        return np.array([[0, v0], [tw, v0], [tw, v1], [0, v1]], float)

    def _band_texels(self, level: int, band: tuple[int, int]):
        tex = self._mips[level]
        k = 2 ** level
        top, bottom = band[0] // k, max(band[1] // k, band[0] // k + 1)
        ys, xs = np.mgrid[top:bottom, 0:tex.shape[1]]
        xy = np.stack([xs.ravel() + 0.5, ys.ravel() + 0.5], axis=1)
        return xy, tex[ys.ravel(), xs.ravel()]

    def _forward_mouth(self, frame, hit, quads, mouth) -> None:
        for quad, band, opacity in zip(quads, (BANDS[b] for b in mouth.bands), mouth.opacity):
            level = self._mip_for(quad, band)
            xy, rgba = self._band_texels(level, band)
            src_quad = self._band_quad(level, band)
            for tri in QUAD_TRIANGLES:
                s, d = src_quad[list(tri)], quad[list(tri)]
                T, ok = affine.local_transforms(s[None], d[None])
                if not ok[0]:
                    continue
                inside = _inside(xy, s)
                moved = affine.apply(T[0], xy[inside])
                self._scatter(frame, hit, moved, rgba[inside, :3],
                              rgba[inside, 3] / 255 * opacity)

    def _forward_rows(self, frame, hit, geometry: FrameGeometry) -> None:
        """The photo's own teeth: its pixels inside each row triangle, carried to where the
        row is in this frame."""
        texels = geometry.mouth.row_texels
        if not len(texels):
            return
        if self._row_source is None:
            ids = rasterise(texels, (self.face.size[1], self.face.size[0]))
            ys, xs = np.nonzero(ids >= 0)
            self._row_source = (np.stack([xs + 0.5, ys + 0.5], axis=1), ids[ys, xs],
                                self._photo[ys, xs])
        xy, tri, rgb = self._row_source
        T, _ = affine.local_transforms(texels, self.placement.apply(geometry.mouth.rows))
        moved = np.einsum("ni,nij->nj", affine.homogeneous(xy), T[tri])
        self._splat(frame, hit, moved, rgb, geometry.mouth.lit)

    def _sample_back(self, frame, triangles, texels, texture, blend: bool,
                     sample=bilinear) -> np.ndarray:
        """Each pixel inside one of `triangles` (output pixels) sampled back through its
        affine from `texels` in `texture` by `sample` (alpha-blended if `blend`); which
        pixels were."""
        h, w = frame.shape[:2]
        ids = rasterise(triangles, (h, w))
        ys, xs = np.nonzero(ids >= 0)
        if len(ys):
            back, _ = affine.local_transforms(triangles, texels)
            uv = np.einsum("ni,nij->nj", affine.homogeneous(np.stack([xs + 0.5, ys + 0.5], 1)),
                           back[ids[ys, xs]])
            rgba = sample(texture, uv[:, 0], uv[:, 1])
            if blend:
                a = rgba[:, 3:] / 255
                frame[ys, xs] = rgba[:, :3] * a + frame[ys, xs] * (1 - a)
            else:
                frame[ys, xs] = rgba[:, :3]
        return ids >= 0

    def _eyes(self, frame, geometry: FrameGeometry) -> np.ndarray:
        """The eye layer: the sclera fans, then the irises; where the sclera was drawn."""
        eyes = geometry.eyes
        if not len(eyes.plates):
            return np.zeros(frame.shape[:2], bool)
        hit = self._sample_back(frame, self.placement.apply(eyes.plates), eyes.plate_texels,
                                self._photo, False)
        split = np.array(QUAD_TRIANGLES)
        self._sample_back(frame, self.placement.apply(eyes.irises[:, split].reshape(-1, 3, 2)),
                          eyes.iris_texels[:, split].reshape(-1, 3, 2), self._atlas, True)
        return hit

    def _inverse(self, frame, dst, quads, geometry: FrameGeometry) -> None:
        h, w = frame.shape[:2]
        self._eyes(frame, geometry)
        ids = rasterise(dst, (h, w))
        # The mouth layer where the face leaves a hole, then the face triangles.
        hole = self._region & (ids < 0)
        mouth = geometry.mouth
        for quad, band, opacity in zip(quads, (BANDS[b] for b in mouth.bands), mouth.opacity):
            if not hole.any():
                break
            level = self._mip_for(quad, band)
            tex = self._mips[level]
            src_quad = self._band_quad(level, band)
            qids = rasterise(quad[np.array(QUAD_TRIANGLES)], (h, w))
            for t, tri in enumerate(QUAD_TRIANGLES):
                pick = hole & (qids == t)
                if not pick.any():
                    continue
                T, ok = affine.local_transforms(quad[list(tri)][None], src_quad[list(tri)][None])
                ys, xs = np.nonzero(pick)
                uv = affine.apply(T[0], np.stack([xs + 0.5, ys + 0.5], axis=1))
                rgba = bilinear(tex, uv[:, 0], uv[:, 1])
                a = rgba[:, 3:] / 255 * opacity
                frame[ys, xs] = rgba[:, :3] * a + frame[ys, xs] * (1 - a)
        rows = self.placement.apply(geometry.mouth.rows)
        if len(rows) and hole.any():  # the photo's own teeth
            rids = rasterise(rows, (h, w))
            ys, xs = np.nonzero(hole & (rids >= 0))
            back, _ = affine.local_transforms(rows, geometry.mouth.row_texels)
            src = np.einsum("ni,nij->nj", affine.homogeneous(np.stack([xs + 0.5, ys + 0.5], 1)),
                            back[rids[ys, xs]])
            lit = geometry.mouth.lit
            frame[ys, xs] = lit * bilinear(self._photo, src[:, 0], src[:, 1]) \
                + (1 - lit) * frame[ys, xs]
        ys, xs = np.nonzero(ids >= 0)
        back, _ = affine.local_transforms(dst, self._src_triangles)  # Eq. 4, frame -> photo
        src = np.einsum("ni,nij->nj", affine.homogeneous(np.stack([xs + 0.5, ys + 0.5], 1)),
                        back[ids[ys, xs]])
        frame[ys, xs] = bilinear(self._photo, src[:, 0], src[:, 1])

    def _sprite(self, frame, sprite) -> None:
        """A drawn character's mouth over the face, sampled back from its atlas between
        the two mip levels nearest its size on screen (trilinear, as the GPU samples it)."""
        positions = self.placement.apply(sprite.positions)
        top = len(positions) // 2 - 1  # the strip's top row runs from vertex 0 to this one
        rho = (sprite.texels[top, 0] - sprite.texels[0, 0]) / \
            max(float(np.linalg.norm(positions[top] - positions[0])), 1e-6)
        lod = float(np.clip(np.log2(max(rho, 1.0)), 0, len(self._sprites) - 1))
        self._sample_back(frame, positions[sprite.triangles], sprite.texels[sprite.triangles],
                          (self._sprites, lod), True, trilinear)

    def close(self) -> None:
        pass


def _float_mips(picture: np.ndarray) -> list[np.ndarray]:
    """The GPU's mipmap pyramid of a picture (texels.mip_levels), as floats to sample."""
    return [level.astype(np.float64) for level in mip_levels(picture)]
