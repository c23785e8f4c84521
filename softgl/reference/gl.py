"""A thin, headless moderngl wrapper that renders GLSL the way softgl does.

Conventions are softgl's, converted here and nowhere else:

* images in and out are (H, W, C) float32 arrays with row 0 at the **top**
  (GL's rows start at the bottom, so uploads and readbacks are flipped);
* colour targets are RGBA32F, so nothing is quantised to 8 bits;
* texture coordinate v = 0 is the **bottom** row of an image, as in GL
  with three.js's ``flipY``: a texture made from a softgl image samples the
  same texel at the same (u, v) on both sides.
"""

from __future__ import annotations

import os

import numpy as np

FULLSCREEN_VERTEX = """
#version 330
// One triangle that covers the viewport; no vertex attributes needed.
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
"""


class GLUnavailable(RuntimeError):
    """No OpenGL context could be opened (no moderngl, no EGL, no driver)."""


def open_reference() -> "GLReference":
    """Open a headless llvmpipe context, or raise :class:`GLUnavailable`."""
    try:
        import moderngl
    except ImportError as exc:  # pragma: no cover - depends on the machine
        raise GLUnavailable(f"moderngl is not installed ({exc}); pip install 'softgl[gl]'") from exc
    # Ask Mesa for its software rasterizer even where a GPU driver exists,
    # so the reference is the same CPU implementation everywhere.
    os.environ.setdefault("LIBGL_ALWAYS_SOFTWARE", "1")
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as exc:  # moderngl raises plain Exception subclasses
        raise GLUnavailable(
            f"cannot open a headless EGL context ({exc}); install the Debian packages "
            "libegl1 libegl-mesa0 libgl1-mesa-dri") from exc
    return GLReference(ctx)


class GLReference:
    """Renders fragment shaders and meshes on llvmpipe, returning float32 images."""

    #: GL's scissor box (x, y, width, height) for the mesh draws, or None (no scissor test);
    #: state of the context, as in GL: set it, draw, set it back.
    scissor = None

    def __init__(self, ctx):
        self.ctx = ctx

    @property
    def renderer(self) -> str:
        return self.ctx.info["GL_RENDERER"]

    def release(self):
        self.ctx.release()

    # ------------------------------------------------------------ resources
    def texture(self, image: np.ndarray, *, filter="linear", wrap="repeat", mipmaps=False):
        """Upload an (H, W, C) float32 image (row 0 at the top) as a float texture."""
        import moderngl

        img = np.asarray(image, dtype=np.float32)
        if img.ndim == 2:
            img = img[:, :, None]
        h, w, c = img.shape
        tex = self.ctx.texture((w, h), c, np.ascontiguousarray(img[::-1]).tobytes(), dtype="f4")
        filters = {
            "nearest": (moderngl.NEAREST, moderngl.NEAREST),
            "linear": (moderngl.LINEAR, moderngl.LINEAR),
            "trilinear": (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR),
            "nearest_mipmap_nearest": (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST),
        }
        if mipmaps:
            tex.build_mipmaps()
        tex.filter = filters[filter]
        # moderngl offers only repeat and clamp-to-edge; a test of mirrored
        # repeat applies GL's mirror formula to the coordinates in GLSL.
        repeat = {"repeat": True, "clamp_to_edge": False}
        if wrap not in repeat:
            raise ValueError(f"wrap must be one of {sorted(repeat)}, got {wrap!r}")
        tex.repeat_x = tex.repeat_y = repeat[wrap]
        return tex

    def program(self, vertex_src: str, fragment_src: str):
        return self.ctx.program(vertex_shader=vertex_src, fragment_shader=fragment_src)

    # -------------------------------------------------------------- drawing
    def _set_uniforms(self, prog, uniforms):
        for name, value in (uniforms or {}).items():
            if name not in prog:
                continue  # the GLSL compiler removed an unused uniform
            if isinstance(value, np.ndarray):
                prog[name].write(np.ascontiguousarray(value, dtype=np.float32).tobytes())
            else:
                prog[name].value = value

    def _bind_textures(self, prog, textures):
        for unit, (name, tex) in enumerate((textures or {}).items()):
            tex.use(location=unit)
            if name in prog:
                prog[name].value = unit

    def _target(self, size, depth):
        w, h = size
        color = self.ctx.texture((w, h), 4, dtype="f4")
        depth_att = self.ctx.depth_texture((w, h)) if depth else None
        fbo = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth_att)
        return fbo, color, depth_att

    @staticmethod
    def _read(color, size):
        w, h = size
        data = np.frombuffer(color.read(), dtype=np.float32).reshape(h, w, 4)
        return data[::-1].copy()

    def render_fullscreen(self, fragment_src: str, size, *, uniforms=None, textures=None):
        """Run a fragment shader over every pixel of a (W, H) RGBA32F target."""
        prog = self.program(FULLSCREEN_VERTEX, fragment_src)
        fbo, color, _ = self._target(size, depth=False)
        try:
            fbo.use()
            self.ctx.viewport = (0, 0) + tuple(size)
            self.ctx.disable(self.ctx.DEPTH_TEST | self.ctx.BLEND | self.ctx.CULL_FACE)
            self._set_uniforms(prog, uniforms)
            self._bind_textures(prog, textures)
            vao = self.ctx.vertex_array(prog, [])
            vao.render(mode=self.ctx.TRIANGLES, vertices=3)
            self.ctx.finish()
            return self._read(color, size)
        finally:
            fbo.release()
            color.release()
            prog.release()

    def render_mesh(self, vertex_src, fragment_src, size, attributes, indices=None, *,
                    uniforms=None, textures=None, depth_test=True, cull_back=False,
                    clear=(0.0, 0.0, 0.0, 0.0), return_depth=False):
        """Draw one indexed triangle mesh into a fresh (W, H) RGBA32F + depth target.

        ``attributes`` maps each vertex input name to an (N, k) float32 array.
        Returns the colour image, and the depth image too with ``return_depth``.
        """
        prog = self.program(vertex_src, fragment_src)
        fbo, color, depth_att = self._target(size, depth=True)
        buffers = []
        try:
            fbo.use()
            self.ctx.viewport = (0, 0) + tuple(size)
            fbo.clear(*clear, depth=1.0)
            self.ctx.disable(self.ctx.BLEND)
            self._draw_mesh(prog, attributes, indices, uniforms, textures,
                            "<" if depth_test else None, cull_back, buffers)
            image = self._read(color, size)
            if return_depth:
                w, h = size
                d = np.frombuffer(depth_att.read(), dtype=np.float32).reshape(h, w)[::-1].copy()
                return image, d
            return image
        finally:
            for b in buffers:
                b.release()
            fbo.release()
            color.release()
            if depth_att is not None:
                depth_att.release()
            prog.release()

    def _draw_mesh(self, prog, attributes, indices, uniforms, textures, depth_func, cull_back,
                   buffers):
        """The depth test (``depth_func``, None: off), back-face culling and the scissor
        test (:attr:`scissor`) set, the uniforms and textures bound, the mesh drawn and
        finished (``buffers`` gets its GL buffers)."""
        if depth_func is not None:
            self.ctx.enable(self.ctx.DEPTH_TEST)
            self.ctx.depth_func = depth_func
        else:
            self.ctx.disable(self.ctx.DEPTH_TEST)
        if cull_back:
            self.ctx.enable(self.ctx.CULL_FACE)
            self.ctx.front_face = "ccw"
            self.ctx.cull_face = "back"
        else:
            self.ctx.disable(self.ctx.CULL_FACE)
        self._set_uniforms(prog, uniforms)
        self._bind_textures(prog, textures)
        vao = self._vertex_array(prog, attributes, indices, buffers)
        self.ctx.scissor = self.scissor      # after the clear, which GL scissors too
        try:
            vao.render(mode=self.ctx.TRIANGLES)
            self.ctx.finish()
        finally:
            self.ctx.scissor = None

    # ------------------------------------------- more state (added methods)
    def _vertex_array(self, prog, attributes, indices, buffers):
        """A VAO of float32 attributes and uint32 indices; new buffers go to ``buffers``."""
        content = []
        for name, arr in attributes.items():
            a = np.ascontiguousarray(arr, dtype=np.float32)
            if a.ndim == 1:
                a = a[:, None]
            if name not in prog:
                continue
            buf = self.ctx.buffer(a.tobytes())
            buffers.append(buf)
            content.append((buf, f"{a.shape[1]}f", name))
        ibo = None
        if indices is not None:
            ibo = self.ctx.buffer(np.ascontiguousarray(indices, dtype=np.uint32).tobytes())
            buffers.append(ibo)
        return self.ctx.vertex_array(prog, content, index_buffer=ibo, index_element_size=4)

    def texture_levels(self, levels, *, filter="trilinear", wrap="repeat"):
        """A float texture with every mip level given: ``levels[0]`` is the base.

        Each level is an (H, W, C) float32 image, row 0 at the top, of the
        size GL expects (``max(1, size >> l)``).  Lets a test colour each
        level differently to see which level the sampler picked.
        """
        import moderngl

        imgs = [np.asarray(im, dtype=np.float32) for im in levels]
        imgs = [im[:, :, None] if im.ndim == 2 else im for im in imgs]
        h, w, c = imgs[0].shape
        tex = self.ctx.texture((w, h), c, np.ascontiguousarray(imgs[0][::-1]).tobytes(), dtype="f4")
        tex.build_mipmaps(0, len(imgs) - 1)    # allocates the levels; overwritten below
        for lvl, im in enumerate(imgs[1:], start=1):
            tex.write(np.ascontiguousarray(im[::-1]).tobytes(), level=lvl)
        filters = {
            "nearest": (moderngl.NEAREST, moderngl.NEAREST),
            "linear": (moderngl.LINEAR, moderngl.LINEAR),
            "trilinear": (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR),
            "linear_mipmap_linear": (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR),
            "nearest_mipmap_nearest": (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST),
            "linear_mipmap_nearest": (moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR),
            "nearest_mipmap_linear": (moderngl.NEAREST_MIPMAP_LINEAR, moderngl.NEAREST),
        }
        tex.filter = filters[filter]
        repeat = {"repeat": True, "clamp_to_edge": False}
        if wrap not in repeat:
            raise ValueError(f"wrap must be one of {sorted(repeat)}, got {wrap!r}")
        tex.repeat_x = tex.repeat_y = repeat[wrap]
        return tex

    def texture_cube(self, faces, *, filter="linear"):
        """A float cube map from six (S, S, C) faces in GL order +X, -X, +Y, -Y, +Z, -Z.

        Faces are uploaded as given, row 0 first: in GL's cube-map
        convention (OpenGL 4.6 Table 8.19) row 0 of a face is t = 0, which
        is the top of the face seen from the centre of the cube for the four
        side faces.  Edges are clamped (no seamless filtering).
        """
        import moderngl

        f = np.asarray(faces, dtype=np.float32)
        if f.ndim == 3:
            f = f[..., None]
        _, s, _, c = f.shape
        tex = self.ctx.texture_cube((s, s), c, np.ascontiguousarray(f).tobytes(), dtype="f4")
        filters = {"nearest": (moderngl.NEAREST, moderngl.NEAREST),
                   "linear": (moderngl.LINEAR, moderngl.LINEAR)}
        tex.filter = filters[filter]
        return tex

    def set_seamless_cube_maps(self, enabled: bool):
        """Turn GL_TEXTURE_CUBE_MAP_SEAMLESS on or off (moderngl turns it on).

        softgl's cube maps filter each face on its own (GL's default without
        seamless filtering); tests compare with it off.
        """
        seamless = 0x884F  # GL_TEXTURE_CUBE_MAP_SEAMLESS
        if enabled:
            self.ctx.enable_direct(seamless)
        else:
            self.ctx.disable_direct(seamless)

    def render_mesh_blended(self, vertex_src, fragment_src, size, attributes, indices=None, *,
                            blend=None, uniforms=None, textures=None, depth_test=False,
                            depth_func="<", cull_back=False, clear=(0.0, 0.0, 0.0, 0.0)):
        """Like :meth:`render_mesh`, with blending and a depth function to choose.

        ``blend``: None, ``"alpha"`` (SRC_ALPHA, ONE_MINUS_SRC_ALPHA on all
        channels) or ``"additive"`` (ONE, ONE).  Returns the colour image.
        """
        import moderngl

        prog = self.program(vertex_src, fragment_src)
        fbo, color, depth_att = self._target(size, depth=True)
        buffers = []
        try:
            fbo.use()
            self.ctx.viewport = (0, 0) + tuple(size)
            fbo.clear(*clear, depth=1.0)
            if blend is None:
                self.ctx.disable(self.ctx.BLEND)
            else:
                self.ctx.enable(self.ctx.BLEND)
                self.ctx.blend_equation = moderngl.FUNC_ADD
                self.ctx.blend_func = {"alpha": (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA),
                                       "additive": (moderngl.ONE, moderngl.ONE)}[blend]
            self._draw_mesh(prog, attributes, indices, uniforms, textures,
                            depth_func if depth_test else None, cull_back, buffers)
            return self._read(color, size)
        finally:
            self.ctx.disable(self.ctx.BLEND)
            for b in buffers:
                b.release()
            fbo.release()
            color.release()
            depth_att.release()
            prog.release()

    def render_draws(self, vertex_src, fragment_src, size, draws, *, uniforms=None,
                     clear=(0.0, 0.0, 0.0, 0.0), clear_depth=1.0, clear_stencil=0, samples=0):
        """Several draws of one program into one fresh target, each with its own GL state.

        ``draws``: a list of ``(attributes, indices, state)``, ``(attributes,
        indices, state, mode)`` (``mode`` as softgl's ``draw`` names GL's
        primitive modes) or ``(attributes, indices, state, mode,
        line_width)``, ``state`` a
        :class:`softgl.raster.RenderState` (or a dict of its fields), set
        through moderngl (and through GL itself for what moderngl does not
        wrap: the blend colour, the stencil state) before that draw, as
        softgl's ``draw`` reads it.  ``attributes`` None draws
        :data:`FULLSCREEN_VERTEX`'s triangle (vertex_src is then ignored for
        it).  The target is RGBA32F with a 24-bit depth, 8-bit stencil
        renderbuffer.  Returns ``(colour, depth, stencil)`` images, row 0 at
        the top.  ``samples`` > 0: a multisample target of that many samples
        (colour, depth and stencil), whose colour is resolved by a blit
        (``copy_framebuffer``); depth and stencil are then None.
        """
        from ..raster.state import RenderState

        prog = self.program(vertex_src, fragment_src)
        full = self.program(FULLSCREEN_VERTEX, fragment_src)
        w, h = size
        if samples:
            color = self.ctx.renderbuffer((w, h), 4, samples=samples, dtype="f4")
        else:
            color = self.ctx.texture((w, h), 4, dtype="f4")
        fbo = self.ctx.framebuffer(color_attachments=[color])
        rb = self._depth_stencil_renderbuffer(fbo, w, h, samples)
        buffers = []
        try:
            fbo.use()
            self.ctx.viewport = (0, 0, w, h)
            self._apply_state(fbo, RenderState(depth_test=False))
            self._gl("glClearColor", "ffff")(*clear)
            self._gl("glClearDepth", "d")(clear_depth)
            self._gl("glClearStencil", "i")(clear_stencil)
            self._gl("glClear", "u")(0x4000 | 0x100 | 0x400)   # colour, depth, stencil
            for p in (prog, full):
                self._set_uniforms(p, uniforms)
            modes = {"triangles": self.ctx.TRIANGLES, "triangle_strip": self.ctx.TRIANGLE_STRIP,
                     "triangle_fan": self.ctx.TRIANGLE_FAN, "points": self.ctx.POINTS,
                     "lines": self.ctx.LINES, "line_strip": self.ctx.LINE_STRIP,
                     "line_loop": self.ctx.LINE_LOOP}
            self.ctx.enable(self.ctx.PROGRAM_POINT_SIZE)     # gl_PointSize from the vertex stage
            for attributes, indices, state, *rest in draws:
                mode = rest[0] if rest else "triangles"
                rs = state if isinstance(state, RenderState) else RenderState.of(None, state)
                self._apply_state(fbo, rs)
                self.ctx.line_width = float(rest[1]) if len(rest) > 1 else 1.0
                if attributes is None:
                    self.ctx.vertex_array(full, []).render(mode=self.ctx.TRIANGLES, vertices=3)
                else:
                    vao = self._vertex_array(prog, attributes, indices, buffers)
                    vao.render(mode=modes[mode])
            self.ctx.finish()
            if samples:
                resolved = self.ctx.texture((w, h), 4, dtype="f4")
                target = self.ctx.framebuffer(color_attachments=[resolved])
                try:
                    self.ctx.copy_framebuffer(target, fbo)
                    self.ctx.finish()
                    return self._read(resolved, size), None, None
                finally:
                    target.release()
                    resolved.release()
            depth = self._read_pixels(w, h, 0x1902, 0x1406, np.float32)      # DEPTH_COMPONENT
            stencil = self._read_pixels(w, h, 0x1901, 0x1401, np.uint8)      # STENCIL_INDEX
            return self._read(color, size), depth, stencil
        finally:
            self._apply_state(fbo, RenderState(depth_test=False))
            self.ctx.scissor = None
            self.ctx.line_width = 1.0
            for b in buffers:
                b.release()
            fbo.release()
            color.release()
            self._gl("glDeleteRenderbuffers", "ip")(1, self._uint_ref(rb))   # a pointer to rb
            prog.release()
            full.release()

    def _depth_stencil_renderbuffer(self, fbo, w, h, samples=0):
        """A GL_DEPTH24_STENCIL8 renderbuffer (of ``samples`` samples) attached to ``fbo``
        (moderngl makes none)."""
        ref = self._uint_ref(0)
        self._gl("glGenRenderbuffers", "ip")(1, ref)
        rb = ref.contents.value
        self._gl("glBindRenderbuffer", "uu")(0x8D41, rb)                      # GL_RENDERBUFFER
        if samples:
            self._gl("glRenderbufferStorageMultisample", "uiuii")(0x8D41, samples, 0x88F0, w, h)
        else:
            self._gl("glRenderbufferStorage", "uuii")(0x8D41, 0x88F0, w, h)   # DEPTH24_STENCIL8
        fbo.use()
        self._gl("glFramebufferRenderbuffer", "uuuu")(0x8D40, 0x821A, 0x8D41, rb)
        return rb

    @staticmethod
    def _uint_ref(value):
        """A pointer to a GLuint holding ``value`` (read ``.contents.value``)."""
        import ctypes

        return ctypes.pointer(ctypes.c_uint(value))

    def _read_pixels(self, w, h, fmt, gltype, dtype):
        import ctypes

        out = np.empty((h, w), dtype)
        self._gl("glPixelStorei", "ui")(0x0D05, 1)          # GL_PACK_ALIGNMENT
        self._gl("glReadPixels", "iiiiuup")(0, 0, w, h, fmt, gltype,
                                            out.ctypes.data_as(ctypes.c_void_p))
        return out[::-1].copy()

    _DEPTH_SYMBOLS = ("<", "<=", "1", "0", "==", ">", "!=", ">=")   # by softgl's depth codes
    #: softgl's depth codes in GL's order (GL_NEVER + k)
    _DEPTH_ORDER = (3, 0, 4, 1, 5, 6, 7, 2)

    def _apply_state(self, fbo, rs):
        from ..raster import state as S

        ints, floats = rs.packed()
        ctx = self.ctx
        if ints[S.S_BLEND]:
            ctx.enable(ctx.BLEND)
            ctx.blend_func = ints[S.S_SRC_RGB:S.S_DST_ALPHA + 1]
            ctx.blend_equation = (ints[S.S_EQ_RGB], ints[S.S_EQ_ALPHA])
        else:
            ctx.disable(ctx.BLEND)
        self._gl("glBlendColor", "ffff")(*floats[S.F_COLOR:S.F_COLOR + 4])
        fbo.color_mask = tuple(bool(ints[S.S_MASK] >> k & 1) for k in range(4))
        if ints[S.S_DEPTH_TEST]:
            ctx.enable(ctx.DEPTH_TEST)
            ctx.depth_func = self._DEPTH_SYMBOLS[ints[S.S_DEPTH_FUNC]]
        else:
            ctx.disable(ctx.DEPTH_TEST)
        fbo.depth_mask = bool(ints[S.S_DEPTH_WRITE])
        if rs.cull is None:
            ctx.disable(ctx.CULL_FACE)
        else:
            ctx.enable(ctx.CULL_FACE)
            ctx.cull_face = rs.cull
        ctx.front_face = rs.front_face
        ctx.polygon_offset = tuple(floats[S.F_OFFSET_FACTOR:S.F_OFFSET_UNITS + 1])
        ctx.scissor = rs.scissor
        fbo.use()              # moderngl applies a framebuffer's masks when it is bound
        (ctx.enable_direct if rs.depth_clamp else ctx.disable_direct)(0x864F)   # DEPTH_CLAMP
        stencil_test = 0x0B90
        if ints[S.S_STENCIL]:
            ctx.enable_direct(stencil_test)
        else:
            ctx.disable_direct(stencil_test)
        # the stencil operations' codes are GL's enum values
        for face, base in ((0x0404, S.S_STENCIL_FRONT), (0x0405, S.S_STENCIL_BACK)):
            f = ints[base:base + 7]
            self._gl("glStencilFuncSeparate", "uuiu")(
                face, 0x0200 + self._DEPTH_ORDER.index(f[S.SF_FUNC]), f[S.SF_REF],
                f[S.SF_VALUE_MASK])
            self._gl("glStencilOpSeparate", "uuuu")(face, f[S.SF_SFAIL], f[S.SF_DPFAIL],
                                                    f[S.SF_DPPASS])
            self._gl("glStencilMaskSeparate", "uu")(face, f[S.SF_WRITE_MASK])

    _GL_FUNCTIONS = {}

    @classmethod
    def _gl(cls, name, args):
        """A GL entry point moderngl does not wrap, from EGL (``args``: one letter per
        parameter, ``f`` float, ``d`` double, ``i`` int, ``u`` unsigned, ``p`` pointer)."""
        import ctypes

        fn = cls._GL_FUNCTIONS.get(name)
        if fn is None:
            egl = ctypes.CDLL("libEGL.so.1")
            egl.eglGetProcAddress.restype = ctypes.c_void_p
            egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
            types = {"f": ctypes.c_float, "d": ctypes.c_double, "i": ctypes.c_int,
                     "u": ctypes.c_uint, "p": ctypes.c_void_p}
            address = egl.eglGetProcAddress(name.encode())
            if not address:
                raise GLUnavailable(f"no {name} in this GL")
            fn = ctypes.CFUNCTYPE(None, *(types[a] for a in args))(address)
            cls._GL_FUNCTIONS[name] = fn
        return fn

    def time_mesh(self, vertex_src, fragment_src, size, attributes, indices=None, *,
                  repeats=5, depth_test=True, uniforms=None, vertices=None, mode="triangles",
                  line_width=1.0):
        """Best wall time in seconds of clear + draw + glFinish, resources made once.

        For benchmarks: uploads, compilation and readback are outside the
        timed region, so the number is llvmpipe's rasterization and shading.
        With no attributes (a full-screen pass from ``FULLSCREEN_VERTEX``)
        give ``vertices=3``.  ``mode``: a primitive mode as softgl's ``draw``
        names it (``indices`` then a 1-D vertex list for the others than
        triangles).
        """
        import time

        prog = self.program(vertex_src, fragment_src)
        fbo, color, depth_att = self._target(size, depth=True)
        buffers = []
        try:
            fbo.use()
            self.ctx.viewport = (0, 0) + tuple(size)
            self.ctx.disable(self.ctx.BLEND | self.ctx.CULL_FACE)
            if depth_test:
                self.ctx.enable(self.ctx.DEPTH_TEST)
                self.ctx.depth_func = "<"
            else:
                self.ctx.disable(self.ctx.DEPTH_TEST)
            self._set_uniforms(prog, uniforms)
            vao = self._vertex_array(prog, attributes, indices, buffers)
            gl_mode = {"triangles": self.ctx.TRIANGLES, "lines": self.ctx.LINES,
                       "line_strip": self.ctx.LINE_STRIP, "line_loop": self.ctx.LINE_LOOP,
                       "points": self.ctx.POINTS}[mode]
            self.ctx.line_width = float(line_width)
            best = float("inf")
            for _ in range(max(1, repeats) + 1):  # the first run warms up
                t0 = time.perf_counter()
                fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
                if vertices is None:
                    vao.render(mode=gl_mode)
                else:
                    vao.render(mode=gl_mode, vertices=vertices)
                self.ctx.finish()
                best = min(best, time.perf_counter() - t0)
            return best
        finally:
            self.ctx.line_width = 1.0
            for b in buffers:
                b.release()
            fbo.release()
            color.release()
            depth_att.release()
            prog.release()
