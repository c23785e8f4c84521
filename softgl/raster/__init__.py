"""The rasterizer: clip-space triangles to pixels, and the shading paths on top.

Pipeline (each stage its own module, as llvmpipe splits setup / scene / rast)::

    vertex stage (yours)      pos_clip (N, 4) float32, varyings (N, V) float32
      -> setup.py             outcodes, homogeneous clipping (six frustum
                              planes), perspective divide, viewport, fixed-point
                              snap, facing and culling, edge equations with the
                              fill rule, depth plane   -> "pieces"
      -> binning.py           pieces into 64x64 screen tiles (CSR arrays)
      -> tile.py              prange over tiles: exact early-z reject per tile,
                              exact int64 row spans, vectorised float32 depth
                              test, write the visibility buffer
      -> spans.py             a row's pixels of one mesh, a run at a time
      -> interp.py / your     perspective-correct barycentrics recomputed per
         fragment kernel      pixel from the triangle's homogeneous edge
                              functions; interpolate varyings; shade

The choice: a **visibility buffer** (deferred shading).  :func:`rasterize`
never sees a shader.  It writes, per pixel, the id of the nearest triangle
and its depth into a :class:`VisibilityBuffer`; each scene shader is then a
module-level, fixed-signature, disk-cached kernel that shades only the
pixels whose id falls in its mesh's range (``id_base`` separates meshes:
terrain, then water, into one buffer), once per pixel, with no overdraw,
and with analytic derivatives for mipmapping from :func:`triangle_setup`.
This keeps the raster kernel generic and cached, and makes the expensive
part (shading) proportional to the visible pixels.  Forward shading with
blending (:func:`draw`) and full-screen passes (:func:`shade_fullscreen`)
sit on the same setup and bins for passes that need them.

Conventions (the ones in ``docs/conventions.md``, made precise here):

* Clip space is GL's; ``x_ndc = x / w``; the viewport is the whole target:
  ``x_win = (x_ndc + 1) W / 2``, ``y_win = (y_ndc + 1) H / 2`` with **y up**
  (GL window coordinates), ``z_win = (z_ndc + 1) / 2``.  Array row ``r`` is
  window row ``H - 1 - r``: the only place the two origins meet.
* Pixel centres are at half-integers: array pixel (r, c) has
  ``gl_FragCoord.xy = (c + 0.5, H - r - 0.5)``.
* Vertices are snapped to 1/256 pixel (``config.SUBPIXEL_BITS``); edge
  functions are exact int64, so triangles that share an edge are watertight:
  no pixel drawn twice, none missed.
* Fill rule: a pixel centre on an edge belongs to the triangle if the edge
  is a left edge, or a horizontal edge with the triangle above it in window
  coordinates (y up) — the rule Mesa's llvmpipe applies to GL framebuffers
  (D3D's top-left rule with y counted from GL's bottom row); coverage agrees
  with llvmpipe pixel for pixel.
* Front faces are counter-clockwise in window coordinates (y up);
  ``cull_back=True`` drops clockwise ones (:func:`draw` also takes GL's
  ``cull`` and ``front_face``).
* Clipping: triangles that cross the frustum are clipped in homogeneous
  coordinates against all six planes (near ``z >= -w`` and far ``z <= w``
  included), the way Mesa's draw module does it, so nothing is dropped
  whole, nothing is projected through ``w <= 0``, and huge coordinates
  cannot overflow (full clipping, no guard band).
* Depth is GL's window depth in [0, 1], linear in window coordinates
  (``gl_FragCoord.z``), stored float32; tests ``"less"`` (default),
  ``"lequal"`` and ``"always"``; ``depth_write=False`` tests without
  writing.  Interpolation of varyings is perspective-correct.
* Pieces of a tile are drawn in submission order, tiles in parallel with
  ``prange`` and no shared writes: images are bit-identical for any number
  of threads.

Threads: every function here may be called from several Python threads at
once.  A :class:`VisibilityBuffer` and a
:class:`~softgl.framebuffer.Framebuffer` each carry a lock that
:func:`rasterize`, :func:`draw` and :func:`shade_fullscreen` hold for the
whole call, so calls on one buffer run one after another (each sees the
other's writes whole; the setup arrays a buffer keeps between calls are
never shared by two calls at once), and calls on different buffers run in
parallel.  Draws into a bare colour array (not a Framebuffer) share one
lock.  Where Numba's threading layer is ``workqueue``, which cannot run two
parallel loops at once, the parallel tile loop is serialised as well.

Why the choices (measured, ``benchmarks/bench_raster.py``): the setup is a
fixed-point, per-triangle pass with no allocation for unclipped triangles
(one slot per triangle; clipped ones, rare, get their own slots); binning
is two serial CSR walks (a few ns per piece, deterministic); the tile
kernel computes exact spans per row instead of testing every pixel of the
bounding box against three edges, skips pieces that cannot pass the depth
test anywhere in the tile, and runs the per-pixel depth test as a
vectorised float32 loop.  Everything that decides coverage or depth is an
``exact_kernel`` (no fast-math), so the slow bbox-scan twin in
:mod:`softgl.raster.reference` agrees with it to the bit.

Using it (a sketch of a deferred pass)::

    pos_clip = transform.to_clip(proj @ view, positions)       # vertex stage
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos_clip, indices, cull_back=True)           # terrain: ids 0..T-1
    rasterize(vis, water_clip, water_idx, id_base=len(indices))  # water: ids T..
    setup = triangle_setup(pos_clip, indices, W, H)
    # in your kernel, for a pixel (r, c) with 0 <= t = vis.tri_id[r, c] < T:
    #   x, y = pixel_center(r, c, H)
    #   b0, b1, b2 = barycentrics(setup, t, x, y)
    #   uv = b0 * uv_v[i0] + b1 * uv_v[i1] + b2 * uv_v[i2]      (i = indices[t])

Public API: :class:`VisibilityBuffer`, :func:`rasterize`,
:func:`triangle_setup`, :func:`barycentrics`,
:func:`barycentric_derivatives`, :func:`window_depth`,
:func:`pixel_center`, :func:`interpolate`, :func:`draw`,
:func:`shade_fullscreen`, :class:`RenderState` (GL's fixed-function state
of a draw: :mod:`softgl.raster.state`), :class:`MultisampleFramebuffer`
(:mod:`softgl.raster.multisample`).
"""

from .visibility import RasterStats, VisibilityBuffer, rasterize
from .interp import (
    MeshFragments, barycentric_derivatives, barycentrics, interpolate, interpolate3, pixel_center,
    triangle_setup, vertex_weights, window_depth,
)
from .forward import draw, shade_fullscreen
from .state import RenderState, StencilFace
from .multisample import MultisampleFramebuffer
from .spans import next_run

__all__ = [
    "VisibilityBuffer", "RasterStats", "rasterize", "triangle_setup", "barycentrics",
    "barycentric_derivatives", "window_depth", "pixel_center", "interpolate", "vertex_weights",
    "interpolate3", "MeshFragments", "next_run", "draw", "shade_fullscreen", "RenderState",
    "StencilFace", "MultisampleFramebuffer",
]
