"""The whole frame of :class:`~softgl.scenes.ColdPlace` as GLSL on llvmpipe.

The same passes as softgl's pipeline (:data:`softgl.scenes.passes.FRAME`,
with the same names and timing keys), each drawn by its GLSL original with
the uniforms built from the same :class:`~softgl.scenes.cold_place.FrameInputs`:

1. reflection FBO: terrain with the mirrored camera, cleared to (0, 0, 0, 0)
   so alpha is the terrain's coverage;
2. refraction FBO: terrain with the camera's near plane at the swell's
   crests, keeping the far side (the lake bed), cleared the same way;
3. main FBO: terrain, water (reading both FBOs' colours, and the aurora
   along the rays that miss the terrain), sky;
4. snow: a full-screen pass over the main FBO's colour texture.

The sky is a full-screen triangle at the far plane drawn last with
``depth_func <=`` and depth writes off, so llvmpipe shades it only where
nothing else was drawn, as softgl does.  Used by the tests (the frame is
compared with softgl's) and by the benchmarks (the yardstick).
"""

from __future__ import annotations

import numpy as np

from ..scenes.passes import run_passes
from ..shaders import aurora, glsl_source, snow, terrain, water
from ..shaders.terrain import grid_uv
from ..shaders.water import water_grid
from .gl import GLReference

SKY_VERTEX = """
#version 330
// A full-screen triangle at the far plane (window depth 1).
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
}
"""

FULLSCREEN_VERTEX = """
#version 330
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
"""


class GLColdPlace:
    """Renders a :class:`~softgl.scenes.ColdPlace` frame by frame on a GL context."""

    def __init__(self, ref: GLReference, scene):
        self.ref = ref
        self.scene = scene
        ctx = self.ctx = ref.ctx
        self.size = (scene.width, scene.height)
        self._progs = {
            "terrain": ctx.program(vertex_shader=glsl_source("terrain.vert"),
                                   fragment_shader=glsl_source("terrain.frag")),
            "water": ctx.program(vertex_shader=glsl_source("water.vert"),
                                 fragment_shader=glsl_source("water.frag")),
            "sky": ctx.program(vertex_shader=SKY_VERTEX, fragment_shader=aurora.glsl()),
            "snow": ctx.program(vertex_shader=FULLSCREEN_VERTEX,
                                fragment_shader=glsl_source("snow.frag")),
        }
        self._height_nearest = ref.texture(scene.height_image, filter="nearest", wrap="clamp_to_edge")
        self._height_linear = ref.texture(scene.height_image, filter="linear", wrap="clamp_to_edge")
        self._normal = ref.texture(scene.normal_image, filter="linear", wrap="repeat")
        uv, tidx = grid_uv(scene.terrain_resolution)
        xz, widx = water_grid(scene.terrain.size, scene.water_resolution)
        self._buffers = []

        def buf(a, dtype):
            b = ctx.buffer(np.ascontiguousarray(a, dtype=dtype).tobytes())
            self._buffers.append(b)
            return b

        p = self._progs
        self._vao_terrain = ctx.vertex_array(p["terrain"], [(buf(uv, "f4"), "2f", "in_uv")],
                                             index_buffer=buf(tidx, "u4"), index_element_size=4)
        self._vao_water = ctx.vertex_array(p["water"], [(buf(xz, "f4"), "2f", "in_xz")],
                                           index_buffer=buf(widx, "u4"), index_element_size=4)
        self._vao_sky = ctx.vertex_array(p["sky"], [])
        self._vao_snow = ctx.vertex_array(p["snow"], [])
        w, h = self.size
        self._targets = []
        self._fbo = {}
        for name in ("reflection", "refraction", "main"):
            color = ctx.texture((w, h), 4, dtype="f4")
            color.filter = (ctx.LINEAR, ctx.LINEAR)
            color.repeat_x = color.repeat_y = False
            depth = ctx.depth_texture((w, h))
            self._targets += [color, depth]
            self._fbo[name] = (ctx.framebuffer([color], depth), color)
        out = ctx.texture((w, h), 4, dtype="f4")
        self._targets.append(out)
        self._fbo["out"] = (ctx.framebuffer([out]), out)

    def release(self):
        for obj in [*self._progs.values(), *self._buffers, *self._targets,
                    *(f for f, _ in self._fbo.values())]:
            obj.release()

    @staticmethod
    def _set(prog, uniforms):
        for name, value in uniforms.items():
            if name not in prog:
                continue
            if isinstance(value, np.ndarray):
                prog[name].write(np.ascontiguousarray(value, dtype=np.float32).tobytes())
            else:
                prog[name].value = value

    def _draw_terrain(self, view_proj, eye):
        prog = self._progs["terrain"]
        s = self.scene
        self._set(prog, terrain.gl_uniforms(s.terrain, s.shading, view_proj, eye))
        self._height_nearest.use(0)
        self._normal.use(1)
        prog["u_height"].value = 0
        prog["u_normal_map"].value = 1
        self._vao_terrain.render(self.ctx.TRIANGLES)

    def _draw_sky(self, cam_eye, right, up, fwd, cam, t):
        ctx = self.ctx
        prog = self._progs["sky"]
        u = aurora.AuroraUniforms(t, cam_eye, right, up, fwd, cam.tan_half_fov,
                                  self.size[0] / self.size[1], self.scene.sky)
        self._set(prog, u.gl_uniforms(*self.size))
        ctx.depth_func = "<="
        ctx.depth_mask = False
        self._vao_sky.render(ctx.TRIANGLES, vertices=3)
        ctx.depth_mask = True
        ctx.depth_func = "<"

    def render(self, t, timings: dict | None = None) -> np.ndarray:
        """The frame at time t: (H, W, 4) float32, row 0 at the top.

        ``timings``, if given, receives the seconds each pass took
        (``ctx.finish()`` after each, readback excluded).
        """
        ctx = self.ctx
        s = self.scene
        fi = s.frame_inputs(t)
        w, h = self.size
        ctx.viewport = (0, 0, w, h)
        ctx.disable(ctx.BLEND | ctx.CULL_FACE)
        ctx.enable(ctx.DEPTH_TEST)
        ctx.depth_func = "<"
        eye = fi.camera.world_basis()[0]
        fbo_main, main = self._fbo["main"]
        result = [main]

        def target(name, view_proj, cam):
            # the water's two input targets: terrain only, alpha its coverage
            fbo, _ = self._fbo[name]
            fbo.use()
            fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
            if s.passes_on(name, "water", "terrain"):
                self._draw_terrain(view_proj, cam.world_basis()[0])
            ctx.finish()

        def terrain_():
            fbo_main.use()
            fbo_main.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
            if s.passes_on("terrain"):
                self._draw_terrain(fi.view_proj, eye)
            ctx.finish()

        def water_():
            if s.passes_on("water"):
                prog = self._progs["water"]
                self._set(prog, water.gl_uniforms(
                    s.water, fi.view_proj, eye, fi.t, self.size, s.terrain,
                    mirror_view_proj=fi.mirror_view_proj,
                    sky=s.sky if s.passes_on("sky") else None))
                self._fbo["reflection"][1].use(0)
                self._height_linear.use(1)
                self._fbo["refraction"][1].use(2)
                prog["u_reflection"].value = 0
                prog["u_height"].value = 1
                prog["u_refraction"].value = 2
                self._vao_water.render(ctx.TRIANGLES)
            ctx.finish()

        def sky():
            if s.passes_on("sky"):
                self._draw_sky(*fi.camera.world_basis(), fi.camera, fi.t)
            ctx.finish()

        def snow_():
            if not s.passes_on("snow"):
                return
            fbo, out = self._fbo["out"]
            fbo.use()
            ctx.disable(ctx.DEPTH_TEST)
            prog = self._progs["snow"]
            u = snow.SnowUniforms(time=fi.t, count=s.snow_count, intensity=s.snow_intensity)
            self._set(prog, snow.gl_uniforms(u, w, h))
            main.use(0)
            prog["u_scene"].value = 0
            self._vao_snow.render(ctx.TRIANGLES, vertices=3)
            ctx.finish()
            result[0] = out

        # no raster pass (llvmpipe rasterizes inside its draws), no post pass
        run_passes(s, {"reflection": lambda: target("reflection", fi.mirror_view_proj, fi.mirror),
                       "refraction": lambda: target("refraction", fi.refraction_view_proj,
                                                    fi.camera),
                       "terrain": terrain_, "water": water_, "sky": sky, "snow": snow_}, timings)
        data = np.frombuffer(result[0].read(), dtype=np.float32).reshape(h, w, 4)
        return data[::-1].copy()
