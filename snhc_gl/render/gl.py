"""GPU renderer: moderngl on a standalone EGL context (Mesa llvmpipe where there is no GPU).

Per frame: the 85 vertices are written into a VBO, then the draws into an offscreen
framebuffer: the photo as a full background quad (once), the eye layer (sclera and irises)
and the mouth interior quads (alpha-blended teeth and tongue), and the face triangles (all
but those inside a layered eye's opening) with the scene layer's, textured from the photo
(its irises taken out: they are the eye layer's); a drawn character's mouth over them
(alpha-blended, from its atlas, mipmapped). The framebuffer is
read back into one preallocated RGBA array (llvmpipe reads four channels about 30%
faster than three).
"""

from __future__ import annotations

import ctypes
import functools
from collections.abc import Callable

import moderngl
import numpy as np

from ..core.errors import SnhcError
from ..core.paths import shader_source
from ..face.model import Face
from ..face.pictures import load_photo
from . import FrameGeometry, Placement, lip_curve
from ..face.eyes import without_irises
from ..face.matte import cutout, lit_like
from .eyes import eye_layer, hidden, iris_atlas
from .mouth import ROW_TRIANGLES, interior_texture
from .sprites import COLUMNS, TRIANGLES
from .texels import mip_levels

_QUAD_INDEX = np.array([0, 1, 2, 0, 2, 3], np.int32)
# The mouth opening's edge, anti-aliased: a pixel centred on the edge is half lip, one half a
# pixel inside it none, so a strip of lip colour along the edge fades from FEATHER_ALPHA to 0
# over FEATHER output pixels into the opening (nearer a 16-sample average than a hard edge:
# 2-3 dB on the edge pixels of two faces, three visemes).
FEATHER, FEATHER_ALPHA = 0.5, 0.5


@functools.cache
def _egl() -> ctypes.CDLL | None:
    """libEGL, through which the headless context was made (None where it is not)."""
    try:
        return ctypes.CDLL("libEGL.so.1")
    except OSError:
        return None


def release_current_egl() -> None:
    """Leave no EGL context current on this thread. With libglvnd a thread has one current
    GL context across EGL and GLX, so a window's GLX context (the preview) cannot become
    current while a headless EGL one still is."""
    egl = _egl()
    if egl is None:
        return
    egl.eglGetCurrentDisplay.restype = ctypes.c_void_p
    dpy = egl.eglGetCurrentDisplay()
    if dpy:
        egl.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
        egl.eglMakeCurrent(dpy, None, None, None)


@functools.cache
def _gl(name: str, *argtypes) -> Callable | None:
    """A GL function moderngl does not offer, through EGL (None where EGL lacks it)."""
    egl, address = _egl(), None
    try:
        egl.eglGetProcAddress.restype = ctypes.c_void_p
        address = egl.eglGetProcAddress(name.encode())
    except AttributeError:  # no libEGL, or one without it
        pass
    return ctypes.CFUNCTYPE(None, *argtypes)(address) if address else None


def _flush() -> None:
    """Hand the draws so far to the rasteriser now, not at the next read (glFlush)."""
    if flush := _gl("glFlush"):
        flush()


# glTexImage2D(target, level, internal format, width, height, border, format, type, pixels)
_TEX_IMAGE = ("glTexImage2D", ctypes.c_uint, *[ctypes.c_int] * 5, ctypes.c_uint, ctypes.c_uint,
              ctypes.c_void_p)
_PIXEL_STORE = ("glPixelStorei", ctypes.c_uint, ctypes.c_int)
GL_TEXTURE_2D, GL_UNSIGNED_BYTE, GL_UNPACK_ALIGNMENT = 0x0DE1, 0x1401, 0x0CF5
_FORMATS = {3: (0x8051, 0x1907), 4: (0x8058, 0x1908)}  # channels: (GL_RGB8, GL_RGB), RGBA's


def create_context() -> moderngl.Context:
    try:
        return moderngl.create_standalone_context(require=330, backend="egl")
    except Exception as exc:  # glcontext raises plain Exceptions
        raise SnhcError(f"cannot create a headless OpenGL context through EGL ({exc}); "
                        "install Mesa's EGL (libegl1, libgl1-mesa-dri) or use the "
                        "cpu renderer") from None


class GlRenderer:
    """Renders offscreen into `texture` (RGBA, image row 0 at the bottom) and reads it back.
    `ctx`: an existing moderngl context (a preview window's); default, a headless EGL one."""

    def __init__(self, face: Face, out_size: tuple[int, int], photo: np.ndarray | None = None,
                 ctx: moderngl.Context | None = None, scene: np.ndarray | None = None,
                 placement: Placement | None = None, antialias: bool = True,
                 layers: bool = True, matte: np.ndarray | None = None,
                 light_match: bool = True):
        """`scene` (RGB or RGBA, out_size) composes the head into a still scene at
        `placement`: with `matte` (the person's alpha in the photo, face/matte.py) the
        person cut out (drawn whole into a layer of its own, moved as the opaque render
        moves it, then laid over the scene), else the face mesh alone fading out toward its
        outer ring (`light_match`: the person's colour balance nudged toward the scene's);
        `antialias` False
        leaves the mouth's opening hard-edged, `layers` False draws neither the scene layer
        nor the eye layer (the face mesh alone, eyes and all; for comparison)."""
        self.antialias = antialias
        self.face = face
        self.placement = placement or Placement.fit(face.size, out_size)
        self._person = scene is not None and matte is not None
        self._scene = scene is not None and not self._person
        self._own_context = ctx is None
        self.ctx = ctx = create_context() if ctx is None else ctx
        w, h = out_size
        self.texture = ctx.texture((w, h), 4)
        self._fbo = ctx.framebuffer(color_attachments=[self.texture])
        self._target = self._fbo  # what the head is drawn into (the person's layer, below)
        self._pixels = np.empty((h, w, 4), np.uint8)
        self._background_drawn = False
        self._prog = ctx.program(vertex_shader=shader_source("textured.vert"),
                                 fragment_shader=shader_source("textured.frag"))
        p = self.placement
        self._photo_place = (p.scale, p.scale, *p.offset)
        self._prog["u_place"].value = self._photo_place
        self._prog["u_out_size"].value = (float(w), float(h))
        self._prog["u_tex"].value = 0

        if photo is None:
            photo = np.asarray(load_photo(face.photo))
        self._layers = layers
        photo = without_irises(face, photo) if layers else photo
        if self._person:  # the person cut out, lit like the scene unless asked not to
            cut = cutout(photo, matte)
            photo = lit_like(cut, scene) if light_match else cut
        # drawn smaller than itself, a photo is sampled from its mipmaps: a detailed one
        # drawn at a quarter of its size shimmered as the head swayed (31 dB from a render
        # at its own size scaled down; 40 dB from mipmaps, tests/test_say.py)
        self._photo = self._mipmapped(photo) if p.scale < 1 else self._texture(photo)
        atlas, _ = iris_atlas(face)
        self._irises = self._texture(atlas)
        self._atlas_size = (atlas.shape[1], atlas.shape[0])
        eyes = eye_layer(face, face.neutral, np.zeros(69))
        self._n_plate, self._n_iris = len(eyes.plates), len(eyes.irises)
        self._eyes_vbo = ctx.buffer(reserve=max(1, 3 * self._n_plate + 6 * self._n_iris) * 20,
                                    dynamic=True)
        self._eyes_vao = ctx.vertex_array(
            self._prog, [(self._eyes_vbo, "2f 2f 1f", "in_pos", "in_uv", "in_alpha")])
        self._mouth = self._mipmapped(interior_texture(face))  # teeth a few pixels tall

        pw, ph = face.size
        if self._scene:  # the background is the scene, in output pixels
            self._background = self._texture(scene)
            self._bg_place = (1.0, 1.0, 0.0, 0.0)
            self._bg = self._quad(w, h)
        else:
            self._background = self._photo
            self._bg_place = self._photo_place
            self._bg = self._quad(pw, ph)
        if self._person:  # the person drawn into a layer of their own, then over the scene
            self._layer = ctx.texture((w, h), 4)
            self._target = ctx.framebuffer(color_attachments=[self._layer])
            self._scene_tex = self._texture(scene)
            self._whole = self._quad(w, h)
            # Only what the scene layer's still outer ring encloses ever changes: after the
            # first frame the composite is redrawn there alone (scissored), the rest kept.
            moving = self.placement.apply(np.concatenate([face.neutral, face.scene.vertices]))
            (x0, y0), (x1, y1) = np.floor(moving.min(0)) - 2, np.ceil(moving.max(0)) + 2
            x0, y0, x1, y1 = (int(np.clip(v, 0, m)) for v, m in ((x0, w), (y0, h), (x1, w),
                                                                  (y1, h)))
            self._moving = (x0, y0, max(x1 - x0, 1), max(y1 - y0, 1))
            self._composed = False
        self._mouth_vbo = ctx.buffer(reserve=16 * 5 * 4, dynamic=True)
        self._rows_vbo = ctx.buffer(reserve=ROW_TRIANGLES * 3 * 5 * 4, dynamic=True)
        self._rows_vao = ctx.vertex_array(
            self._prog, [(self._rows_vbo, "2f 2f 1f", "in_pos", "in_uv", "in_alpha")])
        quads = np.concatenate([_QUAD_INDEX + 4 * q for q in range(4)]).astype(np.int32)
        self._mouth_vao = ctx.vertex_array(
            self._prog, [(self._mouth_vbo, "2f 2f 1f", "in_pos", "in_uv", "in_alpha")],
            index_buffer=ctx.buffer(quads.tobytes()))
        # The face's VBO holds its 85 vertices, then the feather strip's (_feather): the
        # opening's loop again (alpha FEATHER_ALPHA) and its inward copy (alpha 0), drawn
        # from the lips' edge in the photo, then the scene layer's (drawn with the face,
        # from where the photo shows them; not in a composed scene, where the head is
        # matted), then the lips' curve points (lip_curve.py), which the lip triangles on
        # the opening fan out to; one write a frame serves both draws.
        lay = lip_curve.layout(face)
        self._loop, self._across = list(lay.loop), list(lay.across)
        nv, n = len(face.neutral), len(lay.loop)
        layer = face.scene
        curve = lip_curve.extras(face, face.texture)
        edge = np.concatenate([face.texture, curve])[self._loop]
        uv = (np.concatenate([face.texture, edge, edge, layer.vertices, curve])
              / [pw, ph]).astype("f4")
        alpha = np.array([0.0 if (self._scene and name.startswith("ring.")) else 1.0
                          for name in face.names] + [FEATHER_ALPHA] * n + [0.0] * n
                         + [1.0] * (len(layer.vertices) + len(curve)), "f4")
        shown = lip_curve.refine(face, face.triangles[~hidden(face)] if layers
                                 else face.triangles, nv + 2 * n + len(layer.vertices))
        drawn = shown if self._scene or not layers else np.concatenate(
            [shown, np.where(layer.triangles >= nv, layer.triangles + 2 * n, layer.triangles)])
        self._face_vbo = ctx.buffer(reserve=len(uv) * 2 * 4, dynamic=True)
        attributes = [(self._face_vbo, "2f", "in_pos"), (ctx.buffer(uv.tobytes()), "2f", "in_uv"),
                      (ctx.buffer(alpha.tobytes()), "1f", "in_alpha")]
        self._face_vao = ctx.vertex_array(
            self._prog, attributes, index_buffer=ctx.buffer(drawn.astype(np.int32).tobytes()))
        a, b = nv + np.arange(n), nv + np.roll(np.arange(n), -1)
        strip = np.stack([a, b, n + b, a, n + b, n + a], 1).astype(np.int32)
        self._feather_vao = ctx.vertex_array(self._prog, attributes,
                                             index_buffer=ctx.buffer(strip.tobytes()))
        if face.mouths is not None:  # a drawn character's mouths: one quad from their atlas
            self._sprites = self._mipmapped(face.mouths.atlas)
            self._sprite_vbo = ctx.buffer(reserve=2 * COLUMNS * 5 * 4, dynamic=True)
            self._sprite_vao = ctx.vertex_array(
                self._prog, [(self._sprite_vbo, "2f 2f 1f", "in_pos", "in_uv", "in_alpha")],
                index_buffer=ctx.buffer(TRIANGLES.tobytes()))

    def backdrop(self, rgb: np.ndarray) -> None:
        """The scene is now this picture (a video's next frame): the whole composite is
        drawn again."""
        target = self._scene_tex if self._person else self._background
        w, h = target.size
        with self.ctx:
            target.write(np.ascontiguousarray(rgb[:h, :w]).tobytes())
        self._composed = False

    def _quad(self, w: float, h: float) -> moderngl.VertexArray:
        """A w x h rectangle from (0, 0), textured whole."""
        corners = np.array([[0, 0], [w, 0], [w, h], [0, h]], "f4")
        data = np.hstack([corners, corners / [w, h], np.ones((4, 1))]).astype("f4")
        return self.ctx.vertex_array(self._prog, [(self.ctx.buffer(data.tobytes()), "2f 2f 1f",
                                                   "in_pos", "in_uv", "in_alpha")],
                                     index_buffer=self.ctx.buffer(_QUAD_INDEX.tobytes()))

    def _texture(self, rgb: np.ndarray) -> moderngl.Texture:
        h, w, c = rgb.shape
        tex = self.ctx.texture((w, h), c, np.ascontiguousarray(rgb).tobytes())
        tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        tex.repeat_x = tex.repeat_y = False
        return tex

    def _mipmapped(self, picture: np.ndarray) -> moderngl.Texture:
        """A texture (RGB or RGBA) sampled trilinearly from its mipmaps, made here
        (texels.mip_levels, each level given by glTexImage2D: where every side is a power
        of two the texels of llvmpipe's glGenerateMipmap, without the 80 ms its shaders take
        to compile in each process); GL's own where EGL lacks glTexImage2D."""
        tex, image, store = self._texture(picture), _gl(*_TEX_IMAGE), _gl(*_PIXEL_STORE)
        if image is None or store is None:
            tex.build_mipmaps()
        else:
            inner, layout = _FORMATS[picture.shape[2]]
            tex.use(0)  # (made while the renderer's context is current, as all of it is)
            store(GL_UNPACK_ALIGNMENT, 1)  # RGB rows of any width
            for i, level in enumerate(mip_levels(picture)[1:], 1):
                image(GL_TEXTURE_2D, i, inner, level.shape[1], level.shape[0], 0, layout,
                      GL_UNSIGNED_BYTE, level.ctypes.data)
        tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        return tex

    def render_frame(self, geometry: FrameGeometry) -> np.ndarray:
        self.submit(geometry)
        return self.collect()

    # Its own context made current for each step (and the one before restored): a headless
    # context is current on its thread from its creation, so a renderer made after this one
    # would otherwise receive this one's draws.
    def submit(self, geometry: FrameGeometry) -> None:
        """Start drawing a frame: llvmpipe rasterises it in threads of its own meanwhile."""
        with self.ctx:
            self.draw(geometry)
            _flush()

    def collect(self) -> np.ndarray:
        """The frame submit() started, read back (waiting for it to be drawn)."""
        with self.ctx:
            self._fbo.read_into(self._pixels, components=4, alignment=1)
        return self._pixels

    def draw(self, geometry: FrameGeometry) -> None:
        """Render a frame into `texture` without reading it back (for a window)."""
        self._target.use()
        if not self._background_drawn or self._scene:
            # Outside the scene layer's still outer ring nothing ever moves, and inside it
            # the face's, the scene's and the mouth's triangles cover every pixel each frame:
            # the background is drawn once and kept (in the person's layer: the photo cut
            # out). A head matted by its ring blends into the scene: that is drawn each time.
            self._target.clear(0.0, 0.0, 0.0, 0.0)
            self._prog["u_place"].value = self._bg_place
            self._background.use(0)
            self._bg.render()
            self._background_drawn = True
        self._face_layers(geometry)
        if self._person:  # the scene, then the person's layer over it
            self._fbo.use()
            self._fbo.scissor = self._moving if self._composed else None
            self._prog["u_place"].value = (1.0, 1.0, 0.0, 0.0)
            self._scene_tex.use(0)
            self._whole.render()
            self.ctx.enable(moderngl.BLEND)
            self.ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,
                                   moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
            self._layer.use(0)
            self._whole.render()
            self.ctx.disable(moderngl.BLEND)
            self._fbo.scissor = None
            self._composed = True

    def _face_layers(self, geometry: FrameGeometry) -> None:
        """The mouth interior (quads, then the photo's rows, then the feather along the
        opening's edge), then the face triangles."""
        ctx = self.ctx
        self._prog["u_place"].value = self._photo_place
        points, opening = self._with_feather(geometry.vertices, geometry.lips, geometry.scene)
        mq = geometry.mouth
        alpha = np.ones(mq.positions.shape[:2] + (1,)) * mq.opacity[:, None, None]
        self._mouth_vbo.write(np.concatenate([mq.positions, mq.uvs, alpha], axis=2)
                              .astype("f4").tobytes())
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,
                          moderngl.ONE, moderngl.ONE)  # colour over, alpha stays 1
        self._eye_layer(geometry.eyes)
        self._mouth.use(0)
        self._mouth_vao.render(vertices=6 * len(mq.positions))
        if len(mq.rows):  # the photo's own teeth, over the cavity
            uv = mq.row_texels / self.face.size
            self._rows_vbo.orphan()  # no wait on the last frame's draw from it
            lit = np.full(mq.rows.shape[:2] + (1,), mq.lit)  # in the mouth's shadow or not
            self._rows_vbo.write(np.concatenate([mq.rows, uv, lit], axis=2).astype("f4").tobytes())
            self._photo.use(0)
            self._rows_vao.render(vertices=3 * len(mq.rows))
        self._photo.use(0)
        self._face_vbo.write(points.astype("f4").tobytes())
        if self.antialias and opening:  # beneath the face, which covers all but the opening
            self._feather_vao.render()
        if not self._scene:
            ctx.disable(moderngl.BLEND)
        self._face_vao.render()
        if geometry.sprite is not None:
            ctx.enable(moderngl.BLEND)
            sp = geometry.sprite
            atlas = self.face.mouths.atlas.shape[1::-1]
            self._sprite_vbo.orphan()
            self._sprite_vbo.write(np.concatenate([sp.positions, sp.texels / atlas,
                                                   np.ones((len(sp.texels), 1))],
                                                  axis=1).astype("f4").tobytes())
            self._sprites.use(0)
            self._sprite_vao.render()
        ctx.disable(moderngl.BLEND)

    def _eye_layer(self, eyes) -> None:
        """The sclera fans from the photo, then the irises from their atlas (blended)."""
        if not self._n_plate or not self._layers:
            return
        pw, ph = self.face.size
        plate = np.concatenate([eyes.plates.reshape(-1, 2), eyes.plate_texels.reshape(-1, 2)
                                / [pw, ph], np.ones((3 * self._n_plate, 1))], 1)
        split = _QUAD_INDEX
        iris = np.concatenate([eyes.irises[:, split].reshape(-1, 2),
                               eyes.iris_texels[:, split].reshape(-1, 2) / self._atlas_size,
                               np.ones((6 * self._n_iris, 1))], 1)
        self._eyes_vbo.orphan()
        self._eyes_vbo.write(np.concatenate([plate, iris]).astype("f4").tobytes())
        self._photo.use(0)
        self._eyes_vao.render(vertices=3 * self._n_plate)
        self._irises.use(0)
        self._eyes_vao.render(vertices=6 * self._n_iris, first=3 * self._n_plate)

    def _with_feather(self, vertices: np.ndarray, lips: np.ndarray,
                      scene: np.ndarray) -> tuple[np.ndarray, bool]:
        """The face's vertices, the feather strip's (see __init__): the opening's loop and
        its copy moved FEATHER output pixels into the opening (at most half its height
        there; not at all at the corners), the scene's and the lips' curve points; and
        whether the opening is open at all."""
        loop = np.concatenate([vertices, lips])[self._loop]
        gap = loop[self._across] - loop  # each lip point toward its partner
        size = np.sqrt((gap * gap).sum(1))
        reach = np.minimum(FEATHER / self.placement.scale, size / 2) / np.maximum(size, 1e-9)
        return (np.concatenate([vertices, loop, loop + gap * reach[:, None], scene, lips]),
                size.max() > 1e-6)

    def close(self) -> None:
        if self._own_context:
            self.ctx.release()
            release_current_egl()
