"""softgl's frame pipeline for :class:`~softgl.scenes.ColdPlace`: the renderer that runs the passes.

One :class:`Renderer` per scene owns the meshes, textures and render
targets, built once and reused for every frame (nothing per frame is
allocated but the returned image).  :meth:`Renderer.render` runs the
passes of :data:`softgl.scenes.passes.FRAME` in order over one
:class:`~softgl.scenes.passes.FrameState` and times each; what each pass
does is in :mod:`softgl.scenes.passes`.  With the sky on, every pixel of
the main target gets written, so it is not cleared.
"""

from __future__ import annotations

import threading
import time
from collections import namedtuple

import numpy as np

from ..buffers import out_array
from ..framebuffer import Framebuffer
from ..raster import MeshFragments, VisibilityBuffer, rasterize
from ..shaders import terrain, water
from ..texture import Texture2D
from . import warm
from .passes import CLEAR, FRAME, FrameState, run_timed
from .stages import PortStages


_StaticLayers = namedtuple("_StaticLayers", "tri_id depth color mirror beyond")


class Renderer:
    """Renders frames of one :class:`~softgl.scenes.ColdPlace`.

    A renderer may be shared between threads: :meth:`render` holds a lock
    (its targets and work arrays are reused from frame to frame), so calls
    from several threads run one after another and each returns the frame
    a lone call would.  For frames in parallel, use one renderer per thread
    or process.  The passes reach the shaders through ``stages``
    (:mod:`softgl.scenes.stages`): the hand ports, or for a scene with
    ``shaders="glsl"`` the compiled GLSL originals (``Renderer(scene)`` is
    then a :class:`~softgl.scenes.glsl_frame.GLSLRenderer`).
    """

    stages_class = PortStages

    def __new__(cls, scene):
        if cls is Renderer and getattr(scene, "shaders", "ports") == "glsl":
            from .glsl_frame import GLSLRenderer

            cls = GLSLRenderer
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
        self.main = Framebuffer(w, h, depth=False)
        self.reflection = Framebuffer(w, h, depth=False)
        self.refraction = Framebuffer(w, h, depth=False)
        self.water_textures = water.WaterTextures(
            self.reflection.color_texture(filter="linear", wrap="clamp_to_edge"),
            self.refraction.color_texture(filter="linear", wrap="clamp_to_edge"),
            Texture2D(self.height[:, :, None], filter="linear", wrap="clamp_to_edge"))
        self.targets = {"reflection": self.reflection, "refraction": self.refraction}
        self.vis = VisibilityBuffer(w, h)
        self.target_vis = {name: VisibilityBuffer(w, h) for name in self.targets}
        self.passes = FRAME
        self._rasterize = rasterize     # the one rasterizer entry (warm.py stands in for it)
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
        self.stages = self.stages_class(self)

    # ------------------------------------------------- what the passes share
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

    def _terrain(self, vis, view_proj, which, idx):
        """The terrain's triangles ``idx`` of view ``which`` rasterized into ``vis``."""
        pos, verts = self.stages.terrain_vertices(view_proj, which, idx)
        self._rasterize(vis, pos, idx)
        return pos, idx, which, verts

    def _shade_terrain(self, fb, vis, geo, eye, mask=None):
        """The terrain of ``geo`` (from :meth:`_terrain`) shaded into ``fb`` where ``vis`` has it."""
        pos, idx, which, verts = geo
        frags = MeshFragments.of(vis, pos, idx, setup_out=self._setup[which][:idx.shape[0]])
        self.stages.shade_terrain(fb, frags, verts, eye, mask)

    def reflection_margin(self):
        """How far (rx, ry) in pixels a water lookup can stray from its own pixel.

        The reflection and refraction targets are read at most
        ``WaterParams.max_offset`` (in uv) from the fragment's own pixel;
        one more texel for the bilinear footprint, one for rounding.
        """
        s = self.scene
        shift = abs(float(s.water.max_offset))
        return int(np.ceil(shift * s.width)) + 2, int(np.ceil(shift * s.height)) + 2

    def _static_layers(self, fi, eye, eye_m, triangles):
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
        geo = self._terrain(vis, fi.view_proj, "main", triangles["main"])
        self._shade_terrain(fb, vis, geo, eye)
        targets = []
        for name, vp, which, e in (("reflection", fi.mirror_view_proj, "mirror", eye_m),
                                   ("refraction", fi.refraction_view_proj, "beyond", eye)):
            if "water" not in passes or name not in passes:
                targets.append(None)
                continue
            tfb = Framebuffer(w, h, depth=False)       # zeros: alpha 0 where no terrain
            tvis = VisibilityBuffer(w, h)
            self._shade_terrain(tfb, tvis, self._terrain(tvis, vp, which, triangles[which]), e)
            targets.append(tfb.color)
        self._static = _StaticLayers(vis.tri_id, vis.depth, fb.color, *targets)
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
        with self._lock:
            return self._render(fi, timings, out)

    def _render(self, fi, timings, out):
        fs = FrameState(self, fi, out)
        run_timed([(p.name, lambda p=p: p.run(fs)) for p in self.passes if p.runs(self.scene)],
                  timings, time.perf_counter)
        return fs.frame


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
