"""softgl's frame pipeline for :class:`~softgl.scenes.ColdPlace`: the passes, in order.

One :class:`Renderer` per scene owns the meshes, textures and render
targets, built once and reused for every frame (nothing per frame is
allocated but the returned image).  :meth:`Renderer.render` runs:

0. **coverage**: terrain and water rasterized into the main visibility
   buffer (terrain ids first, water after);
1. **reflection** (needs ``water``): the terrain with the mirrored camera
   (its oblique near plane lies in the water plane and keeps the eye's side)
   into the reflection framebuffer, alpha the coverage;
2. **refraction** (needs ``water``): the terrain beyond the water (the lake
   bed from an eye above it) with the camera's near plane at the swell's
   crests (troughs from below), into the refraction framebuffer, alpha the coverage.  Both are
   shaded only where some water pixel can read them (the water's pixels
   dilated by the largest lookup offset, :meth:`Renderer.reflection_margin`),
   which leaves every texel read exactly as a full render would;
3. **main**: the terrain shaded, the water shaded (reading both targets
   along its reflected and refracted rays, and the aurora along the rays
   that miss the terrain), the sky shaded only where nothing covers it;
4. **snow**: the paper's post-process over the main framebuffer's colour;
5. **post** (``ColdPlace.post``): the user's own passes, in order, each
   reading the frame so far as a texture (:mod:`softgl.scenes.post`).

Each pass can be switched off through ``ColdPlace.passes``.

With the sky on, every pixel of the main target gets written, so it is not
cleared.  With a still camera (the same view as the previous frame) the
terrain, which does not change with time, is not rasterized or shaded
again: from the second such frame on the main view's coverage and colours
and the two targets (in full) are kept and copied in
(:meth:`Renderer._static_layers`), which gives the same
bits as rendering them afresh, since every kernel's pixels are independent
of which other pixels it shades (``softgl.config.FASTMATH``).
"""

from __future__ import annotations

import threading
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
from .post import run_post

CLEAR = (0.0, 0.0, 0.0, 1.0)

_StaticLayers = namedtuple("_StaticLayers", "tri_id depth color mirror beyond")


def _aurora_uniforms(cam, t, aspect, style):
    eye, right, up, fwd = cam.world_basis()
    return aurora.AuroraUniforms(t, eye, right, up, fwd, cam.tan_half_fov, aspect,
                                 style).canonical()


class Renderer:
    """Renders frames of one :class:`~softgl.scenes.ColdPlace`.

    A renderer may be shared between threads: :meth:`render` holds a lock
    (its targets and work arrays are reused from frame to frame), so calls
    from several threads run one after another and each returns the frame
    a lone call would.  For frames in parallel, use one renderer per thread
    or process.  For a scene with ``shaders="glsl"`` it returns a
    :class:`~softgl.scenes.glsl_frame.GLSLRenderer`, which renders the same
    frame from the compiled GLSL originals.
    """

    def __new__(cls, scene):
        # a scene drawn from its GLSL originals has its own renderer (same interface)
        if cls is Renderer and getattr(scene, "shaders", "ports") == "glsl":
            from .glsl_frame import GLSLRenderer

            return GLSLRenderer(scene)
        return super().__new__(cls)

    def __init__(self, scene):
        # With an empty kernel cache, a helper process compiles the late
        # passes' kernels meanwhile (softgl.scenes.warm).
        warm.start_helper()
        self.scene = scene
        self._lock = threading.Lock()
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
        self.refraction = Framebuffer(w, h, depth=False)
        self.reflection_tex = self.reflection.color_texture(filter="linear", wrap="clamp_to_edge")
        self.refraction_tex = self.refraction.color_texture(filter="linear", wrap="clamp_to_edge")
        self.vis = VisibilityBuffer(w, h)
        self.vis_reflection = VisibilityBuffer(w, h)
        self.vis_refraction = VisibilityBuffer(w, h)
        # Per-frame geometry arrays, reused (fresh large arrays cost page
        # faults on first touch): clip positions and edge functions of the
        # terrain for each view, and of the water.
        n_t = self.terrain_idx.shape[0]
        views = ("main", "mirror", "beyond")
        self._clip = {k: np.empty((self.terrain_world.shape[0], 4), np.float32) for k in views}
        self._setup = {k: np.empty((n_t, 9), np.float64) for k in views}
        self._water_setup = np.empty((self.water_idx.shape[0], 9), np.float64)
        self._mask_work = (np.empty((h, w), np.uint8), np.empty((h, w), np.uint8))
        self._last_camera = None   # see _static_layers
        self._static = None
        self._sky_mask = np.empty((h, w), np.bool_)
        # Terrain triangles wholly below the lowest the swell reaches, and
        # those wholly above the highest: each view needs only one side of
        # the water (see _terrain_triangles).
        self._swell_bound = water.swell_bound(scene.water)
        tri_y = self.terrain_world[self.terrain_idx][:, :, 1]
        level = np.float32(scene.water.level)
        keep = tri_y.max(axis=1) >= level - np.float32(self._swell_bound)
        self._terrain_idx_dry = np.ascontiguousarray(self.terrain_idx[keep])
        keep = tri_y.min(axis=1) <= level + np.float32(self._swell_bound)
        self._terrain_idx_wet = np.ascontiguousarray(self.terrain_idx[keep])
        self._tidx = {k: self.terrain_idx for k in views}

    # -------------------------------------------------------------- passes
    def _terrain_triangles(self, camera, eye, under):
        """The terrain triangles each view needs this frame: {"main", "mirror", "beyond"}.

        The mirrored view shows the eye's side of the water and the
        refraction view the far side; their oblique near planes lie in the
        plane y = level (the refraction view's at level + A, or level - A
        from below, A the swell's bound), so a triangle wholly on the other
        side beyond A is clipped whole and can be left out.  For
        the main view, a triangle wholly below ``level - A`` can never be
        seen from an eye above ``level + A`` over the terrain square (which
        the water grid covers): every ray to it crosses the water surface
        first, nearer by more than the near plane's distance, so the water
        wins its depth test at every pixel.  Leaving such triangles out
        gives the same visibility buffers (ids renumbered within the list).
        """
        s = self.scene
        half = 0.5 * float(s.terrain.size)
        tan_y = np.tan(np.radians(float(camera.fov_y)) / 2.0)
        cos_max = 1.0 / np.sqrt(1.0 + tan_y * tan_y * (1.0 + (s.width / s.height) ** 2))
        margin = self._swell_bound + float(camera.near) / cos_max + 1e-3
        above = ("water" in s.passes and abs(float(eye[0])) <= half
                 and abs(float(eye[2])) <= half and float(eye[1]) > float(s.water.level) + margin)
        dry, wet = self._terrain_idx_dry, self._terrain_idx_wet
        level = float(s.water.level)
        if abs(float(eye[1]) - level) <= 1e-6 * max(1.0, abs(level)):
            # an eye in the plane: the views get no oblique near plane (Camera.projection)
            dry = wet = self.terrain_idx
        return {"main": dry if above else self.terrain_idx,
                "mirror": wet if under else dry, "beyond": dry if under else wet}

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

        The reflection and refraction targets are read at most
        ``WaterParams.max_offset`` (in uv) from the fragment's own pixel;
        one more texel for the bilinear footprint, one for rounding.
        """
        s = self.scene
        shift = abs(float(s.water.max_offset))
        return int(np.ceil(shift * s.width)) + 2, int(np.ceil(shift * s.height)) + 2

    def _static_layers(self, fi, eye, eye_m):
        """The terrain's coverage and colours, kept while the camera stands still.

        Nothing of the terrain depends on time: with the same camera as the
        previous frame (and so the same mirrored and refraction views), the
        main view's visibility buffer and shaded colours, and the reflection
        and refraction targets, are those of the previous frame.  From the
        second frame of a still camera on, they are rendered once (the two
        targets in full, unmasked) and copied in; any other frame returns
        None and renders them afresh.
        """
        passes = self.scene.passes
        if "terrain" not in passes:
            return None
        key = (np.asarray(fi.view_proj, np.float64).tobytes(),
               np.asarray(fi.mirror_view_proj, np.float64).tobytes(),
               np.asarray(fi.refraction_view_proj, np.float64).tobytes(),
               tuple(float(x) for x in eye), tuple(float(x) for x in eye_m))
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
        targets = []
        for name, vp, which, e in (("reflection", fi.mirror_view_proj, "mirror", eye_m),
                                   ("refraction", fi.refraction_view_proj, "beyond", eye)):
            if "water" not in passes or name not in passes:
                targets.append(None)
                continue
            tfb = Framebuffer(w, h, depth=False)       # zeros: alpha 0 where no terrain
            tvis = VisibilityBuffer(w, h)
            self._shade_terrain(tfb, tvis, self._terrain(tvis, vp, which), e)
            targets.append(tfb.color)
        self._static = _StaticLayers(vis.tri_id, vis.depth, fb.color, *targets)
        return self._static

    def _beside_water(self, fb, vis, view_proj, which, eye, needed, on, kept):
        """One of the water's input targets: the terrain of one view where ``needed``.

        Rgb premultiplied by coverage, alpha the coverage (0 where no terrain
        was drawn), so the water blends what it reads there with the sky or
        the deep water.  ``kept``: the still camera's full render of it.
        """
        if on and kept is not None:
            np.copyto(fb.color, kept)
            return
        fb.color.fill(0.0)
        if not on or "terrain" not in self.scene.passes:
            return
        # Depth 0 (the near plane) where no water looks: every fragment
        # there fails the depth test, and the rasterizer's per-tile
        # early-z skips the tiles that lie wholly outside, as a stencil would.
        stencil_clear(vis, needed)
        geo = self._terrain(vis, view_proj, which)
        self._shade_terrain(fb, vis, geo, eye, needed)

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
        with self._lock:
            return self._render(fi, timings, out)

    def _render(self, fi, timings, out):
        s = self.scene
        passes = s.passes
        aspect = s.width / s.height
        clock = time.perf_counter
        t0 = clock()
        fb, vis = self.main, self.vis
        eye = fi.camera.world_basis()[0]
        eye_m = fi.mirror.world_basis()[0]
        self._tidx = self._terrain_triangles(fi.camera, eye, fi.under)
        n_terrain = self._tidx["main"].shape[0]
        static = self._static_layers(fi, eye, eye_m)

        # Main-pass coverage first: terrain then water into one visibility
        # buffer.  The water's pixels tell the other passes where it reads.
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

        # 1. The reflection and refraction targets, shaded only where the
        # water reads them.
        needed = None
        if "water" in passes:
            rx, ry = self.reflection_margin()
            needed = id_range_mask(vis.tri_id, n_terrain, n_terrain + n_water, rx, ry,
                                   work=self._mask_work)
        self._beside_water(self.reflection, self.vis_reflection, fi.mirror_view_proj, "mirror",
                           eye_m, needed, needed is not None and "reflection" in passes,
                           None if static is None else static.mirror)
        t2 = clock()
        self._beside_water(self.refraction, self.vis_refraction, fi.refraction_view_proj,
                           "beyond", eye, needed, needed is not None and "refraction" in passes,
                           None if static is None else static.beyond)
        t3 = clock()

        # 2. The main pass's shading: terrain, water (reading both targets),
        # sky.  With the sky on every pixel is written: no clear.
        if "sky" not in passes:
            fb.clear(CLEAR, depth=None)
        if static is not None:
            copy_where_ids(fb.color, static.color, vis.tri_id, 0, n_terrain)
        elif geo is not None:
            self._shade_terrain(fb, vis, geo, eye)
        t4 = clock()
        sky_u = _aurora_uniforms(fi.camera, fi.t, aspect, s.sky)
        if "water" in passes:
            wsetup = triangle_setup(wpos, self.water_idx, fb.width, fb.height, out=self._water_setup)
            water.shade_water(fb.color, vis.tri_id, n_terrain, wsetup, self.water_idx, wworld,
                              fi.t, self.reflection_tex, self.refraction_tex, self.height_tex,
                              s.water, eye, s.terrain, view_proj=fi.view_proj,
                              mirror_view_proj=fi.mirror_view_proj,
                              sky=sky_u if "sky" in passes else None)
        t5 = clock()
        if "sky" in passes:
            aurora.shade_sky(fb.color, np.less(vis.tri_id, 0, out=self._sky_mask), sky_u)
        t6 = clock()

        # 3. Snow over the main framebuffer's colour.
        if "snow" in passes:
            u = snow.SnowUniforms(time=fi.t, count=s.snow_count, intensity=s.snow_intensity)
            frame = snow.apply_snow(fb.color, u, method=s.snow, out=out)
        elif out is not None:
            np.copyto(out, fb.color)
            frame = out
        else:
            frame = fb.color.copy()
        t7 = clock()
        if s.post:
            frame = run_post(s.post, frame, fi.t, out)
        t8 = clock()
        if timings is not None:
            timings.update(raster=t1 - t0, reflection=t2 - t1, refraction=t3 - t2,
                           terrain=t4 - t3, water=t5 - t4, sky=t6 - t5, snow=t7 - t6,
                           frame=t8 - t0)
            if s.post:
                timings["post"] = t8 - t7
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
