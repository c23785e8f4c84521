"""Host-side transform matrices: camera, projection, mirror (float64 NumPy).

Conventions (GL's, as ``docs/conventions.md`` states them once):

* matrices are (4, 4) float64 in row-major *maths* order, applied to
  column vectors: ``p_clip = P @ V @ M @ p`` (GLSL's ``P * V * M * p``);
  pass ``M.T.ravel()`` where a kernel wants GLSL's flat column-major mat4;
* eye space is right-handed, the camera at the origin looking down ``-z``
  with ``+y`` up (``gluLookAt``);
* clip space is GL's: after the divide ``x, y, z`` in ``[-1, 1]``, the near
  plane at ``z_ndc = -1`` (``gluPerspective``, ``glOrtho``).

The matrices follow the formulas of the GLU/GL reference pages (gluLookAt,
gluPerspective, glOrtho, glFrustum) and Householder reflection for the
mirror.  :func:`to_clip` turns positions into the (N, 4) float32 clip
positions that :func:`softgl.raster.rasterize` takes.
"""

from __future__ import annotations

import math

import numpy as np


def _vec3(v, name):
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise ValueError(f"{name}: expected 3 finite numbers, got {v!r}")
    return a


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """The view matrix of a camera at ``eye`` looking at ``target`` (gluLookAt)."""
    eye, target, up = _vec3(eye, "eye"), _vec3(target, "target"), _vec3(up, "up")
    f = target - eye
    nf = np.linalg.norm(f)
    if nf == 0:
        raise ValueError("look_at: eye and target are the same point")
    f /= nf
    s = np.cross(f, up)
    ns = np.linalg.norm(s)
    if ns < 1e-12 * np.linalg.norm(up):
        raise ValueError("look_at: up is parallel to the viewing direction")
    s /= ns
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3] = s
    m[1, :3] = u
    m[2, :3] = -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y, aspect, near, far) -> np.ndarray:
    """GL perspective projection (gluPerspective); ``fov_y`` in **degrees**.

    Maps eye-space ``z = -near`` to ``z_ndc = -1`` and ``z = -far`` to +1;
    ``w_clip = -z_eye``.
    """
    fov_y, aspect, near, far = float(fov_y), float(aspect), float(near), float(far)
    if not (0.0 < fov_y < 180.0):
        raise ValueError(f"perspective: fov_y must be in (0, 180) degrees, got {fov_y!r}")
    if not (aspect > 0.0 and math.isfinite(aspect)):
        raise ValueError(f"perspective: aspect must be positive, got {aspect!r}")
    if not (0.0 < near < far < math.inf):
        raise ValueError(f"perspective: need 0 < near < far < inf, got {near!r}, {far!r}")
    f = 1.0 / math.tan(math.radians(fov_y) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    """GL orthographic projection (glOrtho)."""
    l, r, b, t, n, f = (float(v) for v in (left, right, bottom, top, near, far))
    if r == l or t == b or f == n:
        raise ValueError("orthographic: empty box")
    m = np.eye(4)
    m[0, 0] = 2.0 / (r - l)
    m[1, 1] = 2.0 / (t - b)
    m[2, 2] = -2.0 / (f - n)
    m[0, 3] = -(r + l) / (r - l)
    m[1, 3] = -(t + b) / (t - b)
    m[2, 3] = -(f + n) / (f - n)
    return m


def mirror_about_plane(normal, point) -> np.ndarray:
    """Reflection about the plane through ``point`` with normal ``normal``.

    ``M p = p - 2 ((p - point) . n) n`` for unit ``n`` (a Householder
    reflection plus translation).  Its determinant is -1: a camera made with
    ``view @ M`` sees every triangle with flipped winding, so draw the
    mirrored pass with the opposite face culled (or none).
    """
    n = _vec3(normal, "normal")
    nn = np.linalg.norm(n)
    if nn == 0:
        raise ValueError("mirror_about_plane: zero normal")
    n = n / nn
    p0 = _vec3(point, "point")
    m = np.eye(4)
    m[:3, :3] -= 2.0 * np.outer(n, n)
    m[:3, 3] = 2.0 * np.dot(p0, n) * n
    return m


def to_clip(matrix, positions) -> np.ndarray:
    """(N, 3) or (N, 4) positions through a 4x4 matrix: (N, 4) float32 clip positions.

    Computed in float64 and rounded once, so the result is what a float64
    host-side vertex stage gives.  (Written as four broadcast multiply-adds,
    not ``p @ M.T``: a BLAS call would start OpenBLAS's worker threads, which
    keep spinning afterwards and compete with the rasterizer's threads.)
    """
    m = np.asarray(matrix, dtype=np.float64)
    if m.shape != (4, 4):
        raise ValueError(f"matrix must be (4, 4), got {m.shape}")
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in (3, 4):
        raise ValueError(f"positions must be (N, 3) or (N, 4), got {p.shape}")
    if p.shape[1] == 3:
        p = np.concatenate([p, np.ones((p.shape[0], 1))], axis=1)
    out = p[:, 0:1] * m[:, 0] + p[:, 1:2] * m[:, 1] + p[:, 2:3] * m[:, 2] + p[:, 3:4] * m[:, 3]
    return np.ascontiguousarray(out.astype(np.float32))
