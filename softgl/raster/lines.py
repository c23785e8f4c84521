"""GL's line segments: ``draw(..., mode="lines" | "line_strip" | "line_loop")``.

Assembly.  ``indices`` is a 1-D int32 list of vertices (or None for every
vertex in order), as for strips: ``lines`` pairs ``(v[2i], v[2i+1])`` (an
odd last vertex is ignored), ``line_strip`` joins ``v[i]`` to ``v[i+1]``,
``line_loop`` also the last vertex to the first.

Clipping.  Each segment is clipped in clip space against the frustum (its
four side planes only, with the depth clamp), in float32, the way the
triangles' clipper moves a vertex: ``v + t (v_other - v)``, the varyings
with the same ``t``.  A segment outside one plane is dropped whole.  The
endpoints are then projected as the triangle setup projects vertices
(fused for a vertex the clipper kept, unfused for one it made) and snapped
to the same 1/256-pixel grid.

Rasterization: GL's *diamond-exit* rule (GL 3.3 section 3.5.1), exactly, on
the snapped endpoints.  With ``R_f = {|x - x_f| + |y - y_f| < 1/2}`` the
diamond of the fragment centred at ``(x_f, y_f)``, the segment from ``pa``
to ``pb`` produces the fragments whose diamond it meets, except the one
whose diamond holds ``pb``; ties are broken as GL's perturbation of both
endpoints by ``-(eps, eps**2)`` breaks them.  So a strip or loop draws each
shared vertex's fragment once, and a segment whose ends lie on fragment
centres is Bresenham's line, half open.  For an x-major segment
(``|dx| >= |dy|``) this is one fragment per column over a run of
columns, the fragment whose diamond the segment's line crosses; the
run's ends come from the two endpoint tests (``_diamond_run``).  The
segment becomes one piece for the tile loops: the columns' run as its
bounding box, the lines ``y(x) -+ 1/2`` as two of its edges, with the
triangles' fill rule, which on those two edges is the perturbation's tie
rule (y-major segments: rows, ``x(y) -+ 1/2``).  Each covered pixel centre
lies within the edges, so coverage is exact integer arithmetic, as for
triangles.

Width.  ``line_width`` is rounded to the nearest whole number (at least 1,
at most 255, llvmpipe's limit), as GL's non-antialiased wide lines: the
segment moved by ``-(w - 1)/2`` in its minor direction is rasterized, and
each of its fragments becomes a column (x-major) or row (y-major) of ``w``
fragments starting there.

Attributes.  Depth is linear in window coordinates between the endpoints
and varyings are perspective-correct, both as functions of the major
coordinate only: what llvmpipe computes, and what GL specifies for the
fragments of a wide line.  GL's formula for width 1 projects the
fragment centre onto the segment instead; the two differ for centres off
the segment's line by up to ``|d_minor| / (2 |d|**2)`` of the segment's
range.  Lines are front faces (stencil), never culled, and take no
polygon offset.

llvmpipe (Mesa 22.3) approximates the endpoint tests and moves the
endpoints it adjusts by a rounded slope, so its lines may differ from the
exact rule at a segment's first or last fragment and at fragments whose
centre lies within 1/256 pixel of ``y(x) -+ 1/2``: GL allows such
deviations (one unit in either direction, the fragment count by one).
"""

import numpy as np

from .. import config
from .binning import bin_pieces
from .setup import DEPTH_CLAMP_LIMIT, STATUS_ONE, SUBPIXEL_SCALE
from .visibility import Pieces

LINE_MODES = ("lines", "line_strip", "line_loop")

#: The widest line llvmpipe draws (GL clamps wider ones to the implementation's maximum).
MAX_LINE_WIDTH = 255

_HALF = SUBPIXEL_SCALE // 2          # half a pixel in fixed point


def segments(mode, vertices):
    """(S, 2) int32 vertex pairs of a line draw's 1-D vertex list."""
    v = np.asarray(vertices, np.int32)
    if mode == "lines":
        n = v.shape[0] // 2
        return v[:2 * n].reshape(n, 2)
    if v.shape[0] < 2:
        return np.zeros((0, 2), np.int32)
    pairs = np.stack([v[:-1], v[1:]], 1)
    if mode == "line_loop":
        pairs = np.concatenate([pairs, [[v[-1], v[0]]]]).astype(np.int32)
    return pairs


def line_width_value(line_width):
    """GL's width of a non-antialiased line: ``line_width`` rounded, within [1, 255]."""
    ok = isinstance(line_width, (int, float, np.integer, np.floating)) \
        and not isinstance(line_width, (bool, np.bool_))
    if not ok or not np.isfinite(line_width) or line_width <= 0:
        raise ValueError(f"line_width must be a finite number > 0 (GL_INVALID_VALUE otherwise), "
                         f"got {line_width!r}")
    return int(min(max(np.floor(float(line_width) + 0.5), 1), MAX_LINE_WIDTH))


def _plane_distances(p, depth_clamp):
    """(..., K) float32 distances of clip positions to the frustum planes (inside >= 0)."""
    x, y, z, w = p[..., 0], p[..., 1], p[..., 2], p[..., 3]
    d = [w - x, x + w, w - y, y + w]
    if not depth_clamp:
        d += [z + w, w - z]
    return np.stack(d, -1)


def clip_segments(pos, varyings, pairs, depth_clamp):
    """Clip each segment to the frustum: ``(p, vary, moved)`` of the kept ones.

    ``p`` (S, 2, 4) float32 clip positions of the kept segments' ends,
    ``vary`` (S, 2, V) their varyings, ``moved`` (S, 2) whether the clipper
    made that end.
    """
    p0 = pos[pairs[:, 0]]
    p1 = pos[pairs[:, 1]]
    with np.errstate(all="ignore"):
        finite = np.isfinite(p0).all(1) & np.isfinite(p1).all(1)
        d0 = _plane_distances(p0, depth_clamp)
        d1 = _plane_distances(p1, depth_clamp)
        out0 = d0 < 0
        out1 = d1 < 0
        keep = finite & ~(out0 & out1).any(1)
        # t from each end towards the other: the largest over the planes it is outside of
        t0 = np.where(out0, d0 / (d0 - d1), np.float32(0)).max(1, initial=np.float32(0))
        t1 = np.where(out1, d1 / (d1 - d0), np.float32(0)).max(1, initial=np.float32(0))
        keep &= (t0 + t1) < 1
    k = np.flatnonzero(keep)
    t0 = t0[k].astype(np.float32)[:, None]
    t1 = t1[k].astype(np.float32)[:, None]
    a, b = p0[k], p1[k]
    va, vb = varyings[pairs[k, 0]], varyings[pairs[k, 1]]
    with np.errstate(all="ignore"):
        p = np.stack([a + t0 * (b - a), b + t1 * (a - b)], 1).astype(np.float32)
        vary = np.stack([va + t0 * (vb - va), vb + t1 * (va - vb)], 1).astype(np.float32)
    moved = np.stack([t0[:, 0] > 0, t1[:, 0] > 0], 1)
    return p, vary, moved


def project(p, moved, width, height, depth_clamp):
    """Window positions of clip positions, as the triangle setup projects them.

    Returns ``(fix, win)``: (..., 2) int64 snapped positions (1/256 pixel,
    origin at the centre of pixel 0) and (..., 3) float64 ``x_win - 0.5,
    y_win - 0.5, z_win``.  ``moved``: positions the clipper made (projected
    unfused, as the clipper's are).
    """
    f32 = np.float32
    half = (f32(0.5 * width), f32(0.5 * height), f32(0.5))
    with np.errstate(all="ignore"):
        rw = f32(1.0) / p[..., 3]
        out = []
        for c in range(3):
            q = (p[..., c] * rw).astype(f32)
            fused = (q.astype(np.float64) * half[c] + half[c]).astype(f32)
            unfused = ((q * half[c]).astype(f32) + half[c]).astype(f32)
            out.append(np.where(moved, unfused, fused))
        xw, yw, zw = out
        if depth_clamp:
            zw = np.clip(zw, -DEPTH_CLAMP_LIMIT, DEPTH_CLAMP_LIMIT)
        fix = np.stack([np.rint((xw - f32(0.5)) * f32(SUBPIXEL_SCALE)),
                        np.rint((yw - f32(0.5)) * f32(SUBPIXEL_SCALE))], -1)
    win = np.stack([xw.astype(np.float64) - 0.5, yw.astype(np.float64) - 0.5,
                    zw.astype(np.float64)], -1)
    return fix, win


def _diamond(x, y):
    """The fragment whose diamond holds the perturbed point ``(x, y) - (eps, eps**2)``.

    ``x, y`` int64 fixed point.  Returns ``(col, row, inside)``.
    """
    s = SUBPIXEL_SCALE
    col = (x + (_HALF - 1)) // s          # the pixel holding x - eps: x in (256c - 128, 256c + 128]
    row = (y + (_HALF - 1)) // s
    dx = x - s * col
    dy = y - s * row
    l1 = np.abs(dx) + np.abs(dy)
    # on the diamond's boundary the eps term decides: inside when moving left enters it
    return col, row, (l1 < _HALF) | ((l1 == _HALF) & (dx > 0))


def _diamond_run(a_major, b_major, start, end):
    """The run ``[lo, hi]`` of major-axis fragment indices a segment produces.

    ``a_major``/``b_major``: its ends' major coordinates (fixed point);
    ``start``/``end``: ``(index, inside)`` of the diamonds holding its ends
    (:func:`_diamond`, along the major axis).  The line crosses the major
    diagonals of the fragments whose centres lie in ``[min, max)`` of its
    ends (the perturbation moves both ends back by the same amount); the
    start's diamond adds a fragment, the end's takes one away.
    """
    s = SUBPIXEL_SCALE
    mn = np.minimum(a_major, b_major)
    mx = np.maximum(a_major, b_major)
    lo = -((-mn) // s)
    hi = -((-mx) // s) - 1
    (si, sin), (ei, ein) = start, end
    empty = lo > hi
    lo = np.where(sin, np.where(empty, si, np.minimum(lo, si)), lo)
    hi = np.where(sin, np.where(empty, si, np.maximum(hi, si)), hi)
    nonempty = lo <= hi
    at_lo = ein & nonempty & (ei == lo)
    at_hi = ein & nonempty & (ei == hi) & ~at_lo
    return lo + at_lo, hi - at_hi


def _edge(xa, ya, xb, yb):
    """(A, B, C) of the edge a -> b of a counter-clockwise piece, with the fill rule."""
    dx = xb - xa
    dy = yb - ya
    c = dy * xa - dx * ya
    c = c - (~((dy < 0) | ((dy == 0) & (dx > 0)))).astype(np.int64)   # setup.is_top_left
    return -dy * SUBPIXEL_SCALE, dx * SUBPIXEL_SCALE, c


def line_pieces(pos, varyings, pairs, width, height, line_width=1, depth_clamp=False,
                tile=None):
    """The pieces of a line draw and the triangles its fragments interpolate over.

    Returns ``(pieces, pos3, vary3, idx3)``: :data:`softgl.raster.visibility.Pieces`
    (piece ``l`` has id ``l``), and for each kept segment ``l`` a triangle
    ``idx3[l]`` of clip positions ``pos3`` with varyings ``vary3`` whose
    perspective-correct barycentrics give the segment's (its ends, and a
    third point one pixel from the first end in the minor direction with
    that end's ``w`` and varyings: the barycentrics then vary along the
    major axis only).
    """
    tile = config.TILE_SIZE if tile is None else tile
    p, vary, moved = clip_segments(pos, varyings, pairs, depth_clamp)
    fix, win = project(p, moved, width, height, depth_clamp)
    with np.errstate(all="ignore"):
        ok = (p[:, :, 3] > 0).all(1) & np.isfinite(win).all((1, 2))
    ok &= np.abs(fix).max((1, 2), initial=0) < 2 ** 40
    fix = np.where(ok[:, None, None], fix, 0).astype(np.int64)
    xa, ya, xb, yb = fix[:, 0, 0], fix[:, 0, 1], fix[:, 1, 0], fix[:, 1, 1]
    ddx = xb - xa
    ddy = yb - ya
    ok &= (ddx != 0) | (ddy != 0)
    xmajor = np.abs(ddx) >= np.abs(ddy)
    lw = int(line_width)
    shift = _HALF * (lw - 1)                   # the wide line's move in its minor direction
    ya_s = np.where(xmajor, ya - shift, ya)
    yb_s = np.where(xmajor, yb - shift, yb)
    xa_s = np.where(xmajor, xa, xa - shift)
    xb_s = np.where(xmajor, xb, xb - shift)
    sc, sr, sin = _diamond(xa_s, ya_s)
    ec, er, ein = _diamond(xb_s, yb_s)
    lo_x, hi_x = _diamond_run(xa_s, xb_s, (sc, sin), (ec, ein))
    lo_y, hi_y = _diamond_run(ya_s, yb_s, (sr, sin), (er, ein))
    s = SUBPIXEL_SCALE
    extra = s * (lw - 1)                       # the column (row) of w fragments
    n = p.shape[0]
    edges = np.zeros((n, 9), np.int64)
    bbox = np.zeros((n, 4), np.int64)
    # x-major: the bottom edge y(x) - 1/2 left to right, the top edge y(x) + 1/2 (+ w - 1)
    # right to left; y-major: the right edge x(y) + 1/2 (+ w - 1) upwards, the left one
    # x(y) - 1/2 downwards.  Ends ordered so that each edge runs counter-clockwise.
    swap_x = xa_s > xb_s
    lx, ly = np.where(swap_x, xb_s, xa_s), np.where(swap_x, yb_s, ya_s)
    rx, ry = np.where(swap_x, xa_s, xb_s), np.where(swap_x, ya_s, yb_s)
    swap_y = ya_s > yb_s
    bx, by = np.where(swap_y, xb_s, xa_s), np.where(swap_y, yb_s, ya_s)
    tx, ty = np.where(swap_y, xa_s, xb_s), np.where(swap_y, ya_s, yb_s)
    e0x = _edge(lx, ly - _HALF, rx, ry - _HALF)
    e1x = _edge(rx, ry + _HALF + extra, lx, ly + _HALF + extra)
    e0y = _edge(bx + _HALF + extra, by, tx + _HALF + extra, ty)
    e1y = _edge(tx - _HALF, ty, bx - _HALF, by)
    for j in range(3):
        edges[:, j] = np.where(xmajor, e0x[j], e0y[j])
        edges[:, 3 + j] = np.where(xmajor, e1x[j], e1y[j])
    edges[:, 6:9] = edges[:, 0:3]            # no third edge: the first again
    # Bounding box: the run along the major axis; across it the rows (columns) whose
    # centres the two edges can hold over the run: the line's minor coordinate at the
    # run's first and last centres, -1/2 and +1/2 (+ w - 1), one fixed-point unit wider
    # for rounding (the edges decide exactly).
    with np.errstate(all="ignore"):
        m0 = np.where(xmajor, ly, bx).astype(np.float64)
        m1 = np.where(xmajor, ry, tx).astype(np.float64)
        a0 = np.where(xmajor, lx, by).astype(np.float64)
        a1 = np.where(xmajor, rx, ty).astype(np.float64)
        slope = (m1 - m0) / (a1 - a0)
        run_lo = np.where(xmajor, lo_x, lo_y).astype(np.float64) * s
        run_hi = np.where(xmajor, hi_x, hi_y).astype(np.float64) * s
        at_lo = m0 + (run_lo - a0) * slope
        at_hi = m0 + (run_hi - a0) * slope
        lo_minor = np.minimum(at_lo, at_hi) - (_HALF + 1)
        hi_minor = np.maximum(at_lo, at_hi) + (_HALF + 1 + extra)
        lo_minor = np.where(np.isfinite(lo_minor), np.ceil(lo_minor / s), 0).astype(np.int64)
        hi_minor = np.where(np.isfinite(hi_minor), np.floor(hi_minor / s), -1).astype(np.int64)
    bbox[:, 0] = np.where(xmajor, lo_x, lo_minor)
    bbox[:, 2] = np.where(xmajor, hi_x, hi_minor)
    bbox[:, 1] = np.where(xmajor, lo_minor, lo_y)
    bbox[:, 3] = np.where(xmajor, hi_minor, hi_y)
    bbox[:, 0] = np.maximum(bbox[:, 0], 0)
    bbox[:, 1] = np.maximum(bbox[:, 1], 0)
    bbox[:, 2] = np.minimum(bbox[:, 2], width - 1)
    bbox[:, 3] = np.minimum(bbox[:, 3], height - 1)
    ok &= (bbox[:, 0] <= bbox[:, 2]) & (bbox[:, 1] <= bbox[:, 3])
    # The interpolation triangles (ends, and a point one pixel away across the line)
    off = np.zeros((n, 4), np.float32)
    wa = p[:, 0, 3]
    off[:, 1] = np.where(xmajor, wa * np.float32(2.0 / height), 0)
    off[:, 0] = np.where(xmajor, 0, wa * np.float32(2.0 / width))
    pos3 = np.stack([p[:, 0], p[:, 1], p[:, 0] + off], 1).reshape(-1, 4)
    vary3 = np.stack([vary[:, 0], vary[:, 1], vary[:, 0]], 1).reshape(3 * n, vary.shape[2])
    idx3 = np.arange(3 * n, dtype=np.int32).reshape(n, 3)
    # Window-linear depth along the major axis: a plane through both ends, flat across.
    xw0, yw0, z0 = win[:, 0, 0], win[:, 0, 1], win[:, 0, 2]
    xw1, yw1, z1 = win[:, 1, 0], win[:, 1, 1], win[:, 1, 2]
    zplane = np.zeros((n, 3), np.float64)
    with np.errstate(all="ignore"):
        zx = np.where(xmajor, (z1 - z0) / (xw1 - xw0), 0.0)
        zy = np.where(xmajor, 0.0, (z1 - z0) / (yw1 - yw0))
        zc = z0 - zx * xw0 - zy * yw0
    flat = ~np.isfinite(zx) | ~np.isfinite(zy) | ~np.isfinite(zc)
    zplane[:, 0] = np.where(flat, z0, zc)
    zplane[:, 1] = np.where(flat, 0.0, zx)
    zplane[:, 2] = np.where(flat, 0.0, zy)
    ok &= np.isfinite(zplane).all(1)
    status = np.where(ok, STATUS_ONE, 0).astype(np.int8)
    ntx = -(-width // tile)
    nty = -(-height // tile)
    bbox32 = np.where(ok[:, None], bbox, 0).astype(np.int32)
    tile_start, tile_items = bin_pieces(status, np.zeros(0, np.int64), bbox32, height,
                                        tile.bit_length() - 1, ntx, nty)
    pieces = Pieces(edges, bbox32, zplane, np.arange(n, dtype=np.int32), np.ones(n, np.bool_),
                    tile_start, tile_items, ntx, nty, int(ok.sum()))
    return pieces, pos3, vary3, idx3
