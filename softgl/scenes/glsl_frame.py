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
import time

import numpy as np

from ..framebuffer import Framebuffer
from ..raster import VisibilityBuffer
from ..shaders import aurora, glsl_source, snow, terrain, water
from ..texture import Texture2D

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
        fi = s.frame_inputs(t)
        with self._lock:
            frame = self._render(fi, timings)
        if s.post:
            import time

            from .post import run_post

            t0 = time.perf_counter()
            frame = run_post(s.post, frame, fi.t)
            if timings is not None:
                timings["post"] = time.perf_counter() - t0
                timings["frame"] += timings["post"]
        if out is not None:
            from ..buffers import out_array

            out = out_array(out, (s.height, s.width, 4), np.float32, "render")
            np.copyto(out, frame)
            return out
        return frame

    def _render(self, fi, timings):
        s = self.scene
        w, h = s.width, s.height
        passes = s.passes
        clock = time.perf_counter
        eye = fi.camera.world_basis()[0]
        t0 = clock()
        stamps = []
        for name, view_proj, cam in (("reflection", fi.mirror_view_proj, fi.mirror),
                                     ("refraction", fi.refraction_view_proj, fi.camera)):
            fb = self.targets[name]
            fb.clear((0.0, 0.0, 0.0, 0.0), depth=None)
            if name in passes and "water" in passes and "terrain" in passes:
                self._terrain(fb, view_proj, cam.world_basis()[0])
            stamps.append(clock())
        main = self.targets["main"]
        main.clear((0.0, 0.0, 0.0, 1.0), depth=None)
        vis = self.vis
        vis.clear()
        n_terrain = self._terrain(main, fi.view_proj, eye, vis) if "terrain" in passes else 0
        t2 = clock()
        if "water" in passes:
            prog = self.progs["water"]
            u = water.gl_uniforms(s.water, fi.view_proj, eye, fi.t, (w, h), s.terrain,
                                  mirror_view_proj=fi.mirror_view_proj,
                                  sky=s.sky if "sky" in passes else None)
            prog.draw((w, h), {"in_xz": self.water_xz}, self.water_idx, uniforms=_only(prog, u),
                      textures={"u_reflection": self.textures["reflection"],
                                "u_refraction": self.textures["refraction"],
                                "u_height": self.height_linear},
                      target=main, vis=vis, id_base=n_terrain)
        t3 = clock()
        if "sky" in passes:
            cam = fi.camera
            u = aurora.AuroraUniforms(fi.t, *cam.world_basis(), cam.tan_half_fov, w / h, s.sky)
            prog = self.progs["sky"]
            empty = vis.tri_id < 0                   # GL: the far-plane triangle, depth <=
            sky = prog.render((w, h), uniforms=_only(prog, u.gl_uniforms(w, h)), mask=empty)
            main.color[empty] = sky[empty]
        t4 = clock()
        if "snow" not in passes:
            frame = main.color.copy()
        else:
            prog = self.progs["snow"]
            u = snow.glsl_uniforms(snow.SnowUniforms(time=fi.t, count=s.snow_count,
                                                     intensity=s.snow_intensity), w, h)
            frame = prog.render((w, h), uniforms=_only(prog, u),
                                textures={"u_scene": self.textures["main"]})
        t5 = clock()
        if timings is not None:
            timings.update(reflection=stamps[0] - t0, refraction=stamps[1] - stamps[0],
                           terrain=t2 - stamps[1], water=t3 - t2, sky=t4 - t3, snow=t5 - t4,
                           frame=t5 - t0)
        return frame
