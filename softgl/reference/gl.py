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
from dataclasses import dataclass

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


@dataclass
class Mesh:
    """Vertex attributes (name -> (N, k) float32) and optional (T, 3) indices."""

    attributes: dict
    indices: np.ndarray | None = None


class GLReference:
    """Renders fragment shaders and meshes on llvmpipe, returning float32 images."""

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
            if depth_test:
                self.ctx.enable(self.ctx.DEPTH_TEST)
                self.ctx.depth_func = "<"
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
            vao = self.ctx.vertex_array(prog, content, index_buffer=ibo, index_element_size=4)
            vao.render(mode=self.ctx.TRIANGLES)
            self.ctx.finish()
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
