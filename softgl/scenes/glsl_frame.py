"""The frame of :class:`~softgl.scenes.ColdPlace` from its GLSL originals, compiled by softgl.

``ColdPlace(shaders="glsl")`` renders through this module: the four GLSL
originals in ``softgl/shaders/glsl/`` go through :func:`softgl.compile_glsl`
and are drawn in the order and with the uniforms of the llvmpipe reference
(:mod:`softgl.reference.scene`), pass for pass:

1. reflection target: the terrain with the mirrored camera, cleared to
   (0, 0, 0, 0), so alpha is the terrain's coverage;
2. refraction target: the terrain with the near plane at the swell's
   crests, cleared the same way;
3. main target, cleared to (0, 0, 0, 1): the terrain, then the water into
   the same visibility buffer (one depth buffer, ``less``), reading both
   targets; the sky where no triangle was drawn (GL's far-plane triangle
   with ``depth <=``);
4. snow: a full-screen pass over the main target's colour texture.

It is the hand ports' frame computed a second way: the same formulas, but
from the source the user reads, through the compiler.  It does none of
the hand-ported pipeline's work saving (stencilled reflection targets,
still-camera reuse, culled terrain triangles), so it is slower; the tests
compare the two frames and llvmpipe's.
"""

from __future__ import annotations

import threading

import numpy as np

from ..buffers import out_array
from ..framebuffer import Framebuffer
from ..raster import VisibilityBuffer
from ..shaders import aurora, glsl_source, snow, terrain, water
from ..texture import Texture2D
from .passes import run_passes
from .post import run_post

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


class GLSLRenderer:
    """Renders frames of one ColdPlace from the compiled GLSL originals.

    Same interface as :class:`~softgl.scenes.pipeline.Renderer` (which
    returns one of these for a scene with ``shaders="glsl"``).
    """

    def __init__(self, scene):
        self.scene = scene
        self._lock = threading.Lock()
        self.progs = programs()
        w, h = scene.width, scene.height
        self.uv, self.terrain_idx = terrain.grid_uv(scene.terrain_resolution)
        self.water_xz, self.water_idx = water.water_grid(scene.terrain.size,
                                                         scene.water_resolution)
        height = np.ascontiguousarray(scene.height_image, np.float32)[:, :, None]
        self.height_nearest = Texture2D(height, filter="nearest", wrap="clamp_to_edge")
        self.height_linear = Texture2D(height, filter="linear", wrap="clamp_to_edge")
        self.normal_map = Texture2D(scene.normal_image, filter="linear", wrap="repeat")
        self.targets = {name: Framebuffer(w, h, depth=False)
                        for name in ("reflection", "refraction", "main")}
        self.textures = {name: fb.color_texture(filter="linear", wrap="clamp_to_edge")
                         for name, fb in self.targets.items()}
        self.vis = VisibilityBuffer(w, h)

    def _terrain(self, fb, view_proj, eye, vis=None):
        s = self.scene
        prog = self.progs["terrain"]
        u = _only(prog, terrain.gl_uniforms(s.terrain, s.shading, view_proj, eye))
        if vis is None:
            vis = VisibilityBuffer(s.width, s.height)
        prog.draw((s.width, s.height), {"in_uv": self.uv}, self.terrain_idx, uniforms=u,
                  textures={"u_height": self.height_nearest, "u_normal_map": self.normal_map},
                  target=fb, vis=vis)
        return self.terrain_idx.shape[0]

    def render(self, t, timings: dict | None = None, out: np.ndarray | None = None) -> np.ndarray:
        """The frame at time ``t``: (H, W, 4) float32, row 0 at the top."""
        s = self.scene
        if out is not None:
            out = out_array(out, (s.height, s.width, 4), np.float32, "render")
        fi = s.frame_inputs(t)
        with self._lock:
            frame = self._render(fi, timings)
        if out is not None:
            np.copyto(out, frame)
            return out
        return frame

    def _render(self, fi, timings):
        s = self.scene
        w, h = s.width, s.height
        eye = fi.camera.world_basis()[0]
        main, vis = self.targets["main"], self.vis
        st = {"n_terrain": 0}

        def target(name, view_proj, cam):
            fb = self.targets[name]
            fb.clear((0.0, 0.0, 0.0, 0.0), depth=None)
            if s.passes_on(name, "water", "terrain"):
                self._terrain(fb, view_proj, cam.world_basis()[0])

        def terrain_():
            main.clear((0.0, 0.0, 0.0, 1.0), depth=None)
            vis.clear()
            if s.passes_on("terrain"):
                st["n_terrain"] = self._terrain(main, fi.view_proj, eye, vis)

        def water_():
            if not s.passes_on("water"):
                return
            prog = self.progs["water"]
            u = water.gl_uniforms(s.water, fi.view_proj, eye, fi.t, (w, h), s.terrain,
                                  mirror_view_proj=fi.mirror_view_proj,
                                  sky=s.sky if s.passes_on("sky") else None)
            prog.draw((w, h), {"in_xz": self.water_xz}, self.water_idx, uniforms=_only(prog, u),
                      textures={"u_reflection": self.textures["reflection"],
                                "u_refraction": self.textures["refraction"],
                                "u_height": self.height_linear},
                      target=main, vis=vis, id_base=st["n_terrain"])

        def sky():
            if not s.passes_on("sky"):
                return
            cam = fi.camera
            u = aurora.AuroraUniforms(fi.t, *cam.world_basis(), cam.tan_half_fov, w / h, s.sky)
            prog = self.progs["sky"]
            empty = vis.tri_id < 0                   # GL: the far-plane triangle, depth <=
            img = prog.render((w, h), uniforms=_only(prog, u.gl_uniforms(w, h)), mask=empty)
            main.color[empty] = img[empty]

        def snow_():
            if not s.passes_on("snow"):
                st["frame"] = main.color.copy()
                return
            prog = self.progs["snow"]
            u = snow.gl_uniforms(snow.SnowUniforms(time=fi.t, count=s.snow_count,
                                                     intensity=s.snow_intensity), w, h)
            st["frame"] = prog.render((w, h), uniforms=_only(prog, u),
                                      textures={"u_scene": self.textures["main"]})

        def post():
            st["frame"] = run_post(s.post, st["frame"], fi.t)

        run_passes(s, {"reflection": lambda: target("reflection", fi.mirror_view_proj, fi.mirror),
                       "refraction": lambda: target("refraction", fi.refraction_view_proj,
                                                    fi.camera),
                       "terrain": terrain_, "water": water_, "sky": sky, "snow": snow_,
                       "post": post}, timings)
        return st["frame"]
