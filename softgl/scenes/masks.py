"""Pixel masks that let a pass skip work whose result nobody reads."""

import numpy as np
from numba import prange

from .._jit import kernel, parallel_kernel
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


@kernel
def _col_dilate(src, ry, out):
    # A sliding count per column over the rows r - ry .. r + ry, rows outer
    # so every access is contiguous.
    height, width = src.shape
    count = np.zeros(width, np.int32)
    for r in range(min(ry, height)):
        for c in range(width):
            count[c] += src[r, c]
    for r in range(height):
        add = r + ry
        if add < height:
            for c in range(width):
                count[c] += src[add, c]
        drop = r - ry - 1
        if drop >= 0:
            for c in range(width):
                count[c] -= src[drop, c]
        for c in range(width):
            out[r, c] = 1 if count[c] > 0 else 0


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
