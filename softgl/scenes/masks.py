"""Pixel masks that let a pass skip work whose result nobody reads."""

import numpy as np
from numba import prange

from .._jit import parallel_kernel
from ..rows import row_stride


@parallel_kernel
def _row_dilate(src, lo_id, hi_id, rx, out):
    # out[r, c] = 1 if any pixel of row r within rx columns has lo_id <= id < hi_id.
    height, width = src.shape
    for r in prange(height):
        last = -(1 << 30)  # column of the latest matching pixel seen, scanning left to right
        for c in range(width):
            v = src[r, c]
            if lo_id <= v < hi_id:
                last = c
            out[r, c] = 1 if c - last <= rx else 0
        nxt = 1 << 30
        for c in range(width - 1, -1, -1):
            v = src[r, c]
            if lo_id <= v < hi_id:
                nxt = c
            if nxt - c <= rx:
                out[r, c] = 1


@parallel_kernel
def _col_dilate(src, ry, out):
    # A sliding count per column over the rows r - ry .. r + ry; blocks of
    # columns in parallel, rows outer within a block so accesses stay
    # contiguous.
    height, width = src.shape
    n_blocks = (width + _COL_BLOCK - 1) // _COL_BLOCK
    for b in prange(n_blocks):
        c0 = b * _COL_BLOCK
        c1 = min(c0 + _COL_BLOCK, width)
        count = np.zeros(_COL_BLOCK, np.int32)
        for r in range(min(ry, height)):
            for c in range(c0, c1):
                count[c - c0] += src[r, c]
        for r in range(height):
            add = r + ry
            if add < height:
                for c in range(c0, c1):
                    count[c - c0] += src[add, c]
            drop = r - ry - 1
            if drop >= 0:
                for c in range(c0, c1):
                    count[c - c0] -= src[drop, c]
            for c in range(c0, c1):
                out[r, c] = 1 if count[c - c0] > 0 else 0


_COL_BLOCK = 128


@parallel_kernel
def _stencil_clear(tri_id, depth, mask):
    # tri_id = -1 everywhere; depth 1 where mask, else 0 (the near plane:
    # every fragment fails the depth test there, as a stencil would)
    height, width = tri_id.shape
    for r in prange(height):
        for c in range(width):
            tri_id[r, c] = -1
            depth[r, c] = np.float32(1.0) if mask[r, c] != 0 else np.float32(0.0)


def stencil_clear(vis, mask):
    """Clear a visibility buffer so that only the pixels of ``mask`` (H, W bool) can be drawn."""
    _stencil_clear(vis.tri_id, vis.depth, np.ascontiguousarray(mask).view(np.uint8))


def id_range_mask(tri_id, lo_id, hi_id, rx, ry, work=None):
    """(H, W) bool: pixels within (rx, ry) pixels of one whose id is in [lo_id, hi_id).

    ``work``, if given, is a pair of (H, W) uint8 arrays reused for the
    row pass and the result (the result is then a view of the second).
    """
    if work is None:
        work = (np.empty(tri_id.shape, np.uint8), np.empty(tri_id.shape, np.uint8))
    rows, out = work
    _row_dilate(tri_id, int(lo_id), int(hi_id), int(rx), rows)
    _col_dilate(rows, int(ry), out)
    return out.view(np.bool_)


@parallel_kernel
def _copy_ids(dst, src, tri_id, lo_id, hi_id, mask, use_mask, stride):
    height, width = tri_id.shape
    for j in prange(height):
        r = (j * stride) % height   # rows spread over the threads (softgl.rows)
        for c in range(width):
            v = tri_id[r, c]
            if lo_id <= v < hi_id and (not use_mask or mask[r, c] != 0):
                for ch in range(4):
                    dst[r, c, ch] = src[r, c, ch]


def copy_where_ids(dst, src, tri_id, lo_id, hi_id, mask=None):
    """Copy the RGBA pixels of ``src`` into ``dst`` where ``lo_id <= tri_id < hi_id`` (and ``mask``)."""
    m = np.ones((1, 1), np.uint8) if mask is None else np.ascontiguousarray(mask).view(np.uint8)
    _copy_ids(dst, src, tri_id, int(lo_id), int(hi_id), m, mask is not None,
              row_stride(tri_id.shape[0]))
