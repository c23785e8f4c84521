"""softgl's frame pipeline for :class:`~softgl.scenes.ColdPlace`: the passes, in order.

One :class:`Renderer` per scene owns the meshes, textures and render
targets, built once and reused for every frame (nothing per frame is
allocated but the returned image).  :meth:`Renderer.render` runs:

0. **coverage**: terrain and water rasterized into the main visibility
   buffer (terrain ids first, water after);
1. **reflection** (needs ``water``): the terrain with the mirrored camera
   (its oblique near plane lies in the water plane, so only what is above
   the water is drawn) into the reflection framebuffer, then the aurora sky
   along the mirrored rays where no terrain was drawn -- both shaded only
   where some water pixel can sample them (the water's pixels dilated by
   the largest ripple offset, :meth:`Renderer.reflection_margin`), which
   leaves every sampled texel exactly as a full render would;
2. **main**: the terrain shaded, the water shaded (sampling the reflection
   framebuffer's colour as a texture), the sky shaded only where nothing
   covers it;
3. **snow**: the paper's post-process over the main framebuffer's colour.

Each pass can be switched off through ``ColdPlace.passes``.

With the sky on, every pixel a pass's target is read at gets written, so
the colour targets are not cleared.  With a still camera (the same view as
the previous frame) the terrain, which does not change with time, is not
rasterized or shaded again: from the second such frame on its coverage and
colours (the mirrored view's in full) are kept and copied in where the frame
needs them (:meth:`Renderer._static_layers`), which gives the same bits as
rendering them afresh, since every kernel's pixels are independent of which
other pixels it shades (``softgl.config.FASTMATH``).
"""

from __future__ import annotations

import time
from collections import namedtuple

import numpy as np

from ..buffers import out_array
from ..framebuffer import Framebuffer
from ..raster import VisibilityBuffer, rasterize, triangle_setup
from ..shaders import aurora, snow, terrain, water
from ..texture import Texture2D
from . import warm
from .masks import copy_where_ids, id_range_mask, stencil_clear

CLEAR = (0.0, 0.0, 0.0, 1.0)

_StaticLayers = namedtuple("_StaticLayers", "tri_id depth color mirror_tri_id mirror_color")


def _aurora_uniforms(cam, t, aspect):
    eye, right, up, fwd = cam.world_basis()
    return aurora.AuroraUniforms(t, eye, right, up, fwd, cam.tan_half_fov, aspect).canonical()


class Renderer:
    """Renders frames of one :class:`~softgl.scenes.ColdPlace`."""

    def __init__(self, scene):
        # With an empty kernel cache, a helper process compiles the late
        # passes' kernels meanwhile (softgl.scenes.warm).
        warm.start_helper()
        self.scene = scene
        w, h = scene.width, scene.height
        self.uv, self.terrain_idx = terrain.grid_uv(scene.terrain_resolution)
        self.water_xz, self.water_idx = water.water_grid(scene.terrain.size, scene.water_resolution)
        self.height = np.ascontiguousarray(scene.height_image, np.float32)
        # The terrain's displaced vertices do not depend on the camera.
        self.terrain_world, self.terrain_normal = terrain.terrain_geometry(
            self.uv, self.height, scene.terrain)
        self.normal_map = Texture2D(scene.normal_image, filter="linear", wrap="repeat")
        self.height_tex = Texture2D(self.height[:, :, None], filter="linear", wrap="clamp_to_edge")
        self.main = Framebuffer(w, h, depth=False)
        self.reflection = Framebuffer(w, h, depth=False)
        self.reflection_tex = self.reflection.color_texture(filter="linear", wrap="clamp_to_edge")
        self.vis = VisibilityBuffer(w, h)
        self.vis_reflection = VisibilityBuffer(w, h)
        # Per-frame geometry arrays, reused (fresh large arrays cost page
        # faults on first touch): clip positions and edge functions of the
        # terrain for the main and the mirrored camera, and of the water.
        n_t = self.terrain_idx.shape[0]
        self._clip = {k: np.empty((self.terrain_world.shape[0], 4), np.float32)
                      for k in ("main", "mirror")}
        self._setup = {k: np.empty((n_t, 9), np.float64) for k in ("main", "mirror")}
        self._water_setup = np.empty((self.water_idx.shape[0], 9), np.float64)
        self._mask_work = (np.empty((h, w), np.uint8), np.empty((h, w), np.uint8))
        self._last_camera = None   # see _static_layers
        self._static = None
        self._sky_mask = np.empty((h, w), np.bool_)
        # Terrain triangles wholly below the lowest the swell reaches: hidden
        # under the water from a camera above it, clipped by the mirrored
        # camera's near plane (see _terrain_triangles).
        self._swell_bound = float(np.abs(water.wave_table(scene.water)[:, 4]).sum())
        top = self.terrain_world[self.terrain_idx][:, :, 1].max(axis=1)
        keep = top >= np.float32(scene.water.level - self._swell_bound)
        self._terrain_idx_dry = np.ascontiguousarray(self.terrain_idx[keep])
        self._tidx = {"main": self.terrain_idx, "mirror": self.terrain_idx}

    # -------------------------------------------------------------- passes
    def _terrain_triangles(self, camera, eye):
        """The terrain triangles each view needs this frame: {"main": ..., "mirror": ...}.

        A triangle whose vertices all lie below ``level - A`` (A bounds the
        swell) can never be seen: the mirrored camera's oblique near plane
        (the plane y = level) clips it whole, and from an eye above
        ``level + A`` over the terrain square (which the water grid covers)
        every ray to it crosses the water surface first, nearer by more than
        the near plane's distance, so the water wins its depth test at every
        pixel.  Leaving such triangles out gives the same visibility buffer
        (ids renumbered within the list) with a third fewer triangles.
        """
        s = self.scene
        half = 0.5 * float(s.terrain.size)
        # A point of the view at distance d from the eye has view depth at
        # least d * cos_max (the frustum's corner angle): the water's hit
        # point, at least (eye.y - level - A) away, is beyond the near plane.
        tan_y = np.tan(np.radians(float(camera.fov_y)) / 2.0)
        cos_max = 1.0 / np.sqrt(1.0 + tan_y * tan_y * (1.0 + (s.width / s.height) ** 2))
        margin = self._swell_bound + float(camera.near) / cos_max + 1e-3
        above = ("water" in s.passes and abs(float(eye[0])) <= half
                 and abs(float(eye[2])) <= half and float(eye[1]) > float(s.water.level) + margin)
        dry = self._terrain_idx_dry
        return {"main": dry if above else self.terrain_idx, "mirror": dry}

    def _terrain(self, vis, view_proj, which):
        pos = terrain.to_clip(self.terrain_world, view_proj, out=self._clip[which])
        rasterize(vis, pos, self._tidx[which])
        return pos, which

    def _shade_terrain(self, fb, vis, geo, eye, mask=None):
        pos, which = geo
        idx = self._tidx[which]
        world, normal = self.terrain_world, self.terrain_normal
        setup = triangle_setup(pos, idx, fb.width, fb.height,
                               out=self._setup[which][:idx.shape[0]])
        terrain.shade_terrain(fb.color, vis.tri_id, 0, setup, idx, world, normal,
                              self.uv, self.normal_map, self.scene.shading, eye, mask)

    def reflection_margin(self):
        """How far (rx, ry) in pixels a water lookup can stray from its own pixel.

        The reflection is sampled at ``gl_FragCoord.xy / resolution + N.xz *
        distortion``; with the swell's steepest slope G, ``|N.xz| <= G /
        sqrt(1 + G^2)``.  One more texel for the bilinear footprint, one for
        rounding.
        """
        s = self.scene
        table = water.wave_table(s.water)
        g = float(np.sum(np.abs(table[:, 4] * table[:, 2]) * np.hypot(table[:, 0], table[:, 1])))
        shift = abs(s.water.distortion) * g / np.sqrt(1.0 + g * g)
        return int(np.ceil(shift * s.width)) + 2, int(np.ceil(shift * s.height)) + 2

    def _static_layers(self, fi, eye, eye_m, use_reflection):
        """The terrain's coverage and colours, kept while the camera stands still.

        Nothing of the terrain depends on time: with the same camera (and so
        the same mirrored camera) as the previous frame, its visibility
        buffer and shaded colours are those of the previous frame.  From the
        second frame of a still camera on, they are rendered once in full
        (the mirrored view unmasked, as a full render would) and copied in
        where needed; any other frame returns None and renders them afresh.
        """
        if "terrain" not in self.scene.passes:
            return None
        key = (np.asarray(fi.view_proj, np.float32).tobytes(),
               np.asarray(fi.mirror_view_proj, np.float32).tobytes(),
               tuple(float(x) for x in eye), tuple(float(x) for x in eye_m), use_reflection)
        last, self._last_camera = self._last_camera, key
        if key != last:
            self._static = None
            return None
        if self._static is not None:
            return self._static
        w, h = self.scene.width, self.scene.height
        vis = VisibilityBuffer(w, h)
        fb = Framebuffer(w, h, depth=False)
        fb.clear(CLEAR, depth=None)
        geo = self._terrain(vis, fi.view_proj, "main")
        self._shade_terrain(fb, vis, geo, eye)
        mirror_tri_id = mirror_color = None
        if use_reflection:
            rvis = VisibilityBuffer(w, h)
            rfb = Framebuffer(w, h, depth=False)
            rfb.clear(CLEAR, depth=None)
            mgeo = self._terrain(rvis, fi.mirror_view_proj, "mirror")
            self._shade_terrain(rfb, rvis, mgeo, eye_m)
            mirror_tri_id, mirror_color = rvis.tri_id, rfb.color
        self._static = _StaticLayers(vis.tri_id, vis.depth, fb.color, mirror_tri_id, mirror_color)
        return self._static

    def render(self, t, timings: dict | None = None, out: np.ndarray | None = None) -> np.ndarray:
        """The frame at time ``t``: (H, W, 4) float32, row 0 at the top.

        ``timings``, if given, receives the seconds each pass took.  ``out``,
        if given, is an (H, W, 4) float32 C-contiguous array the frame is
        written into and returned (reusing one saves the page faults of a
        fresh frame-sized array every frame); otherwise a new array.
        """
        s = self.scene
        if out is not None:
            out = out_array(out, (s.height, s.width, 4), np.float32, "render")
        fi = s.frame_inputs(t)
        passes = s.passes
        aspect = s.width / s.height
        clock = time.perf_counter
        t0 = clock()
        fb, vis = self.main, self.vis
        eye = fi.camera.world_basis()[0]
        eye_m = fi.mirror.world_basis()[0]
        self._tidx = self._terrain_triangles(fi.camera, eye)
        n_terrain = self._tidx["main"].shape[0]
        n_mirror = self._tidx["mirror"].shape[0]
        use_reflection = "reflection" in passes and "water" in passes
        static = self._static_layers(fi, eye, eye_m, use_reflection)

        # Main-pass coverage first: terrain then water into one visibility
        # buffer.  The water's pixels tell the reflection pass where it is read.
        geo = None
        if static is not None:
            np.copyto(vis.tri_id, static.tri_id)
            np.copyto(vis.depth, static.depth)
        else:
            vis.clear()
            if "terrain" in passes:
                geo = self._terrain(vis, fi.view_proj, "main")
        if "water" in passes:
            wpos, wworld = water.water_vertex(self.water_xz, fi.view_proj, fi.t, s.water)
            n_water = self.water_idx.shape[0]
            rasterize(vis, wpos, self.water_idx, id_base=n_terrain)
        t1 = clock()

        # 1. The reflection pass, shaded only where the water will sample it.
        # With the sky on, every such pixel is written (terrain or sky), so
        # the target needs no clear; the others are never read.
        if not (use_reflection and "sky" in passes):
            self.reflection.clear(CLEAR, depth=None)
        if use_reflection:
            rx, ry = self.reflection_margin()
            needed = id_range_mask(vis.tri_id, n_terrain, n_terrain + n_water, rx, ry,
                                   work=self._mask_work)
            if static is not None:
                mirror_ids = static.mirror_tri_id
                copy_where_ids(self.reflection.color, static.mirror_color, mirror_ids, 0,
                               n_mirror, needed)
            else:
                rvis = self.vis_reflection
                # Depth 0 (the near plane) where no water looks: every fragment
                # there fails the depth test, and the rasterizer's per-tile
                # early-z skips the tiles that lie wholly outside, as a stencil would.
                stencil_clear(rvis, needed)
                if "terrain" in passes:
                    mgeo = self._terrain(rvis, fi.mirror_view_proj, "mirror")
                    self._shade_terrain(self.reflection, rvis, mgeo, eye_m, needed)
                mirror_ids = rvis.tri_id
            if "sky" in passes:
                sky = np.less(mirror_ids, 0, out=self._sky_mask)
                np.logical_and(sky, needed, out=sky)
                aurora.shade_sky(self.reflection.color, sky,
                                 _aurora_uniforms(fi.mirror, fi.t, aspect))
        t2 = clock()

        # 2. The main pass's shading: terrain, water (reading the reflection),
        # sky.  With the sky on every pixel is written: no clear.
        if "sky" not in passes:
            fb.clear(CLEAR, depth=None)
        if static is not None:
            copy_where_ids(fb.color, static.color, vis.tri_id, 0, n_terrain)
        elif geo is not None:
            self._shade_terrain(fb, vis, geo, eye)
        t3 = clock()
        if "water" in passes:
            wsetup = triangle_setup(wpos, self.water_idx, fb.width, fb.height, out=self._water_setup)
            water.shade_water(fb.color, vis.tri_id, n_terrain, wsetup, self.water_idx, wworld,
                              fi.t, self.reflection_tex, self.height_tex, s.water, eye, s.terrain)
        t4 = clock()
        if "sky" in passes:
            aurora.shade_sky(fb.color, np.less(vis.tri_id, 0, out=self._sky_mask),
                             _aurora_uniforms(fi.camera, fi.t, aspect))
        t5 = clock()

        # 3. Snow over the main framebuffer's colour.
        if "snow" in passes:
            u = snow.SnowUniforms(time=fi.t, count=s.snow_count, intensity=s.snow_intensity)
            frame = snow.apply_snow(fb.color, u, method=s.snow, out=out)
        elif out is not None:
            np.copyto(out, fb.color)
            frame = out
        else:
            frame = fb.color.copy()
        t6 = clock()
        if timings is not None:
            timings.update(raster=t1 - t0, reflection=t2 - t1, terrain=t3 - t2, water=t4 - t3,
                           sky=t5 - t4, snow=t6 - t5, frame=t6 - t0)
        return frame


def render_frame(t=1.5, size=(1280, 720), scene=None, *, channels=3, **scene_options):
    """Render one frame of "A Really Cold Place": (H, W, 3) float32 (or 4 with ``channels=4``).

    ``scene`` is a :class:`~softgl.scenes.ColdPlace` (its size is replaced
    by ``size``); otherwise one is made from ``scene_options``.
    """
    from .cold_place import ColdPlace

    if channels not in (3, 4):
        raise ValueError(f"channels must be 3 or 4, got {channels!r}")
    w, h = size
    if scene is None:
        scene = ColdPlace(width=w, height=h, **scene_options)
    elif (scene.width, scene.height) != (w, h):
        scene = scene.with_size(w, h)
    frame = Renderer(scene).render(t)
    return np.ascontiguousarray(frame[..., :channels])


def warm_up():
    """Compile (or load from the disk cache) every kernel a frame uses."""
    from .cold_place import ColdPlace

    for method in ("fast", "reference"):
        Renderer(ColdPlace(width=32, height=18, terrain_resolution=8, water_resolution=4,
                           snow=method)).render(0.0)
