"""Binning: pieces into screen tiles, as CSR arrays (llvmpipe's *scene*).

Tiles are ``tile x tile`` pixel squares (``config.TILE_SIZE``, a power of
two) in array order: tile ``(ty, tx)`` holds rows ``ty*tile ...`` and
columns ``tx*tile ...``; tile ``k = ty * ntx + tx``.  A piece goes into
every tile its pixel bounding box touches.  The bins are compressed sparse
rows: ``tile_start`` (ntiles + 1) and ``tile_items`` (the piece slots of
tile ``k`` are ``tile_items[tile_start[k]:tile_start[k + 1]]``).

Piece slots (see :mod:`softgl.raster.setup`): slot ``t < T`` holds the
single piece of an unclipped triangle t (``status[t] == 1``); the pieces of
the k-th clipped triangle (``status == 2``) are in slots
``T + MAX_PIECES * k + j``, ``j < counts[k]``.  Binning walks triangles in
submission order and each triangle's pieces in order, so every bin lists
its pieces in submission order: that is what makes depth ties, LEQUAL and
blending order-exact.  The two walks (count, fill) run serially: a few
nanoseconds per piece, and deterministic without per-thread bookkeeping.
"""

import numpy as np

from .._jit import exact_kernel
from .setup import MAX_PIECES, STATUS_CLIP, STATUS_ONE


@exact_kernel
def _bin_piece(bbox, p, height, shift, ntx, fill, tile_start, tile_items, cursor):
    # bbox rows are GL y (up); tiles count array rows from the top.
    tx0 = bbox[p, 0] >> shift
    tx1 = bbox[p, 2] >> shift
    ty0 = (height - 1 - bbox[p, 3]) >> shift
    ty1 = (height - 1 - bbox[p, 1]) >> shift
    for ty in range(ty0, ty1 + 1):
        for tx in range(tx0, tx1 + 1):
            k = ty * ntx + tx
            if fill:
                tile_items[cursor[k]] = p
                cursor[k] += 1
            else:
                tile_start[k + 1] += 1


@exact_kernel
def _walk(status, counts, bbox, height, shift, ntx, fill, tile_start, tile_items, cursor):
    n = status.shape[0]
    k = 0
    for t in range(n):
        s = status[t]
        if s == STATUS_ONE:
            _bin_piece(bbox, t, height, shift, ntx, fill, tile_start, tile_items, cursor)
        elif s == STATUS_CLIP:
            first = n + MAX_PIECES * k
            for j in range(counts[k]):
                _bin_piece(bbox, first + j, height, shift, ntx, fill, tile_start, tile_items, cursor)
            k += 1


@exact_kernel
def bin_pieces(status, counts, bbox, height, shift, ntx, nty):
    """CSR bins over ``ntx * nty`` tiles of side ``1 << shift``: (tile_start, tile_items)."""
    ntiles = ntx * nty
    tile_start = np.zeros(ntiles + 1, np.int64)
    tile_items = np.empty(0, np.int32)
    cursor = np.empty(0, np.int64)
    _walk(status, counts, bbox, height, shift, ntx, False, tile_start, tile_items, cursor)
    for k in range(ntiles):
        tile_start[k + 1] += tile_start[k]
    tile_items = np.empty(tile_start[ntiles], np.int32)
    cursor = tile_start[:ntiles].copy()
    _walk(status, counts, bbox, height, shift, ntx, True, tile_start, tile_items, cursor)
    return tile_start, tile_items
