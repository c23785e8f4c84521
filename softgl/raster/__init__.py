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
  ``cull_back=True`` drops clockwise ones.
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
:func:`shade_fullscreen`.
"""

from __future__ import annotations

import threading
from collections import namedtuple
from contextlib import nullcontext

import numba
import numpy as np

from .. import config
from ..buffers import work_array
from .binning import bin_pieces
from .setup import (
    MAX_PIECES, STATUS_CLIP, STATUS_ONE, _count_may_clip, _project_vertices, _setup_clipped,
    _setup_unclipped,
)
from .tile import DEPTH_FUNCS, raster_tiles, tile_order

RasterStats = namedtuple("RasterStats", "triangles pieces bin_entries")
RasterStats.__doc__ = ("What :func:`rasterize` did: input triangles, pieces after clipping "
                       "and culling, tile-bin entries.")

Pieces = namedtuple("Pieces", "edges bbox zplane ids tile_start tile_items ntx nty count")


class VisibilityBuffer:
    """Per-pixel id of the nearest triangle and its depth.

    ``tri_id`` (H, W) int32, -1 where nothing was drawn; ``depth`` (H, W)
    float32 window depth in [0, 1], cleared to 1.0.  Row 0 is the top row.

    Safe to share between threads: :func:`rasterize` holds the buffer's
    lock for the whole call (see the module docstring); :meth:`clear` takes
    it too.  Reading ``tri_id`` or ``depth`` while another thread draws
    into the buffer sees a frame in progress, as in GL.
    """

    def __init__(self, width: int, height: int):
        width, height = _check_size(width, height)
        self.width = width
        self.height = height
        self.tri_id = np.full((height, width), -1, np.int32)
        self.depth = np.ones((height, width), np.float32)
        # rasterize()'s setup arrays, kept from one call to the next: a
        # fresh multi-megabyte array is fresh pages from the OS, and their
        # first-touch faults cost as much as the setup itself
        self._work = {}
        # Held by every call that uses _work or writes the buffer.
        self._lock = threading.RLock()

    @property
    def shape(self):
        return (self.height, self.width)

    def clear(self, depth: float = 1.0):
        """Forget every triangle and reset depth (GL's glClear of both)."""
        with self._lock:
            self.tri_id.fill(-1)
            self.depth.fill(depth)

    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("_lock", None)
        state["_work"] = {}
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._lock = threading.RLock()

    def __repr__(self):
        return f"VisibilityBuffer({self.width}, {self.height})"


#: Serialises parallel loops where Numba's threading layer cannot run two at once.
_PARALLEL_LOCK = threading.Lock()


def parallel_guard():
    """A context that serialises a ``prange`` kernel call if the threading layer requires it.

    Numba's ``workqueue`` layer aborts the process when two threads launch
    parallel loops at the same time; ``omp`` and ``tbb`` do not need this.
    """
    try:
        layer = numba.threading_layer()
    except ValueError:   # no parallel loop has run yet: the layer is not chosen
        return _PARALLEL_LOCK
    return _PARALLEL_LOCK if layer == "workqueue" else nullcontext()


def _check_size(width, height):
    try:
        w = int(width)
        h = int(height)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"size must be integers, got {width!r} x {height!r}") from None
    if w != width or h != height or not (1 <= w <= config.MAX_FRAMEBUFFER_SIZE) \
            or not (1 <= h <= config.MAX_FRAMEBUFFER_SIZE):
        raise ValueError(f"size must be integers in [1, {config.MAX_FRAMEBUFFER_SIZE}], "
                         f"got {width!r} x {height!r}")
    return w, h


def _check_geometry(pos_clip, indices):
    """Validate (N, 4) float32 positions and (T, 3) int32 indices; return contiguous arrays."""
    for name, arr in (("pos_clip", pos_clip), ("indices", indices)):
        if not isinstance(arr, np.ndarray):
            raise ValueError(f"{name} must be a NumPy array, got {type(arr).__name__}")
    if pos_clip.ndim != 2 or pos_clip.shape[1] != 4:
        raise ValueError(f"pos_clip must be an (N, 4) array, got shape {np.shape(pos_clip)}")
    if pos_clip.dtype != np.float32:
        raise ValueError(f"pos_clip must be float32, got {pos_clip.dtype}")
    if indices.ndim != 2 or indices.shape[1] != 3:
        raise ValueError(f"indices must be a (T, 3) array, got shape {np.shape(indices)}")
    if indices.dtype != np.int32:
        raise ValueError(f"indices must be int32, got {indices.dtype}")
    if indices.size:
        lo = int(indices.min())
        hi = int(indices.max())
        if lo < 0 or hi >= pos_clip.shape[0]:
            raise ValueError(f"indices must lie in [0, {pos_clip.shape[0]}), got [{lo}, {hi}]")
    return np.ascontiguousarray(pos_clip), np.ascontiguousarray(indices)


def _prepare(pos_clip, indices, width, height, cull_back, tile=config.TILE_SIZE, work=None):
    """Setup and binning shared by every drawing path: returns :data:`Pieces`.

    ``work``: a dict of reusable arrays (:func:`softgl.buffers.work_array`), or None.
    """
    n = pos_clip.shape[0]
    t = indices.shape[0]
    code = work_array(work, "code", (n,), np.int64)
    fix = work_array(work, "fix", (n, 2), np.int64)
    win = work_array(work, "win", (n, 3), np.float64)
    if n:
        _project_vertices(pos_clip, width, height, code, fix, win)
    # Pass 1: every unclipped triangle writes its piece into slot t.  Pass 2:
    # clipped triangles (rare) get MAX_PIECES slots each after the first T.
    status = work_array(work, "status", (t,), np.int8)
    status.fill(0)
    # Room for the clipped triangles is only known after pass 1, so slots
    # are allocated for the triangles that *may* need clipping (a vertex with
    # the CLIP bit), counted cheaply from the vertex outcodes first.
    may_clip = _count_may_clip(indices, code) if t else 0
    slots = t + MAX_PIECES * may_clip
    edges = work_array(work, "edges", (slots, 9), np.int64)
    bbox = work_array(work, "bbox", (slots, 4), np.int32)
    zplane = work_array(work, "zplane", (slots, 3), np.float64)
    ids = work_array(work, "ids", (slots,), np.int32)
    if t:
        _setup_unclipped(pos_clip, indices, code, fix, win, width, height, bool(cull_back), status,
                         edges, bbox, zplane, ids)
    clipped = np.flatnonzero(status == STATUS_CLIP).astype(np.int64)
    counts = np.zeros(clipped.shape[0], np.int64)
    if clipped.shape[0]:
        _setup_clipped(pos_clip, indices, code, fix, win, width, height, bool(cull_back), clipped,
                       t, counts, edges, bbox, zplane, ids)
    ntx = -(-width // tile)
    nty = -(-height // tile)
    shift = tile.bit_length() - 1
    tile_start, tile_items = bin_pieces(status, counts, bbox, height, shift, ntx, nty)
    npieces = int((status == STATUS_ONE).sum() + counts.sum())
    return Pieces(edges, bbox, zplane, ids, tile_start, tile_items, ntx, nty, npieces)


def _check_id_base(id_base, triangles):
    """``id_base`` as an int such that every id ``id_base + t`` fits int32."""
    try:
        base = int(id_base)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"id_base must be a whole number, got {id_base!r}") from None
    if isinstance(id_base, (bool, np.bool_)) or base != id_base:
        raise ValueError(f"id_base must be a whole number, got {id_base!r}")
    if base < 0 or base + triangles > np.iinfo(np.int32).max:
        raise ValueError(f"id_base {base} + {triangles} triangles does not fit int32 ids")
    return base


def _depth_func(depth_func):
    try:
        return DEPTH_FUNCS[str(depth_func).lower()]
    except KeyError:
        raise ValueError(f"depth_func must be one of {sorted(DEPTH_FUNCS)}, got {depth_func!r}") from None


def rasterize(vis: VisibilityBuffer, pos_clip, indices, *, cull_back=False, depth_func="less",
              depth_write=True, id_base=0) -> RasterStats:
    """Rasterize triangles into a visibility buffer.

    ``pos_clip`` (N, 4) float32 clip-space positions (the vertex stage's
    ``gl_Position``); ``indices`` (T, 3) int32.  Every pixel that passes the
    depth test against ``vis.depth`` gets ``vis.tri_id = id_base + t``,
    ``t`` the index of the triangle in ``indices`` (also for pieces of a
    clipped triangle), and, with ``depth_write``, its window depth.
    Triangles with a NaN or infinite coordinate are dropped.
    """
    if not isinstance(vis, VisibilityBuffer):
        raise ValueError(f"vis must be a VisibilityBuffer, got {type(vis).__name__}")
    for name, arr, dtype in (("tri_id", vis.tri_id, np.int32), ("depth", vis.depth, np.float32)):
        if not (isinstance(arr, np.ndarray) and arr.shape == vis.shape and arr.dtype == dtype
                and arr.flags.c_contiguous and arr.flags.writeable):
            raise ValueError(f"vis.{name} must be a writeable C-contiguous {vis.shape} "
                             f"{np.dtype(dtype)} array")
    pos_clip, indices = _check_geometry(pos_clip, indices)
    func = _depth_func(depth_func)
    id_base = _check_id_base(id_base, indices.shape[0])
    lock = getattr(vis, "_lock", None)
    with lock if lock is not None else _PARALLEL_LOCK:
        # The lock covers the work arrays (views into vis._work, valid until
        # the next call) and the depth test's read-modify-write of the buffer.
        pieces = _prepare(pos_clip, indices, vis.width, vis.height, cull_back, work=vis._work)
        if pieces.count:
            with parallel_guard():
                raster_tiles(pieces.tile_start, pieces.tile_items, pieces.edges, pieces.bbox,
                             pieces.zplane, pieces.ids, vis.width, vis.height, config.TILE_SIZE,
                             pieces.ntx, func, bool(depth_write), id_base, vis.tri_id.reshape(-1),
                             vis.depth.reshape(-1),
                             tile_order(pieces.ntx * pieces.nty, numba.get_num_threads()))
        return RasterStats(indices.shape[0], pieces.count, int(pieces.tile_items.shape[0]))


from .interp import (  # noqa: E402  (needs _check_geometry above)
    barycentric_derivatives, barycentrics, interpolate, interpolate3, pixel_center, triangle_setup,
    vertex_weights, window_depth,
)
from .forward import draw, shade_fullscreen  # noqa: E402

__all__ = [
    "VisibilityBuffer", "RasterStats", "rasterize", "triangle_setup", "barycentrics",
    "barycentric_derivatives", "window_depth", "pixel_center", "interpolate", "vertex_weights",
    "interpolate3", "draw", "shade_fullscreen",
]
