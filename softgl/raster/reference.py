"""The slow, obvious rasterizer: the oracle the tiled one is tested against.

Plain Python and NumPy, one triangle at a time, no Numba, no tiles, no
spans: clip (same planes, same float32 formulas), project and snap (same
float32 formulas), then test **every pixel centre of the bounding box**
against the three edge functions and depth-test the covered ones in
submission order.  It follows the conventions of :mod:`softgl.raster`
step by step (see :mod:`softgl.raster.setup`), with Python integers for
the fixed-point arithmetic (they cannot overflow), so for any input the
tiled rasterizer must give the same ``tri_id`` and ``depth`` to the bit.

Use it only on small inputs (tests): it costs milliseconds per triangle.
"""

from __future__ import annotations

import numpy as np

from .. import config

_BITS = config.SUBPIXEL_BITS
_ONE = config.SUBPIXEL_SCALE
_F32 = np.float32


def _project(x, y, z, w, width, height, fused):
    """GL perspective divide and viewport transform, float32 as in the kernels.

    ``fused``: the multiply-add is rounded once (vertices from the vertex
    stage) or twice (vertices made by the clipper); see setup.py.
    """
    x, y, z, w = _F32(x), _F32(y), _F32(z), _F32(w)
    half_w, half_h, half = _F32(0.5 * width), _F32(0.5 * height), _F32(0.5)
    with np.errstate(all="ignore"):
        rw = _F32(1.0) / w
        if fused:
            def mad(a, b, c):
                return _F32(float(a) * float(b) + float(c))
        else:
            def mad(a, b, c):
                return a * b + c
        return mad(x * rw, half_w, half_w), mad(y * rw, half_h, half_h), mad(z * rw, half, half)


def _snap(v):
    with np.errstate(all="ignore"):
        return int(np.rint((_F32(v) - _F32(0.5)) * _F32(_ONE)))


# The frustum planes in clipping order: signed distance, inside when >= 0.
_PLANES = (lambda v: v[3] - v[0], lambda v: v[0] + v[3], lambda v: v[3] - v[1],
           lambda v: v[1] + v[3], lambda v: v[2] + v[3], lambda v: v[3] - v[2])


def _outside(v, depth_clamp=False):
    """Set of planes the float32 vertex v is outside of (not near and far with GL's
    depth clamp)."""
    return {k for k, dist in enumerate(_PLANES) if dist(v) < 0 and not (depth_clamp and k >= 4)}


def clip_triangle(vs, planes):
    """Sutherland-Hodgman in float32 against ``planes`` (in order).

    Returns a list of (vertex, original index or None).
    """
    poly = [(v, i) for i, v in enumerate(vs)]
    for k in sorted(planes):
        dist = _PLANES[k]
        out = []
        for i in range(len(poly)):
            (a, ia), (b, ib) = poly[i], poly[(i + 1) % len(poly)]
            da, db = dist(a), dist(b)
            if da >= 0:
                out.append((a, ia))
            if (da >= 0) != (db >= 0):
                v_in, v_out, d_in, d_out = (a, b, da, db) if da >= 0 else (b, a, db, da)
                t = d_out / (d_out - d_in)
                out.append((tuple(v_out[c] + t * (v_in[c] - v_out[c]) for c in range(4)), None))
        poly = out
        if len(poly) < 3:
            return []
    return poly


def _fixed(v, width, height, fused, depth_clamp=False):
    """(ok, xf, yf, x, y, z_win) of one clip vertex; not ok if it cannot be projected.

    ``xf, yf`` fixed point, ``x, y`` the float window position relative to
    the centre of pixel 0.
    """
    if not (v[3] > 0):
        return False, 0, 0, 0.0, 0.0, 0.0
    xw, yw, zw = _project(*v, width, height, fused)
    if depth_clamp:       # as setup.clamp_depth_value
        limit = _F32(2.0 ** 40)
        zw = zw if np.isnan(zw) else min(max(zw, -limit), limit)
    if not (np.isfinite(xw) and np.isfinite(yw) and np.isfinite(zw)):
        return False, 0, 0, 0.0, 0.0, 0.0
    # Clipping leaves every vertex in the viewport; float rounding of huge
    # inputs can push one out, so clamp to one pixel beyond it, as setup does.
    xw = min(max(xw, _F32(-1.0)), _F32(width + 1.0))
    yw = min(max(yw, _F32(-1.0)), _F32(height + 1.0))
    return True, _snap(xw), _snap(yw), float(xw) - 0.5, float(yw) - 0.5, float(zw)


def screen_pieces(pos_clip, indices, width, height, cull_back=False):
    """Clip, project, snap and cull: a list of (t, [(xf, yf, x, y, z_win)] * 3) pieces.

    ``cull_back``: True (or 1) drops clockwise pieces, 2 counter-clockwise
    ones, 3 both; bit 4 is GL's depth clamp (the setup's culling bits)."""
    clamp = (int(cull_back) & 4) != 0
    pieces = []
    for t, tri in enumerate(np.asarray(indices)):
        vs = [tuple(_F32(c) for c in pos_clip[i]) for i in tri]
        if not all(np.isfinite(c) for v in vs for c in v):
            continue
        outs = [_outside(v, clamp) for v in vs]
        if outs[0] & outs[1] & outs[2]:
            continue                    # all outside one plane
        if not (outs[0] | outs[1] | outs[2]) and all(v[3] > 0 for v in vs):
            polygon = [_fixed(v, width, height, True, clamp) for v in vs]
        else:
            polygon = [_fixed(v, width, height, orig is not None, clamp)
                       for v, orig in clip_triangle(vs, outs[0] | outs[1] | outs[2])]
        if not polygon or not polygon[0][0]:
            continue
        for k in range(2, len(polygon)):
            b, c = polygon[k - 1], polygon[k]
            if not (b[0] and c[0]):
                continue
            fixed = [polygon[0][1:], b[1:], c[1:]]
            area = _area(fixed)
            cull = int(cull_back)
            if area != 0 and not ((cull & 1 and area < 0) or (cull & 2 and area > 0)):
                pieces.append((t, fixed))
    return pieces


def _area(fixed):
    (x0, y0, *_), (x1, y1, *_), (x2, y2, *_) = fixed
    return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)


def _top_left(dx, dy):
    return dy < 0 or (dy == 0 and dx > 0)


def _plane(points):
    """(zc, zx, zy, ok): the plane z = zc + zx x + zy y through three (x, y, z)."""
    (x0, y0, z0), (x1, y1, z1), (x2, y2, z2) = points
    ex1, ey1, ex2, ey2 = x1 - x0, y1 - y0, x2 - x0, y2 - y0
    det = ex1 * ey2 - ex2 * ey1
    dz1, dz2 = z1 - z0, z2 - z0
    with np.errstate(all="ignore"):
        zx = np.float64(dz1 * ey2 - dz2 * ey1) / det
        zy = np.float64(dz2 * ex1 - dz1 * ex2) / det
        zc = z0 - zx * x0 - zy * y0
    ok = det != 0.0 and np.isfinite(zc) and np.isfinite(zx) and np.isfinite(zy)
    return float(zc), float(zx), float(zy), ok


def piece_coverage(fixed, width, height):
    """Covered pixels of one snapped piece: (py, px) index arrays and depths (float32)."""
    area = _area(fixed)
    if area < 0:
        fixed = [fixed[0], fixed[2], fixed[1]]
        area = -area
    xs = [v[0] for v in fixed]
    ys = [v[1] for v in fixed]
    bx0 = max(-((-min(xs)) // _ONE), 0)
    bx1 = min(max(xs) // _ONE, width - 1)
    by0 = max(-((-min(ys)) // _ONE), 0)
    by1 = min(max(ys) // _ONE, height - 1)
    if bx0 > bx1 or by0 > by1:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.float32)
    py, px = np.mgrid[by0:by1 + 1, bx0:bx1 + 1]
    py = py.ravel().astype(np.int64)
    px = px.ravel().astype(np.int64)
    inside = np.ones(px.shape, bool)
    for a, b in ((0, 1), (1, 2), (2, 0)):
        xa, ya, xb, yb = xs[a], ys[a], xs[b], ys[b]
        dx, dy = xb - xa, yb - ya
        # Edge function at the pixel centre (256 px, 256 py); inside when >= 0.
        e = dx * (py * _ONE - ya) - dy * (px * _ONE - xa)
        if not _top_left(dx, dy):
            e = e - 1
        inside &= e >= 0
    px, py = px[inside], py[inside]
    # Window-linear depth through the float vertex positions, as in setup.py
    # (the snapped positions for a sliver that is collinear in float).
    zc, zx, zy, ok = _plane([v[2:] for v in fixed])
    if not ok:
        zc, zx, zy, ok = _plane([(v[0] / _ONE, v[1] / _ONE, v[4]) for v in fixed])
    # A float32 ramp from the depth at the first column of the pixel's tile.
    anchor = (px // config.TILE_SIZE) * config.TILE_SIZE
    zb = ((zc + zy * py.astype(np.float64)) + zx * anchor.astype(np.float64)).astype(np.float32)
    z = zb + np.float32(zx) * (px - anchor).astype(np.float32)
    z = np.where(z < np.float32(0.0), np.float32(0.0), z)
    z = np.where(z > np.float32(1.0), np.float32(1.0), z).astype(np.float32)
    return py, px, z


def rasterize_ref(pos_clip, indices, width, height, *, cull_back=False, depth_func="less",
                  depth_write=True, id_base=0, tri_id=None, depth=None):
    """Reference visibility buffer: returns (tri_id (H, W) int32, depth (H, W) float32)."""
    if tri_id is None:
        tri_id = np.full((height, width), -1, np.int32)
    if depth is None:
        depth = np.ones((height, width), np.float32)
    for t, fixed in screen_pieces(pos_clip, indices, width, height, cull_back):
        py, px, z = piece_coverage(fixed, width, height)
        rows = height - 1 - py
        for r, c, zz in zip(rows, px, z):
            d = depth[r, c]
            ok = {"less": zz < d, "lequal": zz <= d, "always": True}[depth_func]
            if ok:
                if depth_write:
                    depth[r, c] = zz
                tri_id[r, c] = id_base + t
    return tri_id, depth


def coverage_count_ref(pos_clip, indices, width, height, *, cull_back=False):
    """How many pieces cover each pixel (H, W) int32, no depth test."""
    count = np.zeros((height, width), np.int32)
    for _t, fixed in screen_pieces(pos_clip, indices, width, height, cull_back):
        py, px, _ = piece_coverage(fixed, width, height)
        np.add.at(count, (height - 1 - py, px), 1)
    return count
