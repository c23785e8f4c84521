"""Primitive assembly: GL's triangle modes as the (T, 3) index arrays the rasterizer draws.

``draw(..., mode=...)`` takes GL's ``GL_TRIANGLES`` (the default: ``indices``
(T, 3)), ``GL_TRIANGLE_STRIP`` and ``GL_TRIANGLE_FAN`` (``indices`` a 1-D
int32 list of vertices, as ``glDrawElements`` reads one, or None for the
vertices in order, as ``glDrawArrays``).  The triangles keep GL's vertex
order, so the winding, and with it culling, is GL's:

* strip, triangle i: ``(v[i], v[i+1], v[i+2])`` for even i and
  ``(v[i+1], v[i], v[i+2])`` for odd i;
* fan, triangle i: ``(v[0], v[i+1], v[i+2])``.

Both put the vertex that GL calls provoking (the last, by default) last.
Fewer than three vertices draw nothing; there is no primitive restart.

``GL_POINTS`` (``mode="points"``, ``indices`` 1-D or None as for strips):
each point is the square of side ``point_size`` (gl_PointSize, one number
or one per vertex) centred on its window position, and covers the pixels
whose centres lie inside it, the left and bottom edges included, the
right and top ones not (the triangles' fill rule: the square is drawn as
two triangles in window space, so it is watertight).  As GL: a point
whose vertex lies outside the clip volume (its near and far planes not
counted with the depth clamp) is discarded whole (one inside
it is drawn as far as the viewport goes); its depth is its vertex's;
sizes below 1 draw as 1; points are front faces, never culled, and take
no polygon offset.  The fragment function's ``v`` holds the vertex's
varyings and then ``gl_PointCoord`` (s, t): (0, 0) at the square's upper
left corner, as GL's default ``GL_UPPER_LEFT`` origin.
"""

import numpy as np

MODES = ("triangles", "triangle_strip", "triangle_fan", "points", "lines", "line_strip",
         "line_loop")


def assemble(mode, indices, vertex_count):
    """``indices`` of ``mode`` as (T, 3) int32 triangles (``indices`` itself for triangles)."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {list(MODES)}, got {mode!r}")
    if mode == "triangles":
        return indices
    if mode == "points":
        raise ValueError("points are squares, not triangles of their vertices: point_quads")
    if mode.startswith("line"):
        raise ValueError("lines are segments, not triangles: softgl.raster.lines")
    v = vertex_list(mode, indices, vertex_count)
    t = max(v.shape[0] - 2, 0)
    tris = np.empty((t, 3), np.int32)
    if mode == "triangle_strip":
        k = np.arange(t)
        odd = (k % 2).astype(bool)
        tris[:, 0] = np.where(odd, v[k + 1], v[k])
        tris[:, 1] = np.where(odd, v[k], v[k + 1])
        tris[:, 2] = v[k + 2]
    else:
        tris[:, 0] = v[0] if t else 0
        tris[:, 1] = v[1:t + 1]
        tris[:, 2] = v[2:t + 2]
    return tris


def vertex_list(mode, indices, vertex_count):
    """The 1-D int32 vertex list of a strip, fan, point or line draw (None: every vertex
    in order)."""
    if indices is None:
        return np.arange(vertex_count, dtype=np.int32)
    v = np.asarray(indices)
    if v.ndim != 1:
        raise ValueError(f"indices of a {mode} draw must be a 1-D array of vertex indices, got "
                         f"shape {v.shape}")
    if v.dtype != np.int32:
        raise ValueError(f"indices must be int32, got {v.dtype}")
    if v.size and (v.min() < 0 or v.max() >= vertex_count):
        raise ValueError(f"indices must lie in [0, {vertex_count}), got [{v.min()}, {v.max()}]")
    return v


def point_size_array(point_size, vertex_count):
    """``point_size`` (a number or one per vertex) as (N,) float64, each at least 1."""
    sizes = np.asarray(point_size, np.float64) if not isinstance(point_size, (str, bytes)) \
        else np.array(np.nan)
    if sizes.ndim == 0:
        sizes = np.full(vertex_count, float(sizes))
    if sizes.shape != (vertex_count,) or not np.isfinite(sizes).all():
        raise ValueError(f"point_size must be a finite number or {vertex_count} of them (one per "
                         f"vertex), got {np.shape(point_size)}")
    return np.maximum(sizes, 1.0)


def point_quads(pos_clip, varyings, vertices, sizes, width, height, depth_clamp=False):
    """Points as window-space squares of two counter-clockwise triangles each.

    Returns ``(pos, varyings, indices)``: clip positions with w = 1 of the
    squares' corners, the points' varyings with ``gl_PointCoord`` after
    them, and (2 P, 3) int32 triangles, for the points whose vertex lies
    inside the clip volume (with ``depth_clamp``, GL's, without its near and
    far planes).
    """
    p = pos_clip[vertices].astype(np.float32)
    x, y, z, w = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    with np.errstate(all="ignore"):
        inside = np.isfinite(p).all(axis=1) & (w > 0) & (np.abs(x) <= w) & (np.abs(y) <= w) \
            & ((np.abs(z) <= w) | bool(depth_clamp))
        rw = np.float32(1.0) / w
        ndc = np.stack([x * rw, y * rw, z * rw], 1)[inside]       # as the setup divides
    keep = vertices[inside]
    n = keep.shape[0]
    half = (sizes[keep] / 2)[:, None]
    # the corners in window coordinates (float64), then back to NDC at w = 1
    xw = (ndc[:, 0].astype(np.float64) + 1.0) * (width / 2)
    yw = (ndc[:, 1].astype(np.float64) + 1.0) * (height / 2)
    cx = np.concatenate([xw[:, None] - half, xw[:, None] + half], 1)[:, [0, 1, 1, 0]]
    cy = np.concatenate([yw[:, None] - half, yw[:, None] + half], 1)[:, [0, 0, 1, 1]]
    pos = np.empty((n, 4, 4), np.float32)
    pos[..., 0] = cx / (width / 2) - 1.0
    pos[..., 1] = cy / (height / 2) - 1.0
    pos[..., 2] = ndc[:, 2:3]
    pos[..., 3] = 1.0
    nv = varyings.shape[1]
    vary = np.empty((n, 4, nv + 2), np.float32)
    vary[..., :nv] = varyings[keep][:, None, :]
    vary[..., nv] = np.array([0.0, 1.0, 1.0, 0.0], np.float32)       # s: left to right
    vary[..., nv + 1] = np.array([1.0, 1.0, 0.0, 0.0], np.float32)   # t: top (upper left) is 0
    return pos.reshape(-1, 4), vary.reshape(-1, nv + 2), quad_triangles(n)


def quad_triangles(n):
    """(2 n, 3) int32: quads of four vertices each (4 q .. 4 q + 3, counter-clockwise) as
    two triangles each."""
    base = 4 * np.arange(n, dtype=np.int32)[:, None]
    return np.concatenate([base + np.array([0, 1, 2], np.int32),
                           base + np.array([0, 2, 3], np.int32)], 1).reshape(-1, 3)
