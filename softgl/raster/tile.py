"""The tile kernel: coverage and depth test into a visibility buffer.

``prange`` over tiles; each tile owns its pixels, so no two threads write
the same pixel and the image does not depend on the thread count.  Inside a
tile the binned pieces are drawn in submission order.  For each piece:

1. intersect its bounding box with the tile; if the plane of its depth,
   bounded over that rectangle (with a margin for rounding), cannot be
   nearer than the tile's ``zfar`` (a bound on the farthest depth in the
   tile), skip it: every fragment would fail the depth test (an exact
   early-z reject; ``zfar`` drops when a piece covers the whole tile);
2. classify that rectangle against each edge from its corners (``E`` is
   linear, so its extremes are at corners): if an edge is negative on the
   whole rectangle the piece misses it (reject); if every edge is
   non-negative on the whole rectangle it is *fully covered* and needs no
   edge work at all (llvmpipe's "in" blocks);
3. otherwise, for each pixel row, solve the edge inequalities
   ``A px + (B py + C) >= 0`` of the edges that cross the rectangle for the
   covered span ``[lo, hi]``.  The bound ``ceil(-R / A)`` (or ``floor``) is
   computed once per piece and tile with a float64 division (exact: ``R``
   and ``A`` are integers below ``2**53``, and the true quotient is an
   integer or at least ``1 / |A|`` away from one, more than the rounding
   error ``|R / A| 2**-53``), then stepped from row to row as quotient and
   remainder (:func:`edge_walker`), with no division at all;
4. the span loop is a plain depth test, written with selects and
   unconditional stores so LLVM vectorises it.  Depth is a float32 ramp
   anchored at the tile's first column ``x_t`` (a multiple of the tile
   size, so the anchor depends only on the pixel, not on how the work was
   split)::

       z_b = float32((zc + zy py) + zx x_t)          once per row, in float64
       z   = clamp(z_b + float32(zx) * (px - x_t), 0, 1)    float32, <= 63 steps

   float32 keeps 8 pixels in a 256-bit register; the ramp spans at most one
   tile, so its rounding stays at the float32 storage precision.

The depth expression is the reference's, term for term, so the tiled and
the slow rasterizer agree to the bit.
"""

import numpy as np
from numba import prange

from .._jit import exact_kernel

DEPTH_LESS = 0
DEPTH_LEQUAL = 1
DEPTH_ALWAYS = 2
#: The depth functions of the visibility buffer's tile loop (raster_tiles).
DEPTH_FUNCS = {"less": DEPTH_LESS, "lequal": DEPTH_LEQUAL, "always": DEPTH_ALWAYS}
# GL's other five, for the forward paths (depth_passes; softgl.raster.state).
DEPTH_NEVER = 3
DEPTH_EQUAL = 4
DEPTH_GREATER = 5
DEPTH_NOTEQUAL = 6
DEPTH_GEQUAL = 7


@exact_kernel(inline="always")
def _edge_extremes(a, b, c, x0, x1, y0, y1):
    """Min and max of ``a x + b y + c`` over the rectangle [x0, x1] x [y0, y1]."""
    ax_lo = a * x0 if a > 0 else a * x1
    ax_hi = a * x1 if a > 0 else a * x0
    by_lo = b * y0 if b > 0 else b * y1
    by_hi = b * y1 if b > 0 else b * y0
    return ax_lo + by_lo + c, ax_hi + by_hi + c


@exact_kernel(inline="always")
def classify_rect(edges, p, x0, x1, y0, y1):
    """Edges of piece p that cross the rectangle, as a bit mask; -1 if it misses it.

    0 means the piece covers the whole rectangle: no edge work is needed.
    """
    mask = 0
    for e in range(3):
        lo, hi = _edge_extremes(edges[p, 3 * e], edges[p, 3 * e + 1], edges[p, 3 * e + 2],
                                x0, x1, y0, y1)
        if hi < 0:
            return -1
        if lo < 0:
            mask |= 1 << e
    return mask


@exact_kernel(inline="always")
def _floor_div(n, d):
    """floor(n / d) and the remainder in [0, d), for d > 0 (exact via float64, |n| < 2**53)."""
    q = np.int64(np.floor(np.float64(n) / np.float64(d)))
    return q, n - q * d


@exact_kernel(inline="always")
def edge_walker(a, b, c, py):
    """Exact per-row column bound of one edge, stepped by :func:`edge_step`.

    For ``a > 0`` the bound is a lower one, ``ceil(-(b py + c) / a)``; for
    ``a < 0`` an upper one, ``floor((b py + c) / -a)``; both are kept as a
    quotient and remainder so the next row needs two adds and a compare
    (a digital differential analyser).  Returns the state
    ``(kind, q, rem, step_q, step_rem, den, r)``; ``r`` is the row's
    ``b py + c``, used when ``a == 0``.
    """
    r = b * py + c
    if a > 0:
        # -r = a q - rem, 0 <= rem < a; next row: -r' = -r - b
        q, m = _floor_div(-r, a)
        if m != 0:
            q += 1
            m = a - m
        sq, sr = _floor_div(-b, a)
        return 1, q, m, sq, sr, a, r
    if a < 0:
        # r = (-a) q + rem, 0 <= rem < -a; next row: r' = r + b
        q, m = _floor_div(r, -a)
        sq, sr = _floor_div(b, -a)
        return -1, q, m, sq, sr, -a, r
    return 0, np.int64(0), np.int64(0), np.int64(0), np.int64(0), np.int64(1), r


@exact_kernel(inline="always")
def edge_step(kind, q, m, sq, sr, den, r, b):
    """The walker state of the next row (see :func:`edge_walker`).

    Written with selects: the carry is data-dependent, and a branch on it
    would be mispredicted half the time.
    """
    up = kind > 0
    m = m - sr if up else m + sr
    q = q + sq
    carry = (m < 0) if up else (m >= den)
    m = (m + den if up else m - den) if carry else m
    q = q + 1 if carry else q
    return q, m, r + b


@exact_kernel(inline="always")
def edge_clip(kind, q, r, lo, hi):
    """Apply one edge's bound for the current row to the span [lo, hi]."""
    lo = max(lo, q) if kind > 0 else lo
    hi = min(hi, q) if kind < 0 else hi
    hi = lo - 1 if (kind == 0 and r < 0) else hi
    return lo, hi


@exact_kernel(inline="always")
def _edge_of(edges, p, e, mask):
    """Edge e of piece p as (a, b, c), or (0, 0, 0) (no bound) when it is not in ``mask``."""
    if (mask >> e) & 1:
        return edges[p, 3 * e], edges[p, 3 * e + 1], edges[p, 3 * e + 2]
    return edges[p, 3 * e] * 0, edges[p, 3 * e] * 0, edges[p, 3 * e] * 0


@exact_kernel(inline="always")
def row_walk(edges, p, mask, y0):
    """The walk over piece p's rows from ``y0`` up: one :func:`edge_walker` per edge in ``mask``.

    The forward tile loops (:mod:`softgl.raster.forward`'s and the GLSL
    compiler's ``forward_mesh``) take a piece's covered span of each row
    from :func:`walk_row`; :func:`raster_piece` writes the same walk out.
    """
    a0, b0, c0 = _edge_of(edges, p, 0, mask)
    a1, b1, c1 = _edge_of(edges, p, 1, mask)
    a2, b2, c2 = _edge_of(edges, p, 2, mask)
    k0, q0, m0, sq0, sr0, d0, r0 = edge_walker(a0, b0, c0, y0)
    k1, q1, m1, sq1, sr1, d1, r1 = edge_walker(a1, b1, c1, y0)
    k2, q2, m2, sq2, sr2, d2, r2 = edge_walker(a2, b2, c2, y0)
    return (k0, q0, m0, sq0, sr0, d0, r0, b0, k1, q1, m1, sq1, sr1, d1, r1, b1,
            k2, q2, m2, sq2, sr2, d2, r2, b2)


@exact_kernel(inline="always")
def walk_row(walk, x0, x1):
    """The span ``[lo, hi]`` of the walk's current row inside [x0, x1] (empty when lo > hi), and
    the walk at the next row."""
    (k0, q0, m0, sq0, sr0, d0, r0, b0, k1, q1, m1, sq1, sr1, d1, r1, b1,
     k2, q2, m2, sq2, sr2, d2, r2, b2) = walk
    lo, hi = edge_clip(k0, q0, r0, x0, x1)
    lo, hi = edge_clip(k1, q1, r1, lo, hi)
    lo, hi = edge_clip(k2, q2, r2, lo, hi)
    q0, m0, r0 = edge_step(k0, q0, m0, sq0, sr0, d0, r0, b0)
    q1, m1, r1 = edge_step(k1, q1, m1, sq1, sr1, d1, r1, b1)
    q2, m2, r2 = edge_step(k2, q2, m2, sq2, sr2, d2, r2, b2)
    return lo, hi, (k0, q0, m0, sq0, sr0, d0, r0, b0, k1, q1, m1, sq1, sr1, d1, r1, b1,
                    k2, q2, m2, sq2, sr2, d2, r2, b2)


@exact_kernel(inline="always")
def piece_in_tile(bbox, zplane, p, tile_rect, early_z, zfar, leq):
    """Piece p's bounding box clipped to the tile, and whether the tile loop draws it.

    ``tile_rect`` is :func:`tile_rect`'s (or its part inside the scissor
    box, :func:`scissored`).  With ``early_z`` a piece whose
    nearest depth in the rectangle is not nearer than the tile's ``zfar``
    is not drawn (every fragment would fail).  Returns
    ``(draw, x0, x1, y0, y1, zhi)``, ``zhi`` the bound on its farthest depth.
    """
    c_lo, c_hi, py_lo, py_hi = tile_rect
    x0 = max(np.int64(bbox[p, 0]), c_lo)
    x1 = min(np.int64(bbox[p, 2]), c_hi)
    y0 = max(np.int64(bbox[p, 1]), py_lo)
    y1 = min(np.int64(bbox[p, 3]), py_hi)
    zhi = 1.0
    if x0 > x1 or y0 > y1:
        return False, x0, x1, y0, y1, zhi
    if early_z:
        zlo, zhi = depth_bounds(zplane, p, x0, x1, y0, y1)
        if zlo > zfar or (zlo == zfar and not leq):
            return False, x0, x1, y0, y1, zhi
    return True, x0, x1, y0, y1, zhi


@exact_kernel(inline="always")
def scissored(rect, clip):
    """The part of a tile's rectangle inside the scissor box ``clip``, both as
    (col_lo, col_hi, py_lo, py_hi), inclusive, py in GL window rows (empty when lo > hi).

    Without a scissor test ``clip`` is the whole viewport.  The tile loops
    clip each piece to this part, while depth ramps stay anchored at the
    tile's first column and the early-z bound stays the whole tile's.
    """
    return (max(rect[0], clip[0]), min(rect[1], clip[1]), max(rect[2], clip[2]),
            min(rect[3], clip[3]))


@exact_kernel(inline="always")
def covers_tile(mask, x0, x1, y0, y1, tile_rect):
    """Whether a piece with :func:`classify_rect`'s ``mask`` over [x0, x1] x [y0, y1] fills the tile."""
    c_lo, c_hi, py_lo, py_hi = tile_rect
    return mask == 0 and x0 == c_lo and x1 == c_hi and y0 == py_lo and y1 == py_hi


_F32_0 = np.float32(0.0)
_F32_1 = np.float32(1.0)


@exact_kernel(inline="always")
def row_depth_base(zc, zx, zy, py, anchor):
    """float32 depth of a piece at (anchor, py): the start of a row's depth ramp."""
    return np.float32((zc + zy * py) + zx * anchor)


@exact_kernel(inline="always")
def piece_depth(zb, zx32, k):
    """float32 window depth k columns right of the anchor: ``zb + zx k``, clamped to [0, 1]."""
    z = zb + zx32 * np.float32(k)
    z = _F32_0 if z < _F32_0 else z
    z = _F32_1 if z > _F32_1 else z
    return z


@exact_kernel(inline="always")
def depth_passes(z, d, depth_func):
    """GL's depth test of a fragment at depth ``z`` against the stored ``d``."""
    if depth_func == DEPTH_LESS:
        return z < d
    if depth_func == DEPTH_LEQUAL:
        return z <= d
    if depth_func == DEPTH_ALWAYS:
        return True
    if depth_func == DEPTH_GREATER:
        return z > d
    if depth_func == DEPTH_GEQUAL:
        return z >= d
    if depth_func == DEPTH_EQUAL:
        return z == d
    if depth_func == DEPTH_NOTEQUAL:
        return z != d
    return False


@exact_kernel(inline="always")
def _depth_span(depth, tri_id, base, n, zb, zx32, k0, tid, leq, always, write):
    """Depth-test n pixels of one row, from flat index ``base`` on.

    The first pixel is ``k0`` columns right of the row's depth anchor.
    Selects and unconditional stores, with unsigned indices (so Numba adds
    no negative-index wraparound), float32 depth: this loop vectorises
    8 pixels wide.
    """
    b = np.uint64(base)
    for k in range(n):
        i = b + np.uint64(k)
        z = piece_depth(zb, zx32, k0 + k)
        d = depth[i]
        m = (z < d) | (leq & (z == d)) | always
        depth[i] = z if (m & write) else d
        tri_id[i] = tid if m else tri_id[i]


@exact_kernel(inline="always")
def tile_rect(k, ntx, tile, width, height):
    """Tile k as (col_lo, col_hi, py_lo, py_hi), inclusive, py in GL window rows."""
    ty = k // ntx
    tx = k - ty * ntx
    c_lo = tx * tile
    c_hi = min(width, c_lo + tile) - 1
    r_lo = ty * tile
    r_hi = min(height, r_lo + tile) - 1
    return c_lo, c_hi, height - 1 - r_hi, height - 1 - r_lo


@exact_kernel(inline="always")
def raster_piece(edges, zplane, p, x0, x1, y0, y1, anchor, tid, width, height, leq, always, write,
                 tri_id, depth):
    """Depth-tested coverage of piece p inside the rectangle [x0, x1] x [y0, y1].

    ``anchor`` is the first column of the tile: depth ramps start there.
    Returns :func:`classify_rect`'s mask (0: the rectangle was fully covered).
    """
    mask = classify_rect(edges, p, x0, x1, y0, y1)
    if mask < 0:
        return mask
    zc = zplane[p, 0]
    zx = zplane[p, 1]
    zy = zplane[p, 2]
    zx32 = np.float32(zx)
    # Exact per-row bound walkers for the edges that cross the rectangle;
    # the others are (0, 0, 0): no bound, never negative.  This is
    # row_walk / walk_row written out: inlined into raster_tiles' prange,
    # the walk's tuple carried through the row loop fails Numba's
    # parallel-loop analysis (array_analysis, Numba 0.68).
    a0, b0, c0 = _edge_of(edges, p, 0, mask)
    a1, b1, c1 = _edge_of(edges, p, 1, mask)
    a2, b2, c2 = _edge_of(edges, p, 2, mask)
    k0, q0, m0, sq0, sr0, d0, r0 = edge_walker(a0, b0, c0, y0)
    k1, q1, m1, sq1, sr1, d1, r1 = edge_walker(a1, b1, c1, y0)
    k2, q2, m2, sq2, sr2, d2, r2 = edge_walker(a2, b2, c2, y0)
    for py in range(y0, y1 + 1):
        lo, hi = edge_clip(k0, q0, r0, x0, x1)
        lo, hi = edge_clip(k1, q1, r1, lo, hi)
        lo, hi = edge_clip(k2, q2, r2, lo, hi)
        q0, m0, r0 = edge_step(k0, q0, m0, sq0, sr0, d0, r0, b0)
        q1, m1, r1 = edge_step(k1, q1, m1, sq1, sr1, d1, r1, b1)
        q2, m2, r2 = edge_step(k2, q2, m2, sq2, sr2, d2, r2, b2)
        if lo > hi:
            continue
        base = (height - 1 - py) * width + lo
        _depth_span(depth, tri_id, base, hi + 1 - lo, row_depth_base(zc, zx, zy, py, anchor), zx32,
                    lo - anchor, tid, leq, always, write)
    return mask


def tile_order(ntiles, nthreads):
    """Tiles dealt round-robin to the threads: the loop order for ``prange``.

    Numba splits a ``prange`` into one contiguous block of iterations per
    thread, and a scene's work is anything but uniform over the screen (a
    terrain's far, dense rows sit in one band of tiles).  Visiting tiles in
    this order gives each thread every ``nthreads``-th tile instead: 20-30%
    faster on the terrain benchmark with 2 threads.  Each tile still owns
    its pixels, so the order changes no pixel.
    """
    nthreads = max(1, int(nthreads))
    return np.concatenate([np.arange(r, ntiles, nthreads, dtype=np.int64) for r in range(nthreads)])


@exact_kernel(inline="always")
def tile_max_depth_bits(bits, c_lo, c_hi, py_lo, py_hi, width, height):
    """The largest depth in a tile's pixels (at least +0.0), as float32 bits.

    ``bits`` is the int32 view of the flat float32 depth buffer.  Bit
    patterns of non-negative floats are ordered as their values, so an
    integer maximum finds it, and an integer maximum vectorises without
    fast-math (a float one would need reordering licence), with the
    result of a float loop.  Negative depths and
    -0.0 have the sign bit, fall below +0.0's zero bits and are ignored, as
    the float compare ignored them; a NaN (which no draw writes) gives NaN,
    which only turns the early-z skip off for that tile.
    """
    m = np.int32(0)
    for py in range(py_lo, py_hi + 1):
        base = np.uint64((height - 1 - py) * width)
        for c in range(c_lo, c_hi + 1):
            v = bits[base + np.uint64(c)]
            m = v if v > m else m
    return m


@exact_kernel(inline="always")
def depth_bounds(zplane, p, x0, x1, y0, y1):
    """Bounds on every depth piece p can write in [x0, x1] x [y0, y1], clamped to [0, 1].

    The plane's extremes are at the rectangle's corners; the margin covers
    the float32 rounding of the per-pixel ramp (:func:`piece_depth`).
    """
    zc = zplane[p, 0]
    zx = zplane[p, 1]
    zy = zplane[p, 2]
    z00 = zc + zx * x0 + zy * y0
    z10 = zc + zx * x1 + zy * y0
    z01 = zc + zx * x0 + zy * y1
    z11 = zc + zx * x1 + zy * y1
    lo = min(min(z00, z10), min(z01, z11))
    hi = max(max(z00, z10), max(z01, z11))
    eps = 1e-6 * (1.0 + abs(lo) + abs(hi) + 64.0 * abs(zx))
    lo = min(max(lo - eps, 0.0), 1.0)
    hi = min(max(hi + eps, 0.0), 1.0)
    return lo, hi


@exact_kernel(parallel=True)
def raster_tiles(tile_start, tile_items, edges, bbox, zplane, ids, width, height, tile, ntx,
                 depth_func, depth_write, id_base, tri_id, depth, order, clip):
    """Depth-tested coverage of all binned pieces into ``tri_id`` / ``depth``.

    ``tri_id`` and ``depth`` are the flat (H * W,) views of the buffers;
    ``order`` is the order in which the parallel loop visits the tiles
    (:func:`tile_order`); ``clip`` the scissor box (:func:`scissored`).

    Each tile keeps ``zfar``, a bound on the largest depth it holds (from a
    scan at the start, lowered whenever a piece covers the whole tile).  A
    piece whose nearest possible depth in the tile is not nearer than
    ``zfar`` would fail the depth test at every pixel, so it is skipped
    without touching a pixel: an exact early-z test, which is what makes
    heavy overdraw cheap.
    """
    ntiles = tile_start.shape[0] - 1
    leq = depth_func == DEPTH_LEQUAL
    always = depth_func == DEPTH_ALWAYS
    write = bool(depth_write)
    bits = depth.view(np.int32)
    zfar_bits = np.zeros(ntiles, np.int32)     # one slot per tile: no shared writes
    zfar_f32 = zfar_bits.view(np.float32)
    for kk in prange(ntiles):
        k = order[kk]
        rect = tile_rect(k, ntx, tile, width, height)
        c_lo, c_hi, py_lo, py_hi = rect
        box = scissored(rect, clip)
        if box[0] > box[1] or box[2] > box[3]:
            continue
        zfar = 1.0
        if not always:
            zfar_bits[k] = tile_max_depth_bits(bits, c_lo, c_hi, py_lo, py_hi, width, height)
            zfar = np.float64(zfar_f32[k])
        for j in range(tile_start[k], tile_start[k + 1]):
            p = tile_items[j]
            drawn, x0, x1, y0, y1, zhi = piece_in_tile(bbox, zplane, p, box, not always, zfar, leq)
            if not drawn:
                continue
            mask = raster_piece(edges, zplane, p, x0, x1, y0, y1, c_lo, np.int32(id_base + ids[p]),
                                width, height, leq, always, write, tri_id, depth)
            if write and not always and covers_tile(mask, x0, x1, y0, y1, rect):
                zfar = min(zfar, zhi)
