"""The frame of :class:`~softgl.scenes.ColdPlace` from its GLSL originals, compiled by softgl.

``ColdPlace(shaders="glsl")`` renders through this module: the four GLSL
originals in ``softgl/shaders/glsl/`` go through :func:`softgl.compile_glsl`
and stand behind the frame's passes (:class:`GLSLStages`, the interface of
:mod:`softgl.scenes.stages`) where the hand ports stand by default, with the
uniforms of the llvmpipe reference (:mod:`softgl.reference.scene`):

* terrain: terrain.vert per view (its clip positions rasterized by the
  pass), terrain.frag over the pixels the terrain drew;
* water: water.vert, then water.frag reading the reflection and refraction
  targets and the height map;
* sky: the aurora where nothing was drawn (GL's far-plane triangle with
  ``depth <=``);
* snow: a full-screen pass over the main target's colour texture.

It is the hand ports' frame computed a second way: the same formulas, but
from the source the user reads, through the compiler, with the same
passes (culled terrain triangles per view, the water's mask on its
targets, the still camera's kept layers).  The tests compare the two
frames and llvmpipe's.
"""

from __future__ import annotations

import threading

import numpy as np

from ..shaders import aurora, glsl_source, snow, terrain, water
from ..texture import Texture2D
from .pipeline import Renderer

_programs = {}
_lock = threading.Lock()


def programs(backend="soa"):
    """The four compiled programs {terrain, water, sky, snow} (compiled once per process)."""
    from ..compiler import compile_glsl

    with _lock:
        if backend not in _programs:
            _programs[backend] = {
                "terrain": compile_glsl(glsl_source("terrain.frag"), glsl_source("terrain.vert"),
                                        filename="terrain.frag", backend=backend),
                "water": compile_glsl(glsl_source("water.frag"), glsl_source("water.vert"),
                                      filename="water.frag", backend=backend),
                "sky": compile_glsl(aurora.glsl(), filename="aurora.frag", backend=backend),
                "snow": compile_glsl(glsl_source("snow.frag"), filename="snow.frag",
                                     backend=backend),
            }
        return _programs[backend]


def _only(prog, uniforms):
    # the uniform helpers name every uniform of both stages; a program takes its own
    return {k: v for k, v in uniforms.items() if k in prog.uniforms}


_NO_VIEW = np.eye(4)         # terrain.frag reads no matrix
_NO_EYE = (0.0, 0.0, 0.0)    # terrain.vert reads no eye


class GLSLStages:
    """The frame's shaders as the compiled GLSL originals (:func:`programs`)."""

    source = "glsl"

    def __init__(self, renderer):
        self.r = renderer
        self.progs = programs()
        height = np.ascontiguousarray(renderer.scene.height_image, np.float32)[:, :, None]
        self.height_nearest = Texture2D(height, filter="nearest", wrap="clamp_to_edge")
        self.scene_texture = renderer.main.color_texture(filter="linear", wrap="clamp_to_edge")

    def _terrain_uniforms(self, view_proj, eye):
        s = self.r.scene
        return _only(self.progs["terrain"], terrain.gl_uniforms(s.terrain, s.shading, view_proj,
                                                                eye))

    def terrain_vertices(self, view_proj, which, triangles):
        prog = self.progs["terrain"]
        v = prog.vertices({"in_uv": self.r.uv}, triangles,
                          uniforms=self._terrain_uniforms(view_proj, _NO_EYE),
                          textures={"u_height": self.height_nearest})
        return v.pos_clip, v

    def shade_terrain(self, fb, fragments, vertices, eye, mask):
        # mask: the pass left no ids outside it (a stencil), so every pixel shaded is read
        self.progs["terrain"].shade_visible(
            fragments, vertices, target=fb, uniforms=self._terrain_uniforms(_NO_VIEW, eye),
            textures={"u_normal_map": self.r.normal_map})

    def _water_uniforms(self, fs):
        s, fi = fs.scene, fs.inputs
        u = water.gl_uniforms(s.water, fi.view_proj, fs.eye, fi.t, (s.width, s.height), s.terrain,
                              mirror_view_proj=fi.mirror_view_proj,
                              sky=s.sky if fs.on("sky") else None)
        return _only(self.progs["water"], u)

    def water_vertices(self, fs):
        v = self.progs["water"].vertices({"in_xz": self.r.water_xz}, self.r.water_idx,
                                         uniforms=self._water_uniforms(fs))
        return v.pos_clip, v

    def shade_water(self, color, fragments, vertices, fs):
        tex = self.r.water_textures
        self.progs["water"].shade_visible(
            fragments, vertices, target=color, uniforms=self._water_uniforms(fs),
            textures={"u_reflection": tex.reflection, "u_refraction": tex.refraction,
                      "u_height": tex.height_map})

    def shade_sky(self, color, mask, fs):
        s = fs.scene
        prog = self.progs["sky"]
        img = prog.render((s.width, s.height), uniforms=_only(prog, fs.sky.gl_uniforms(s.width,
                                                                                      s.height)),
                          mask=mask)
        color[mask] = img[mask]

    def snow(self, color, fs):
        s = fs.scene
        prog = self.progs["snow"]
        u = snow.gl_uniforms(snow.SnowUniforms(time=fs.inputs.t, count=s.snow_count,
                                               intensity=s.snow_intensity), s.width, s.height)
        frame = prog.render((s.width, s.height), uniforms=_only(prog, u),
                            textures={"u_scene": self.scene_texture})
        if fs.out is None:
            return frame
        np.copyto(fs.out, frame)
        return fs.out


class GLSLRenderer(Renderer):
    """A :class:`~softgl.scenes.pipeline.Renderer` whose passes run the compiled GLSL originals.

    What ``Renderer(scene)`` returns for a scene with ``shaders="glsl"``.
    """

    stages_class = GLSLStages
