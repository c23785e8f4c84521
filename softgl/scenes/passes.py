"""The passes of one frame of :class:`~softgl.scenes.ColdPlace`, in order, and the state they share.

:data:`FRAME` is the one list of the frame's passes.  The renderer runs
and times it (:meth:`softgl.scenes.pipeline.Renderer.render`); the scene's
``passes`` switches (:data:`softgl.scenes.PASSES`, the CLI's ``--passes``),
the timing keys of ``softgl bench`` and the benchmarks, the cold-cache
helper (:mod:`softgl.scenes.warm`) and the two other renderers of the same
frame (:mod:`softgl.scenes.glsl_frame`, :mod:`softgl.reference.scene`) all
read it.  A pass has a ``name`` (its timing key), ``switch`` (whether
``ColdPlace.passes`` names it: the coverage and post passes are not
switches, they run when something needs them), ``reads`` and ``writes``
(the buffers of :class:`FrameState` it takes from earlier passes and
leaves for later ones) and ``run(state)``.  ``runs(scene)`` says whether
it runs at all for a scene (and so gets a timing); a pass that runs with
its switch off still leaves its buffers as later passes expect them (the
water's targets cleared, for instance).  A pass reaches the shaders only
through the renderer's ``stages`` (:mod:`softgl.scenes.stages`: the hand
ports, or the compiled GLSL originals).

The passes, in frame order:

* **raster**: terrain and water rasterized into the main visibility buffer
  (terrain ids first, water after); the water's pixels, dilated by the
  largest lookup offset (:meth:`~softgl.scenes.pipeline.Renderer.reflection_margin`),
  become the mask of what the water can read;
* **reflection**, **refraction**: the terrain of the mirrored camera (its
  oblique near plane in the water plane, keeping the eye's side) and of
  the terrain beyond the water (the camera's near plane at the swell's
  crests, troughs from below) into the water's two targets, rgb
  premultiplied by coverage and alpha the coverage, shaded only inside the
  mask, which leaves every texel the water reads as a full render would;
* **terrain**, **water**, **sky**: the main pass's shading: the terrain,
  the water (reading both targets along its reflected and refracted rays,
  and the aurora along the rays that miss the terrain), the sky only where
  nothing covers it;
* **snow**: the paper's post-process over the main framebuffer's colour;
* **post** (``ColdPlace.post``): the user's own passes, in order, each
  reading the frame so far as a texture (:mod:`softgl.scenes.post`).

A still camera (the same view as the previous frame) keeps the terrain's
coverage, colours and the two targets from the second such frame on
(:meth:`~softgl.scenes.pipeline.Renderer._static_layers`); the passes copy
them in instead of drawing, which gives the same bits, since every
kernel's pixels are independent of which other pixels it shades.
"""

from __future__ import annotations

import numpy as np

from ..raster import MeshFragments
from ..shaders import aurora
from .masks import copy_where_ids, id_range_mask, stencil_clear
from .post import run_post

CLEAR = (0.0, 0.0, 0.0, 1.0)

#: What every pass may read without an earlier pass writing it.
INPUTS = ("frame inputs", "meshes", "textures")


def sky_uniforms(cam, t, aspect, style):
    """The aurora's uniforms for camera ``cam`` at time ``t``."""
    eye, right, up, fwd = cam.world_basis()
    return aurora.AuroraUniforms(t, eye, right, up, fwd, cam.tan_half_fov, aspect,
                                 style).canonical()


class FrameState:
    """What the passes of one frame share: its inputs and what each pass leaves for the next.

    ``renderer`` owns the meshes, textures and render targets (built once
    per scene); this object holds everything that belongs to one frame.
    """

    def __init__(self, renderer, inputs, out=None):
        self.renderer = renderer
        self.scene = renderer.scene
        self.inputs = inputs                    # ColdPlace.frame_inputs(t)
        self.out = out                          # the caller's frame array, or None
        self.eye = inputs.camera.world_basis()[0]
        self.eye_mirror = inputs.mirror.world_basis()[0]
        self.triangles = None                   # terrain triangles per view (raster)
        self.n_terrain = 0                      # terrain ids in the main buffer: [0, n_terrain)
        self.static = None                      # the still camera's kept layers, or None
        self.terrain_clip = None                # (clip positions, triangles, view, vertex
        #                                         outputs) of the main view
        self.water_clip = self.water_verts = None     # the water's clip positions, vertex outputs
        self.water_mask = None                  # where the water can read its targets
        self.frame = None                       # the frame so far (snow on)
        self._sky = None

    def on(self, *names):
        """Whether every one of the scene's switches ``names`` is on."""
        return self.scene.passes_on(*names)

    @property
    def sky(self):
        """The aurora's uniforms for the main camera (the sky pass and the water's missed rays)."""
        if self._sky is None:
            s, fi = self.scene, self.inputs
            self._sky = sky_uniforms(fi.camera, fi.t, s.width / s.height, s.sky)
        return self._sky


class Pass:
    """One pass of the frame (see the module's docstring)."""

    name = ""
    switch = True
    reads: tuple = ()
    writes: tuple = ()

    def runs(self, scene) -> bool:
        return True

    def run(self, fs: FrameState) -> None:   # pragma: no cover - every pass overrides it
        raise NotImplementedError

    def __repr__(self):
        return f"<pass {self.name}>"


class Coverage(Pass):
    name = "raster"
    switch = False
    writes = ("visibility", "water mask")

    def run(self, fs):
        r, fi = fs.renderer, fs.inputs
        fs.triangles = r._terrain_triangles(fi.camera, fs.eye, fi.under)
        fs.n_terrain = fs.triangles["main"].shape[0]
        fs.static = r._static_layers(fi, fs.eye, fs.eye_mirror, fs.triangles)
        vis = r.vis
        if fs.static is not None:
            np.copyto(vis.tri_id, fs.static.tri_id)
            np.copyto(vis.depth, fs.static.depth)
        else:
            vis.clear()
            if fs.on("terrain"):
                fs.terrain_clip = r._terrain(vis, fi.view_proj, "main", fs.triangles["main"])
        if fs.on("water"):
            fs.water_clip, fs.water_verts = r.stages.water_vertices(fs)
            r._rasterize(vis, fs.water_clip, r.water_idx, id_base=fs.n_terrain)
            rx, ry = r.reflection_margin()
            fs.water_mask = id_range_mask(vis.tri_id, fs.n_terrain,
                                          fs.n_terrain + r.water_idx.shape[0], rx, ry,
                                          work=r._mask_work)


class WaterTarget(Pass):
    """The reflection or refraction target: the terrain of one view inside the water's mask.

    Rgb premultiplied by coverage, alpha the coverage (0 where no terrain
    was drawn), so the water blends what it reads there with the sky or
    the deep water.
    """

    reads = ("water mask",)

    def __init__(self, name, view):
        self.name = name
        self.view = view                       # "mirror" or "beyond"
        self.writes = (name,)

    def run(self, fs):
        r, fi = fs.renderer, fs.inputs
        fb, vis = r.targets[self.name], r.target_vis[self.name]
        if self.view == "mirror":
            view_proj, eye = fi.mirror_view_proj, fs.eye_mirror
        else:
            view_proj, eye = fi.refraction_view_proj, fs.eye
        on = fs.water_mask is not None and fs.on(self.name)
        kept = None if fs.static is None else getattr(fs.static, self.view)
        if on and kept is not None:
            np.copyto(fb.color, kept)
            return
        fb.color.fill(0.0)
        if not on or not fs.on("terrain"):
            return
        # Depth 0 (the near plane) where no water looks: every fragment
        # there fails the depth test, and the rasterizer's per-tile
        # early-z skips the tiles that lie wholly outside, as a stencil would.
        stencil_clear(vis, fs.water_mask)
        geo = r._terrain(vis, view_proj, self.view, fs.triangles[self.view])
        r._shade_terrain(fb, vis, geo, eye, fs.water_mask)


class TerrainShading(Pass):
    name = "terrain"
    reads = ("visibility",)
    writes = ("colour",)

    def run(self, fs):
        r = fs.renderer
        fb, vis = r.main, r.vis
        # With the sky on every pixel of the main target is written: no clear.
        if not fs.on("sky"):
            fb.clear(CLEAR, depth=None)
        if fs.static is not None:
            copy_where_ids(fb.color, fs.static.color, vis.tri_id, 0, fs.n_terrain)
        elif fs.terrain_clip is not None:
            r._shade_terrain(fb, vis, fs.terrain_clip, fs.eye)


class WaterShading(Pass):
    name = "water"
    reads = ("visibility", "reflection", "refraction")
    writes = ("colour",)

    def run(self, fs):
        if not fs.on("water"):
            return
        r = fs.renderer
        frags = MeshFragments.of(r.vis, fs.water_clip, r.water_idx, fs.n_terrain,
                                 setup_out=r._water_setup)
        r.stages.shade_water(r.main.color, frags, fs.water_verts, fs)


class Sky(Pass):
    name = "sky"
    reads = ("visibility",)
    writes = ("colour",)

    def run(self, fs):
        if fs.on("sky"):
            r = fs.renderer
            r.stages.shade_sky(r.main.color, np.less(r.vis.tri_id, 0, out=r._sky_mask), fs)


class Snow(Pass):
    name = "snow"
    reads = ("colour",)
    writes = ("frame",)

    def run(self, fs):
        color, out = fs.renderer.main.color, fs.out
        if fs.on("snow"):
            fs.frame = fs.renderer.stages.snow(color, fs)
        elif out is not None:
            np.copyto(out, color)
            fs.frame = out
        else:
            fs.frame = color.copy()


class Post(Pass):
    name = "post"
    switch = False
    reads = ("frame",)
    writes = ("frame",)

    def runs(self, scene):
        return bool(scene.post)

    def run(self, fs):
        fs.frame = run_post(fs.scene.post, fs.frame, fs.inputs.t, fs.out)


#: The frame's passes, in the order they run.
FRAME = (Coverage(), WaterTarget("reflection", "mirror"), WaterTarget("refraction", "beyond"),
         TerrainShading(), WaterShading(), Sky(), Snow(), Post())

#: The passes ``ColdPlace.passes`` (and ``--passes``) can switch, in frame order.
SWITCHES = tuple(p.name for p in FRAME if p.switch)

#: Every key a renderer's ``timings`` can hold, in frame order ("frame": the whole frame).
TIMING_KEYS = tuple(p.name for p in FRAME) + ("frame",)


def run_passes(scene, steps, timings):
    """Run a renderer's ``steps`` ({pass name: thunk}) in the order of :data:`FRAME`.

    A renderer that draws the frame another way (the compiled GLSL
    originals, llvmpipe) names its steps after the passes they stand for;
    a pass it has no step for (llvmpipe rasterizes inside its draws) or
    that does not run for ``scene`` is left out.  Timings as :func:`run_timed`.
    """
    import time

    unknown = sorted(set(steps) - {p.name for p in FRAME})
    if unknown:
        raise ValueError(f"no pass named {unknown[0]!r}; the passes are "
                         f"{', '.join(p.name for p in FRAME)}")
    run_timed([(p.name, steps[p.name]) for p in FRAME if p.name in steps and p.runs(scene)],
              timings, time.perf_counter)


def run_timed(steps, timings, clock):
    """Run ``steps`` ((name, thunk) pairs) in order; ``timings[name]`` gets each one's seconds.

    ``timings["frame"]`` gets their sum.  ``timings`` may be None.
    """
    t0 = t = clock()
    stamps = {}
    for name, step in steps:
        step()
        now = clock()
        stamps[name] = now - t
        t = now
    if timings is not None:
        timings.update(stamps, frame=t - t0)
