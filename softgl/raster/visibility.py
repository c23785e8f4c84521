"""The visibility buffer and :func:`rasterize`, which fills it (see :mod:`softgl.raster`).

Also the checks every entry point of the rasterizer shares (geometry,
depth function, id base) and the preparation of a mesh for the tile
kernels (setup and binning into :class:`Pieces`).
"""

from __future__ import annotations

import threading
from collections import namedtuple
from contextlib import nullcontext

import numba
import numpy as np

from .. import config
from ..buffers import check_size, work_array
from .binning import bin_pieces
from .setup import (
    MAX_PIECES, STATUS_CLIP, STATUS_ONE, _count_may_clip, _project_vertices, _setup_clipped,
    _setup_unclipped,
)
from .tile import DEPTH_FUNCS, raster_tiles, tile_order

RasterStats = namedtuple("RasterStats", "triangles pieces bin_entries")
RasterStats.__doc__ = ("What :func:`rasterize` did: input triangles, pieces after clipping "
                       "and culling, tile-bin entries.")

Pieces = namedtuple("Pieces", "edges bbox zplane ids ccw tile_start tile_items ntx nty count")


class VisibilityBuffer:
    """Per-pixel id of the nearest triangle and its depth.

    ``tri_id`` (H, W) int32, -1 where nothing was drawn; ``depth`` (H, W)
    float32 window depth in [0, 1], cleared to 1.0.  Row 0 is the top row.
    ``next_id``: one past the largest id a draw since the last
    :meth:`clear` could write (0 after a clear), the ``id_base`` a further
    mesh takes so that its ids follow the earlier meshes' (what
    :meth:`softgl.compiler.Program.draw` does).

    Safe to share between threads: :func:`rasterize` holds the buffer's
    lock for the whole call (see :mod:`softgl.raster`); :meth:`clear` takes
    it too.  Reading ``tri_id`` or ``depth`` while another thread draws
    into the buffer sees a frame in progress, as in GL.
    """

    def __init__(self, width: int, height: int):
        width, height = check_size(width, height, what="VisibilityBuffer size")
        self.width = width
        self.height = height
        self.tri_id = np.full((height, width), -1, np.int32)
        self.depth = np.ones((height, width), np.float32)
        self.next_id = 0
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
            self.next_id = 0

    def reserve(self, id_base: int, triangles: int):
        """Note that a mesh of ``triangles`` drew with ``id_base`` (raises ``next_id`` past it)."""
        self.next_id = max(self.next_id, int(id_base) + int(triangles))

    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("_lock", None)
        state["_work"] = {}
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.__dict__.setdefault("next_id", 0)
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


def _prepare(pos_clip, indices, width, height, cull, tile=config.TILE_SIZE, work=None):
    """Setup and binning shared by every drawing path: returns :data:`Pieces`.

    ``cull``: bit 0 drops clockwise triangles (in window coordinates, y up),
    bit 1 counter-clockwise ones, bit 2 GL's depth clamp
    (:meth:`softgl.raster.state.RenderState.cull_bits`), bit 3 a multisample
    target (:mod:`softgl.raster.setup`); ``True`` is 1, back faces with
    counter-clockwise fronts.

    ``work``: a dict of reusable arrays (:func:`softgl.buffers.work_array`), or None.
    """
    n = pos_clip.shape[0]
    t = indices.shape[0]
    code = work_array(work, "code", (n,), np.int64)
    fix = work_array(work, "fix", (n, 2), np.int64)
    win = work_array(work, "win", (n, 3), np.float64)
    if n:
        _project_vertices(pos_clip, width, height, code, fix, win, (int(cull) & 4) != 0)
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
    ccw = work_array(work, "ccw", (slots,), np.bool_)
    if t:
        _setup_unclipped(pos_clip, indices, code, fix, win, width, height, int(cull), status,
                         edges, bbox, zplane, ids, ccw)
    clipped = np.flatnonzero(status == STATUS_CLIP).astype(np.int64)
    counts = np.zeros(clipped.shape[0], np.int64)
    if clipped.shape[0]:
        _setup_clipped(pos_clip, indices, code, fix, win, width, height, int(cull), clipped,
                       t, counts, edges, bbox, zplane, ids, ccw)
    ntx = -(-width // tile)
    nty = -(-height // tile)
    shift = tile.bit_length() - 1
    tile_start, tile_items = bin_pieces(status, counts, bbox, height, shift, ntx, nty)
    npieces = int((status == STATUS_ONE).sum() + counts.sum())
    return Pieces(edges, bbox, zplane, ids, ccw, tile_start, tile_items, ntx, nty, npieces)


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


def scissor_box(scissor, width, height):
    """GL's scissor rectangle ``(x, y, width, height)`` (window pixels, y up) as the tile
    loops' clip box ``(col_lo, col_hi, py_lo, py_hi)``, inclusive; None: the whole viewport.

    As ``glScissor``: ``x`` and ``y`` may lie anywhere, the width and height
    must not be negative (GL_INVALID_VALUE); the box may be empty.
    """
    if scissor is None:
        return (0, int(width) - 1, 0, int(height) - 1)
    try:
        vals = tuple(scissor)
    except TypeError:
        vals = ()
    def whole(v):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer, float,
                                                                  np.floating)):
            return False
        return isinstance(v, (int, np.integer)) or (np.isfinite(v) and float(v) == int(v))

    ok = len(vals) == 4 and all(whole(v) for v in vals)
    if not ok:
        raise ValueError(f"scissor must be None or (x, y, width, height), four whole numbers, "
                         f"got {scissor!r}")
    x, y, w, h = (int(v) for v in vals)
    if w < 0 or h < 0:
        raise ValueError(f"scissor width and height must be >= 0, got {w} x {h}")
    big = 1 << 31
    if not all(-big <= v < big for v in (x, y, x + w, y + h)):
        raise ValueError(f"scissor {scissor!r} does not fit 32-bit window coordinates")
    return (x, x + w - 1, y, y + h - 1)


def rasterize(vis: VisibilityBuffer, pos_clip, indices, *, cull_back=False, depth_func="less",
              depth_write=True, id_base=0, scissor=None) -> RasterStats:
    """Rasterize triangles into a visibility buffer.

    ``pos_clip`` (N, 4) float32 clip-space positions (the vertex stage's
    ``gl_Position``); ``indices`` (T, 3) int32.  Every pixel that passes the
    depth test against ``vis.depth`` gets ``vis.tri_id = id_base + t``,
    ``t`` the index of the triangle in ``indices`` (also for pieces of a
    clipped triangle), and, with ``depth_write``, its window depth.
    Triangles with a NaN or infinite coordinate are dropped.  ``scissor``:
    GL's scissor test, ``(x, y, width, height)`` in window pixels (y up);
    only pixels inside it are touched.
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
    clip = scissor_box(scissor, vis.width, vis.height)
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
                             tile_order(pieces.ntx * pieces.nty, numba.get_num_threads()), clip)
        vis.reserve(id_base, indices.shape[0])
        return RasterStats(indices.shape[0], pieces.count, int(pieces.tile_items.shape[0]))
