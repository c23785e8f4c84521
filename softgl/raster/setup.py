"""Triangle setup: clip, project, snap, cull, edge equations.

This is the stage llvmpipe calls *setup* (``lp_setup_tri.c``, with the
clipper of ``draw_pipe_clip.c`` in front of it).  It turns clip-space
triangles into *pieces*: screen triangles in fixed point, ready for the
tile kernel.  A triangle becomes zero pieces (outside, culled, degenerate,
not finite), one piece (the common case), or up to seven pieces when it had
to be clipped.  Every piece remembers the index of the triangle it came from.

Stages, per vertex and then per triangle:

1. **Outcodes** (per vertex): one bit per frustum plane
   (``x <= w, x >= -w, y <= w, y >= -w, z >= -w, z <= w``); a triangle with
   all three vertices outside one plane is rejected.  A vertex with any bit
   set, or ``w <= 0``, needs the clipper before it can be projected.
2. **Projection and snapping** (per vertex, for vertices inside the frustum):
   GL's perspective divide and viewport transform in float32::

       x_win = (x * (1/w)) * W/2 + W/2      (the multiply-add fused, as the
       y_win = (y * (1/w)) * H/2 + H/2       llvmpipe vertex code does)
       z_win = (z * (1/w)) * 1/2 + 1/2      (glDepthRange(0, 1))

   then snapped to ``config.SUBPIXEL_BITS`` fractional bits after moving
   the origin to the centre of pixel (0, 0)::

       xf = rint((x_win - 0.5) * 256)       (round half to even, as lrintf)

   so that pixel ``(px, py)`` (GL window indices, ``py`` counted from the
   bottom row) has its centre at the integer point ``(256 px, 256 py)``.
3. **Clipping** (per triangle, only when a vertex needs it): Sutherland-
   Hodgman against each frustum plane that a vertex is outside of, in
   plane order, in float32, the way Mesa's draw module clips: a new vertex
   is ``v_out + t (v_in - v_out)`` with ``t = d_out / (d_out - d_in)``,
   always from the outside vertex towards the inside one, so two triangles
   sharing an edge get the same new vertex and stay watertight.  New
   vertices are projected with an unfused ``(x * (1/w)) * W/2 + W/2``
   (Mesa's C clipper); vertices the clipper kept keep their projection from
   step 2.  The polygon becomes a fan of pieces.  Full clipping means every
   projected vertex lies in the viewport, nothing behind the eye is ever
   projected (after near and far clipping ``w >= |z|``) and huge
   coordinates cannot overflow: window coordinates are below 2**14 pixels
   and every edge function fits int64 with room to spare.
4. **Facing and culling** per piece: the sign of the snapped fixed-point
   area (exact integer arithmetic); positive is counter-clockwise in GL
   window coordinates (y up); zero area is dropped, and ``cull`` bit 0
   drops negative areas, bit 1 positive ones (which is the front face is
   :class:`softgl.raster.state.RenderState`'s ``front_face``); bit 2 is
   GL's depth clamp, which takes the near and far planes out of steps 1-3;
   bit 3 a multisample target, whose pieces' pixel boxes are a pixel wider.
5. **Edge equations** of the counter-clockwise piece, in fixed point::

       E(px, py) = A px + B py + C,   A = -256 dy,  B = 256 dx,
       C = dy xa - dx ya              (for the edge a -> b)

   ``E >= 0`` inside.  **Fill rule**: a pixel centre exactly on an edge
   belongs to the triangle when the edge is a *left* edge (``dy < 0``) or
   a horizontal edge with the triangle above it in GL window coordinates
   (``dy == 0 and dx > 0``); other edges get ``C -= 1``.  This is the
   rule llvmpipe applies to GL framebuffers: D3D's "top-left" rule with
   the y axis running from framebuffer row 0, which is GL's *bottom* row.
   In softgl's row-0-at-top arrays a pixel on a horizontal edge goes to the
   triangle above it on screen.  Any consistent rule is watertight; this
   one makes coverage identical to llvmpipe's.
6. **Depth plane** ``z(px, py) = zc + zx px + zy py``, float64, through the
   piece's three vertices at their float (unsnapped) window positions and
   window depths: depth is linear in window coordinates (GL's ``z_w``, not
   perspective-corrected), interpolated as llvmpipe does, and clamped to
   [0, 1] (a covered pixel centre can lie a sub-pixel step outside the
   float triangle).  A sliver whose float positions are collinear uses its
   snapped positions instead.

Kernels here are ``exact_kernel``s: no fast-math, so snapping and depth are
bit-reproducible and the slow twin in :mod:`softgl.raster.reference` agrees
with them to the bit.
"""

import numpy as np
from numba import prange

from .. import config
from .._jit import exact_kernel

SUBPIXEL_BITS = config.SUBPIXEL_BITS
SUBPIXEL_SCALE = config.SUBPIXEL_SCALE

# Outcode bits, one per frustum plane in clipping order, then flags.
OUT_X_POS = 1     # x > w
OUT_X_NEG = 2     # x < -w
OUT_Y_POS = 4     # y > w
OUT_Y_NEG = 8     # y < -w
OUT_NEAR = 16     # z < -w
OUT_FAR = 32      # z > w
OUT_FRUSTUM = 63
OUT_CLIP = 64     # needs the clipper before it can be projected
OUT_BAD = 128     # a coordinate is NaN or infinite: the triangle is dropped

# Piece record layout.
#   edges  (P, 9) int64: A0 B0 C0  A1 B1 C1  A2 B2 C2  (C includes the fill-rule bias)
#   bbox   (P, 4) int32: px_min, py_min, px_max, py_max, inclusive, inside the viewport
#   zplane (P, 3) float64: zc, zx, zy
#   ids    (P,)   int32: index of the original triangle

_F32_HALF = np.float32(0.5)
_F32_SCALE = np.float32(SUBPIXEL_SCALE)
_F32_ONE = np.float32(1.0)
_MAX_POLY = 9  # 3 vertices + one per clip plane


@exact_kernel
def _fma32(a, b, c):
    # float32 a*b + c as a fused multiply-add: the float32 product is exact
    # in float64; the float64 sum is rounded once more only when the two
    # exponents are far apart, and that double rounding can change the
    # float32 result only on an exact float32 midpoint (odds ~2**-29).
    return np.float32(np.float64(a) * np.float64(b) + np.float64(c))


@exact_kernel
def viewport(x, y, z, w, half_w, half_h):
    """Divide and viewport transform of a vertex from the vertex stage (float32, fused)."""
    rw = _F32_ONE / w
    return (_fma32(x * rw, half_w, half_w), _fma32(y * rw, half_h, half_h),
            _fma32(z * rw, _F32_HALF, _F32_HALF))


@exact_kernel
def viewport_unfused(x, y, z, w, half_w, half_h):
    """Divide and viewport transform of a vertex made by the clipper (float32, unfused)."""
    rw = _F32_ONE / w
    return ((x * rw) * half_w + half_w, (y * rw) * half_h + half_h,
            (z * rw) * _F32_HALF + _F32_HALF)


@exact_kernel
def snap(v):
    """A float32 window coordinate to fixed point, origin at the centre of pixel 0."""
    return np.int64(np.rint((v - _F32_HALF) * _F32_SCALE))


@exact_kernel
def outcode(x, y, z, w):
    """Outcode bits of one clip-space vertex (float32 inputs)."""
    if not (np.isfinite(x) and np.isfinite(y) and np.isfinite(z) and np.isfinite(w)):
        return OUT_BAD | OUT_CLIP
    c = 0
    if x > w:
        c |= OUT_X_POS
    if x < -w:
        c |= OUT_X_NEG
    if y > w:
        c |= OUT_Y_POS
    if y < -w:
        c |= OUT_Y_NEG
    if z < -w:
        c |= OUT_NEAR
    if z > w:
        c |= OUT_FAR
    if c != 0 or not (w > 0):
        c |= OUT_CLIP
    return c


#: With GL's depth clamp, window depths are held within this bound before
#: interpolation (a vertex within 2**-40 of the eye plane), so every depth
#: plane and per-pixel ramp stays finite; the fragments' depths are then
#: clamped to [0, 1] as always.
DEPTH_CLAMP_LIMIT = np.float32(2.0 ** 40)
#: The culling code's bit for GL's depth clamp (RenderState.cull_bits).
CULL_DEPTH_CLAMP = 4
#: The culling code's bit for a multisample target: pieces' boxes one pixel wider
#: (softgl.raster.multisample), and no piece dropped for holding no pixel centre.
CULL_MULTISAMPLE = 8


@exact_kernel
def without_depth_planes(c, w):
    """An outcode with the near and far planes taken out (GL_DEPTH_CLAMP): the clipper
    still takes the four side planes, and a vertex with w <= 0 still needs it."""
    if (c & OUT_BAD) != 0:
        return c
    c &= ~(OUT_NEAR | OUT_FAR | OUT_CLIP)
    if c != 0 or not (w > 0):
        c |= OUT_CLIP
    return c


@exact_kernel
def clamp_depth_value(z):
    """A float32 window depth held within +-DEPTH_CLAMP_LIMIT (NaN stays NaN)."""
    return min(max(z, -DEPTH_CLAMP_LIMIT), DEPTH_CLAMP_LIMIT)


@exact_kernel(parallel=True)
def _project_vertices(pos, width, height, code, fix, win, depth_clamp):
    """Per vertex: outcode, and for projectable vertices the snapped position (``fix``)
    and the float window position relative to the centre of pixel 0 and depth
    (``win``: x_win - 0.5, y_win - 0.5, z_win).  ``depth_clamp``: GL's depth
    clamp (no near and far clipping)."""
    half_w = np.float32(0.5 * width)
    half_h = np.float32(0.5 * height)
    for i in prange(pos.shape[0]):
        x = pos[i, 0]
        y = pos[i, 1]
        z = pos[i, 2]
        w = pos[i, 3]
        c = outcode(x, y, z, w)
        if depth_clamp:
            c = without_depth_planes(c, w)
        code[i] = c
        if (c & OUT_CLIP) == 0:
            xw, yw, zw = viewport(x, y, z, w, half_w, half_h)
            if depth_clamp:
                zw = clamp_depth_value(zw)
            fix[i, 0] = snap(xw)
            fix[i, 1] = snap(yw)
            win[i, 0] = np.float64(xw) - 0.5
            win[i, 1] = np.float64(yw) - 0.5
            win[i, 2] = np.float64(zw)
        else:
            fix[i, 0] = 0
            fix[i, 1] = 0
            win[i, 0] = 0.0
            win[i, 1] = 0.0
            win[i, 2] = 0.0


@exact_kernel
def is_top_left(dx, dy):
    """Fill rule for the edge (dx, dy) of a counter-clockwise piece (module docstring)."""
    return dy < 0 or (dy == 0 and dx > 0)


@exact_kernel
def _depth_plane(x0, y0, z0, x1, y1, z1, x2, y2, z2):
    """(zc, zx, zy, ok) of the plane z = zc + zx x + zy y through three points (float64)."""
    ex1 = x1 - x0
    ey1 = y1 - y0
    ex2 = x2 - x0
    ey2 = y2 - y0
    det = ex1 * ey2 - ex2 * ey1
    dz1 = z1 - z0
    dz2 = z2 - z0
    zx = (dz1 * ey2 - dz2 * ey1) / det
    zy = (dz2 * ex1 - dz1 * ex2) / det
    zc = z0 - zx * x0 - zy * y0
    ok = det != 0.0 and np.isfinite(zc) and np.isfinite(zx) and np.isfinite(zy)
    return zc, zx, zy, ok


@exact_kernel
def _emit_piece(v0, v1, v2, cull, width, height, slot, tid, edges, bbox, zplane, ids, ccw):
    """Cull, bound and store one triangle in ``slot``; returns 1, or 0 if it draws nothing.

    Each vertex is ``(xf, yf, x, y, z)``: snapped fixed-point position, float
    window position relative to the centre of pixel 0, and window depth.
    """
    x0 = v0[0]
    y0 = v0[1]
    x1 = v1[0]
    y1 = v1[1]
    x2 = v2[0]
    y2 = v2[1]
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    if area == 0 or ((cull & 1) != 0 and area < 0) or ((cull & 2) != 0 and area > 0):
        return 0
    # Pixel bounding box: centres (256 px) inside [min, max] of the vertices; with
    # multisampling a pixel more each way, whose samples may lie inside.
    g = 1 if (cull & CULL_MULTISAMPLE) != 0 else 0
    xmin = min(x0, min(x1, x2))
    xmax = max(x0, max(x1, x2))
    ymin = min(y0, min(y1, y2))
    ymax = max(y0, max(y1, y2))
    bx0 = max(((xmin + (SUBPIXEL_SCALE - 1)) >> SUBPIXEL_BITS) - g, 0)
    bx1 = min((xmax >> SUBPIXEL_BITS) + g, width - 1)
    by0 = max(((ymin + (SUBPIXEL_SCALE - 1)) >> SUBPIXEL_BITS) - g, 0)
    by1 = min((ymax >> SUBPIXEL_BITS) + g, height - 1)
    if bx0 > bx1 or by0 > by1:
        return 0
    if area < 0:  # a back face that is drawn: make it counter-clockwise
        x1, y1, x2, y2 = x2, y2, x1, y1
    # Edge equations for 0->1, 1->2, 2->0 with the fill-rule bias.
    xa = x0
    ya = y0
    xb = x1
    yb = y1
    for e in range(3):
        if e == 1:
            xa, ya, xb, yb = x1, y1, x2, y2
        elif e == 2:
            xa, ya, xb, yb = x2, y2, x0, y0
        dx = xb - xa
        dy = yb - ya
        c = dy * xa - dx * ya
        if not is_top_left(dx, dy):
            c -= 1
        edges[slot, 3 * e] = -dy * SUBPIXEL_SCALE
        edges[slot, 3 * e + 1] = dx * SUBPIXEL_SCALE
        edges[slot, 3 * e + 2] = c
    bbox[slot, 0] = bx0
    bbox[slot, 1] = by0
    bbox[slot, 2] = bx1
    bbox[slot, 3] = by1
    # Window-linear depth plane through the float window positions (as GL
    # interpolates z_w between the vertices; a sliver whose float positions
    # are collinear falls back to the snapped ones).
    zc, zx, zy, ok = _depth_plane(v0[2], v0[3], v0[4], v1[2], v1[3], v1[4], v2[2], v2[3], v2[4])
    if not ok:
        s = 1.0 / SUBPIXEL_SCALE
        zc, zx, zy, ok = _depth_plane(v0[0] * s, v0[1] * s, v0[4], v1[0] * s, v1[1] * s, v1[4],
                                      v2[0] * s, v2[1] * s, v2[4])
    zplane[slot, 0] = zc
    zplane[slot, 1] = zx
    zplane[slot, 2] = zy
    ids[slot] = tid
    ccw[slot] = area > 0     # the winding, for front-facing tests (stencil)
    return 1


@exact_kernel
def plane_distance(k, x, y, z, w):
    """Signed float32 distance to frustum plane k (inside when >= 0)."""
    if k == 0:
        return w - x
    if k == 1:
        return x + w
    if k == 2:
        return w - y
    if k == 3:
        return y + w
    if k == 4:
        return z + w
    return w - z


@exact_kernel
def clip_polygon(planes, poly, orig, tmp, tmp_orig):
    """Clip the triangle in ``poly[:3]`` (float32 clip coords) against ``planes``.

    ``planes`` is a bit mask of frustum planes (outcode bits), clipped in
    bit order.  ``orig[i]`` is the original vertex number of polygon vertex
    i (-1 for a vertex made by the clipper).  Both arrays are rewritten in
    place with the convex result; returns its vertex count (< 3: nothing
    left).  ``tmp``/``tmp_orig`` are scratch of the same shapes.
    """
    n = 3
    src = poly
    dst = tmp
    src_o = orig
    dst_o = tmp_orig
    swapped = False
    for k in range(6):
        if (planes >> k) & 1 == 0:
            continue
        m = 0
        for i in range(n):
            j = i + 1 if i + 1 < n else 0
            da = plane_distance(k, src[i, 0], src[i, 1], src[i, 2], src[i, 3])
            db = plane_distance(k, src[j, 0], src[j, 1], src[j, 2], src[j, 3])
            if da >= 0:
                for c in range(4):
                    dst[m, c] = src[i, c]
                dst_o[m] = src_o[i]
                m += 1
            if (da >= 0) != (db >= 0):
                # From the outside vertex towards the inside one, so a shared
                # edge gives the same point whichever triangle clips it.
                if da >= 0:
                    p_in, p_out, d_in, d_out = i, j, da, db
                else:
                    p_in, p_out, d_in, d_out = j, i, db, da
                t = d_out / (d_out - d_in)
                for c in range(4):
                    dst[m, c] = src[p_out, c] + t * (src[p_in, c] - src[p_out, c])
                dst_o[m] = -1
                m += 1
        n = m
        src, dst = dst, src
        src_o, dst_o = dst_o, src_o
        swapped = not swapped
        if n < 3:
            return 0
    if swapped:
        for i in range(n):
            for c in range(4):
                poly[i, c] = src[i, c]
            orig[i] = src_o[i]
    return n


@exact_kernel
def _clipped_vertex(poly, orig, i, code, fix, win, half_w, half_h, depth_clamp):
    """(ok, (xf, yf, x, y, z)) of polygon vertex i (see :func:`_emit_piece`)."""
    o = orig[i]
    bad = (np.int64(0), np.int64(0), 0.0, 0.0, 0.0)
    if o >= 0:
        # A vertex the clipper kept: inside every plane, projected in step 2
        # (unless w == 0, which the clipper cannot move).
        if (code[o] & OUT_CLIP) != 0:
            return False, bad
        return True, (fix[o, 0], fix[o, 1], win[o, 0], win[o, 1], win[o, 2])
    w = poly[i, 3]
    if not (w > 0):
        return False, bad
    xw, yw, zw = viewport_unfused(poly[i, 0], poly[i, 1], poly[i, 2], w, half_w, half_h)
    if depth_clamp:
        zw = clamp_depth_value(zw)
    if not (np.isfinite(xw) and np.isfinite(yw) and np.isfinite(zw)):
        return False, bad
    # A vertex the clipper made lies on the viewport's boundary in exact
    # arithmetic; with float32 intersections of huge coordinates it can land
    # far outside, where its fixed-point position would overflow.  Clamp it
    # to one pixel beyond the viewport (a no-op for every ordinary triangle).
    xw = clamp_window(xw, 2.0 * half_w)
    yw = clamp_window(yw, 2.0 * half_h)
    return True, (snap(xw), snap(yw), np.float64(xw) - 0.5, np.float64(yw) - 0.5, np.float64(zw))


@exact_kernel
def clamp_window(v, size):
    """A float32 window coordinate clamped to [-1, size + 1] (see :func:`_clipped_vertex`)."""
    return min(max(v, np.float32(-1.0)), np.float32(size + 1.0))


@exact_kernel
def _vertex(fix, win, i):
    return (fix[i, 0], fix[i, 1], win[i, 0], win[i, 1], win[i, 2])


@exact_kernel
def _clipped_pieces(t, pos, indices, code, fix, win, width, height, cull, base,
                    edges, bbox, zplane, ids, ccw):
    """Clip triangle t (finite, not trivially outside) and store its pieces from slot base on.

    Returns the number of pieces.  Allocates its small polygon buffers: this
    path only runs for triangles that cross the frustum.
    """
    i0 = indices[t, 0]
    i1 = indices[t, 1]
    i2 = indices[t, 2]
    c0 = code[i0]
    c1 = code[i1]
    c2 = code[i2]
    poly = np.empty((_MAX_POLY + 1, 4), np.float32)
    tmp = np.empty((_MAX_POLY + 1, 4), np.float32)
    orig = np.empty(_MAX_POLY + 1, np.int64)
    tmp_orig = np.empty(_MAX_POLY + 1, np.int64)
    for c in range(4):
        poly[0, c] = pos[i0, c]
        poly[1, c] = pos[i1, c]
        poly[2, c] = pos[i2, c]
    orig[0] = i0
    orig[1] = i1
    orig[2] = i2
    n = clip_polygon((c0 | c1 | c2) & OUT_FRUSTUM, poly, orig, tmp, tmp_orig)
    if n < 3:
        return 0
    half_w = np.float32(0.5 * width)
    half_h = np.float32(0.5 * height)
    dc = (cull & CULL_DEPTH_CLAMP) != 0
    oka, va = _clipped_vertex(poly, orig, 0, code, fix, win, half_w, half_h, dc)
    if not oka:
        return 0
    count = 0
    okb, vb = _clipped_vertex(poly, orig, 1, code, fix, win, half_w, half_h, dc)
    for k in range(2, n):
        okc, vc = _clipped_vertex(poly, orig, k, code, fix, win, half_w, half_h, dc)
        if okb and okc:
            count += _emit_piece(va, vb, vc, cull, width, height, base + count, t,
                                 edges, bbox, zplane, ids, ccw)
        okb, vb = okc, vc
    return count


#: A clipped triangle's pieces take at most this many slots (fan of a 9-gon).
MAX_PIECES = _MAX_POLY - 2

STATUS_NONE = 0   # nothing to draw (outside, culled, degenerate, not finite)
STATUS_ONE = 1    # one piece, in slot t
STATUS_CLIP = 2   # needs the clipper: its pieces go to the clipped slots


@exact_kernel(parallel=True)
def _count_may_clip(indices, code):
    """Triangles that will go to the clipper (an upper bound on pass 2's work)."""
    n = 0
    for t in prange(indices.shape[0]):
        c0 = code[indices[t, 0]]
        c1 = code[indices[t, 1]]
        c2 = code[indices[t, 2]]
        if ((c0 | c1 | c2) & OUT_CLIP) != 0 and (c0 & c1 & c2 & OUT_FRUSTUM) == 0:
            n += 1
    return n


@exact_kernel(parallel=True)
def _setup_unclipped(pos, indices, code, fix, win, width, height, cull, status,
                     edges, bbox, zplane, ids, ccw):
    """Pass 1, per triangle: the common case writes its piece into slot t."""
    for t in prange(indices.shape[0]):
        i0 = indices[t, 0]
        i1 = indices[t, 1]
        i2 = indices[t, 2]
        c0 = code[i0]
        c1 = code[i1]
        c2 = code[i2]
        if ((c0 | c1 | c2) & OUT_BAD) != 0 or (c0 & c1 & c2 & OUT_FRUSTUM) != 0:
            status[t] = STATUS_NONE
        elif ((c0 | c1 | c2) & OUT_CLIP) != 0:
            status[t] = STATUS_CLIP
        else:
            status[t] = _emit_piece(_vertex(fix, win, i0), _vertex(fix, win, i1),
                                    _vertex(fix, win, i2), cull, width, height, t, t,
                                    edges, bbox, zplane, ids, ccw)


@exact_kernel(parallel=True)
def _setup_clipped(pos, indices, code, fix, win, width, height, cull, clipped, first_slot,
                   counts, edges, bbox, zplane, ids, ccw):
    """Pass 2, per clipped triangle k: pieces into slots first_slot + MAX_PIECES * k + j."""
    for k in prange(clipped.shape[0]):
        counts[k] = _clipped_pieces(clipped[k], pos, indices, code, fix, win, width, height,
                                    cull, first_slot + MAX_PIECES * k, edges, bbox, zplane, ids,
                                    ccw)
