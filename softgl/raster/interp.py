"""Perspective-correct barycentrics from homogeneous edge functions.

Shading kernels do not get barycentrics from the rasterizer; they recompute
them per pixel from a per-triangle record made by :func:`triangle_setup`
(Olano and Greer, "Triangle scan conversion using 2D homogeneous
coordinates", 1997).

The record.  For the triangle's clip vertices ``(x_i, y_i, z_i, w_i)`` let
``X_i = (x_i + w_i) W/2`` and ``Y_i = (y_i + w_i) H/2`` (the viewport
transform without the divide, so ``X_i / w_i`` is the window x) and::

        | X0 X1 X2 |                 | a0 b0 c0 |
    M = | Y0 Y1 Y2 |,      M^-1  =   | a1 b1 c1 |
        | w0 w1 w2 |                 | a2 b2 c2 |

A point of the triangle with perspective-correct barycentrics ``b`` (so
that any varying is ``sum b_i v_i``) projects to window ``(x, y)`` with
``M b = w (x, y, 1)``, where ``w = sum b_i w_i``.  Hence the three
*homogeneous edge functions* ``k_i(x, y) = a_i x + b_i y + c_i`` are
``b_i / w``: they are linear in window coordinates, their sum is ``1/w``,
and ``b_i = k_i / (k_0 + k_1 + k_2)``.  No vertex is ever divided by its
``w``, so the record is valid for triangles that cross the near plane or
have vertices behind the eye: it describes the original triangle, whatever
pieces the clipper cut it into.  The window depth is linear too:
``z_ndc = sum k_i z_i``.

Coordinates.  ``(x, y)`` are **GL window coordinates**, y up, the values
of ``gl_FragCoord.xy``: the centre of array pixel ``(row r, column c)`` of
an ``H``-row image is ``(c + 0.5, H - r - 0.5)`` (:func:`pixel_center`).
Derivatives are with respect to those window coordinates, so ``d/dy`` is
GLSL's ``dFdy`` (towards the top of the image), not towards increasing row.

Precision.  The record is **float64** (T, 9).  The matrix entries grow
with ``w`` and the window size, a far-away sliver has a nearly singular
``M``, and ``k_i`` near an edge is a difference of terms of size
``|a_i x|``; float32 would lose several bits of ``b`` on large screens
and small triangles.  The evaluation costs three fused multiply-adds per
``k_i`` either way, and 72 bytes per triangle is cheap next to a frame.
Kernels that interpolate in float32 convert the barycentrics once.
A degenerate triangle (``det M == 0``, an edge-on triangle, which covers
no pixels anyway) gets constant barycentrics (1/3, 1/3, 1/3).
"""

from typing import NamedTuple

import numpy as np
from numba import prange

from .._jit import kernel, parallel_kernel
from ..buffers import out_array
from .spans import NO_MASK, row_fragments
from .visibility import _check_geometry

_THIRD = 1.0 / 3.0


@kernel
def pixel_center(row, col, height):
    """GL window coordinates ``(x, y)`` of the centre of array pixel (row, col)."""
    return col + 0.5, height - row - 0.5


@parallel_kernel
def _triangle_setup(pos, indices, half_w, half_h, out):
    for t in prange(indices.shape[0]):
        i0 = indices[t, 0]
        i1 = indices[t, 1]
        i2 = indices[t, 2]
        w0 = np.float64(pos[i0, 3])
        w1 = np.float64(pos[i1, 3])
        w2 = np.float64(pos[i2, 3])
        m00 = (np.float64(pos[i0, 0]) + w0) * half_w
        m01 = (np.float64(pos[i1, 0]) + w1) * half_w
        m02 = (np.float64(pos[i2, 0]) + w2) * half_w
        m10 = (np.float64(pos[i0, 1]) + w0) * half_h
        m11 = (np.float64(pos[i1, 1]) + w1) * half_h
        m12 = (np.float64(pos[i2, 1]) + w2) * half_h
        m20 = w0
        m21 = w1
        m22 = w2
        # Cofactors (the adjugate, transposed into the inverse's rows).
        r00 = m11 * m22 - m12 * m21
        r01 = m02 * m21 - m01 * m22
        r02 = m01 * m12 - m02 * m11
        r10 = m12 * m20 - m10 * m22
        r11 = m00 * m22 - m02 * m20
        r12 = m02 * m10 - m00 * m12
        r20 = m10 * m21 - m11 * m20
        r21 = m01 * m20 - m00 * m21
        r22 = m00 * m11 - m01 * m10
        det = m00 * r00 + m01 * r10 + m02 * r20
        if det != 0.0 and np.isfinite(det):
            inv = 1.0 / det
            out[t, 0] = r00 * inv
            out[t, 1] = r01 * inv
            out[t, 2] = r02 * inv
            out[t, 3] = r10 * inv
            out[t, 4] = r11 * inv
            out[t, 5] = r12 * inv
            out[t, 6] = r20 * inv
            out[t, 7] = r21 * inv
            out[t, 8] = r22 * inv
        else:
            for j in range(9):
                out[t, j] = 0.0
            out[t, 2] = _THIRD
            out[t, 5] = _THIRD
            out[t, 8] = _THIRD


def triangle_setup(pos_clip, indices, width, height, out=None):
    """Per-triangle homogeneous edge functions, (T, 9) float64.

    ``pos_clip`` (N, 4) float32 clip positions and ``indices`` (T, 3) int32
    as given to :func:`softgl.raster.rasterize`; ``width, height`` is the
    viewport.  Row ``t`` is ``(a0, b0, c0, a1, b1, c1, a2, b2, c2)``, the
    rows of ``M^-1`` (module docstring).  ``out``, if given, is a (T, 9)
    float64 C-contiguous array to write into (reused across frames).
    """
    pos_clip, indices = _check_geometry(pos_clip, indices)
    out = out_array(out, (indices.shape[0], 9), np.float64, "triangle_setup")
    if indices.shape[0]:
        _triangle_setup(pos_clip, indices, 0.5 * float(width), 0.5 * float(height), out)
    return out


@kernel
def barycentrics(setup, t, x, y):
    """Perspective-correct barycentrics ``(b0, b1, b2)`` of triangle t at window (x, y).

    ``x, y`` are GL window coordinates (``gl_FragCoord.xy``, y up).  The
    sum is 1; interpolate a varying as ``b0*v[i0] + b1*v[i1] + b2*v[i2]``.
    float64 in, float64 out.
    """
    k0 = setup[t, 0] * x + setup[t, 1] * y + setup[t, 2]
    k1 = setup[t, 3] * x + setup[t, 4] * y + setup[t, 5]
    k2 = setup[t, 6] * x + setup[t, 7] * y + setup[t, 8]
    inv = 1.0 / (k0 + k1 + k2)
    return k0 * inv, k1 * inv, k2 * inv


@kernel(inline="always")
def vertex_weights(setup, indices, t, x, y):
    """``(f0, f1, f2, i0, i1, i2)``: triangle t's float32 barycentrics at (x, y) and its vertices.

    A varying ``v`` interpolates as ``f0 * v[i0] + f1 * v[i1] + f2 * v[i2]``,
    in float32 as GLSL does (:func:`interpolate3` writes that out).
    """
    b0, b1, b2 = barycentrics(setup, t, x, y)
    return (np.float32(b0), np.float32(b1), np.float32(b2),
            indices[t, 0], indices[t, 1], indices[t, 2])


@kernel(inline="always")
def interpolate3(attr, w):
    """The 3-vector varying ``attr`` (N, >=3) interpolated with :func:`vertex_weights`' ``w``."""
    f0, f1, f2, i0, i1, i2 = w
    return (f0 * attr[i0, 0] + f1 * attr[i1, 0] + f2 * attr[i2, 0],
            f0 * attr[i0, 1] + f1 * attr[i1, 1] + f2 * attr[i2, 1],
            f0 * attr[i0, 2] + f1 * attr[i1, 2] + f2 * attr[i2, 2])


@kernel
def barycentric_derivatives(setup, t, x, y):
    """Screen-space derivatives of the barycentrics at window (x, y).

    Returns ``(db0/dx, db1/dx, db2/dx, db0/dy, db1/dy, db2/dy)`` with
    respect to GL window coordinates (y up, as GLSL's ``dFdx``/``dFdy``
    but analytic, not a 2x2-quad difference).  A varying's derivative is
    ``dv/dx = sum db_i/dx * v_i``; texture LOD uses ``du/dx, dv/dx, du/dy,
    dv/dy`` built that way (:func:`softgl.texture.texture_grad`).
    """
    a0 = setup[t, 0]
    b0 = setup[t, 1]
    a1 = setup[t, 3]
    b1 = setup[t, 4]
    a2 = setup[t, 6]
    b2 = setup[t, 7]
    k0 = a0 * x + b0 * y + setup[t, 2]
    k1 = a1 * x + b1 * y + setup[t, 5]
    k2 = a2 * x + b2 * y + setup[t, 8]
    s = k0 + k1 + k2
    sa = a0 + a1 + a2
    sb = b0 + b1 + b2
    inv2 = 1.0 / (s * s)
    # d(k_i / s) = (dk_i s - k_i ds) / s^2
    return ((a0 * s - k0 * sa) * inv2, (a1 * s - k1 * sa) * inv2, (a2 * s - k2 * sa) * inv2,
            (b0 * s - k0 * sb) * inv2, (b1 * s - k1 * sb) * inv2, (b2 * s - k2 * sb) * inv2)


@kernel
def window_depth(setup, t, x, y, z0, z1, z2):
    """GL window depth (``gl_FragCoord.z``, depth range [0, 1]) at (x, y).

    ``z0, z1, z2`` are the clip-space z of the triangle's vertices.  Depth
    is linear in window coordinates: ``z_ndc = sum k_i z_i``.
    """
    k0 = setup[t, 0] * x + setup[t, 1] * y + setup[t, 2]
    k1 = setup[t, 3] * x + setup[t, 4] * y + setup[t, 5]
    k2 = setup[t, 6] * x + setup[t, 7] * y + setup[t, 8]
    return 0.5 * (k0 * z0 + k1 * z1 + k2 * z2) + 0.5


@parallel_kernel
def _interpolate(tri_id, setup, indices, varyings, id_lo, out):
    height = tri_id.shape[0]
    nv = varyings.shape[1]
    for r in prange(height):
        y = height - r - 0.5
        cols, tris, n = row_fragments(tri_id, r, id_lo, indices.shape[0], NO_MASK, False)
        for i in range(n):
            c = cols[i]
            t = tris[i]
            b0, b1, b2 = barycentrics(setup, t, c + 0.5, y)
            i0 = indices[t, 0]
            i1 = indices[t, 1]
            i2 = indices[t, 2]
            for j in range(nv):
                out[r, c, j] = np.float32(b0 * varyings[i0, j] + b1 * varyings[i1, j]
                                          + b2 * varyings[i2, j])


def interpolate(vis, setup, indices, varyings, *, id_base=0, fill=0.0):
    """Perspective-correct varyings for every pixel of ``vis`` drawn by this mesh.

    ``vis`` is a :class:`VisibilityBuffer` (or its ``tri_id`` array);
    ``setup`` comes from :func:`triangle_setup` for the mesh rasterized
    with ``id_base``; ``varyings`` is (N, V).  Returns (H, W, V) float32,
    ``fill`` where another mesh or nothing was drawn.  A convenience for
    tests and simple passes; shading kernels inline the same arithmetic.
    """
    tri_id = getattr(vis, "tri_id", vis)
    if not isinstance(tri_id, np.ndarray) or tri_id.ndim != 2 or tri_id.dtype != np.int32:
        raise ValueError("vis must be a VisibilityBuffer or an (H, W) int32 tri_id array")
    varyings = np.asarray(varyings)
    if not (np.issubdtype(varyings.dtype, np.floating) or np.issubdtype(varyings.dtype, np.integer)):
        raise ValueError(f"varyings must be a numeric (N, V) array, got dtype {varyings.dtype}")
    varyings = np.ascontiguousarray(varyings, dtype=np.float32)
    if varyings.ndim == 1:
        varyings = varyings[:, None]
    if varyings.ndim != 2:
        raise ValueError(f"varyings must be (N, V) or (N,), got shape {varyings.shape}")
    indices = np.asarray(indices)
    if indices.ndim != 2 or indices.shape[1] != 3 or not np.issubdtype(indices.dtype, np.integer):
        raise ValueError(f"indices must be a (T, 3) integer array, got {indices.dtype} {indices.shape}")
    if indices.size and (indices.min() < 0 or indices.max() >= varyings.shape[0]):
        raise ValueError(f"indices must lie in [0, {varyings.shape[0]}) (the rows of varyings)")
    indices = np.ascontiguousarray(indices, dtype=np.int32)
    setup = np.asarray(setup)
    if setup.shape != (indices.shape[0], 9):
        raise ValueError(f"setup must be ({indices.shape[0]}, 9), got {setup.shape}")
    out = np.full(tri_id.shape + (varyings.shape[1],), fill, np.float32)
    _interpolate(tri_id, np.ascontiguousarray(setup, np.float64), indices, varyings, int(id_base), out)
    return out


class MeshFragments(NamedTuple):
    """The pixels one mesh drew into a visibility buffer, and how to interpolate over them.

    ``tri_id`` the buffer's (H, W) int32 ids; ``id_base`` the mesh's first
    id there (:func:`~softgl.raster.rasterize`'s); ``setup`` its
    :func:`~softgl.raster.triangle_setup` (T, 9) float64; ``indices`` its
    (T, 3) int32 triangles.
    """

    tri_id: np.ndarray
    id_base: int
    setup: np.ndarray
    indices: np.ndarray

    @classmethod
    def of(cls, vis, pos_clip, indices, id_base=0, *, setup_out=None):
        """The fragments of the mesh ``(pos_clip, indices)`` rasterized into ``vis`` with ``id_base``.

        ``vis`` is a :class:`~softgl.raster.VisibilityBuffer` (or its
        ``tri_id``); ``setup_out`` an optional (T, 9) float64 array for
        the setup (a pass that draws every frame keeps one).
        """
        tri_id = getattr(vis, "tri_id", vis)
        height, width = tri_id.shape
        setup = triangle_setup(pos_clip, indices, width, height, out=setup_out)   # checks both
        return cls(tri_id, int(id_base), setup, np.ascontiguousarray(indices))
