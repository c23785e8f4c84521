"""The shaders behind the frame's passes: one interface, two sources (hand ports, compiled GLSL).

The passes (:mod:`softgl.scenes.passes`) decide what is drawn where: which
triangles each view needs, the shared visibility buffer, the water's mask,
the still camera's kept layers.  They reach the shaders only through a
renderer's ``stages``, an object with the methods below, so a hand-ported
shader and a GLSL program compiled by :func:`softgl.compile_glsl` plug
into a pass the same way.  :class:`PortStages` calls the Numba ports
(``ColdPlace(shaders="ports")``, the default);
:class:`~softgl.scenes.glsl_frame.GLSLStages` the four GLSL originals
through the compiler (``shaders="glsl"``), so that frame gets every saving
the passes make.

The interface (``fs`` is the frame's :class:`~softgl.scenes.passes.FrameState`):

* ``terrain_vertices(view_proj, which, triangles)``: the terrain's vertex
  stage for one view, ``(pos_clip, vertices)``; ``pos_clip`` is what the
  pass rasterizes, ``vertices`` whatever ``shade_terrain`` needs of it.
* ``shade_terrain(fb, fragments, vertices, eye, mask)``: its fragment
  stage over the :class:`~softgl.raster.MeshFragments` the pass drew, into
  the framebuffer ``fb`` (``mask``: the only pixels anyone reads, or None).
* ``water_vertices(fs)`` and ``shade_water(color, fragments, vertices, fs)``:
  the same for the water, reading the reflection and refraction targets.
* ``shade_sky(color, mask, fs)``: the aurora where ``mask`` is true.
* ``snow(color, fs)``: the snow over the main colour; returns the frame
  (into ``fs.out`` when the caller gave one).

A stages object is made per renderer (``Stages(renderer)``) and may keep
what it builds from the renderer's meshes and textures.
"""

from __future__ import annotations

from ..shaders import aurora, snow, terrain, water


class PortStages:
    """The hand-ported shaders (softgl.shaders), Numba kernels over NumPy arrays."""

    source = "ports"

    def __init__(self, renderer):
        self.r = renderer

    def terrain_vertices(self, view_proj, which, triangles):
        # the displaced vertices do not depend on the view: only their clip positions do
        r = self.r
        return terrain.to_clip(r.terrain_world, view_proj, out=r._clip[which]), None

    def shade_terrain(self, fb, fragments, vertices, eye, mask):
        r = self.r
        terrain.shade_terrain(fb.color, fragments, r.terrain_world, r.terrain_normal, r.uv,
                              r.normal_map, r.scene.shading, eye, mask)

    def water_vertices(self, fs):
        fi = fs.inputs
        return water.water_vertex(self.r.water_xz, fi.view_proj, fi.t, fs.scene.water)

    def shade_water(self, color, fragments, world, fs):
        s, fi = fs.scene, fs.inputs
        water.shade_water(color, fragments, world, fi.t, self.r.water_textures, s.water, fs.eye,
                          s.terrain, view_proj=fi.view_proj, mirror_view_proj=fi.mirror_view_proj,
                          sky=fs.sky if fs.on("sky") else None)

    def shade_sky(self, color, mask, fs):
        aurora.shade_sky(color, mask, fs.sky)

    def snow(self, color, fs):
        s = fs.scene
        u = snow.SnowUniforms(time=fs.inputs.t, count=s.snow_count, intensity=s.snow_intensity)
        return snow.apply_snow(color, u, method=s.snow, out=fs.out)
