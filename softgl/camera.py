"""A perspective camera: basis, view and projection matrices, mirroring.

Host-side float64 NumPy maths (``M @ v`` with column vectors); kernels get
the float32 values they need as uniforms.  World space is right-handed
with y up; the camera looks down its own -z axis, as in GL.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .transform import look_at, mirror_about_plane, perspective


def _vec3(v, name):
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise ValueError(f"camera {name}: expected 3 finite numbers, got {v!r}")
    return a


def _normalize(v):
    return v / np.linalg.norm(v)


@dataclass(frozen=True)
class Camera:
    """A pinhole camera at ``eye`` looking at ``target``.

    ``fov_y`` is the vertical field of view in degrees.  ``mirror_y`` is
    set on a camera made by :meth:`mirrored`: its view matrix includes the
    reflection about the plane ``y = mirror_y`` (an improper transform, so
    it also flips the winding of every triangle it sees).  ``clip_y`` and
    ``clip_above`` (set by :meth:`mirrored` and :meth:`clipped`) give it an
    oblique near plane in the plane ``y = clip_y`` that keeps only what lies
    above it (or below it, ``clip_above=False``).
    """

    eye: tuple = (0.0, 1.0, 6.0)
    target: tuple = (0.0, 0.6, 0.0)
    up: tuple = (0.0, 1.0, 0.0)
    fov_y: float = 55.0
    near: float = 0.05
    far: float = 200.0
    mirror_y: float | None = None
    clip_y: float | None = None
    clip_above: bool = True

    def __post_init__(self):
        eye, target, up = _vec3(self.eye, "eye"), _vec3(self.target, "target"), _vec3(self.up, "up")
        if np.linalg.norm(target - eye) == 0:
            raise ValueError("camera: eye and target are the same point")
        if np.linalg.norm(np.cross(target - eye, up)) < 1e-12 * np.linalg.norm(target - eye):
            raise ValueError("camera: up is parallel to the viewing direction")
        if not (0.0 < float(self.fov_y) < 180.0):
            raise ValueError(f"camera fov_y must be in (0, 180) degrees, got {self.fov_y!r}")
        if not (0.0 < float(self.near) < float(self.far) < math.inf):
            raise ValueError(f"camera: need 0 < near < far < inf, got near={self.near!r}, far={self.far!r}")

    # ------------------------------------------------------------- basis
    def basis(self):
        """(right, up, forward) unit vectors in world space (of the unmirrored camera)."""
        eye, target = np.asarray(self.eye, float), np.asarray(self.target, float)
        fwd = _normalize(target - eye)
        right = _normalize(np.cross(fwd, np.asarray(self.up, float)))
        up = np.cross(right, fwd)
        return right, up, fwd

    def world_basis(self):
        """(eye, right, up, forward) as seen in the world, mirror included.

        For a mirrored camera these are the reflected vectors, so the ray
        through NDC (x, y) is ``normalize(fwd + x*aspect*t*right + y*t*up)``
        with ``t = tan(fov_y / 2)`` in both cases.
        """
        right, up, fwd = self.basis()
        eye = np.asarray(self.eye, float).copy()
        if self.mirror_y is not None:
            flip = np.array([1.0, -1.0, 1.0])
            eye = eye * flip + np.array([0.0, 2.0 * self.mirror_y, 0.0])
            right, up, fwd = right * flip, up * flip, fwd * flip
        return eye, right, up, fwd

    @property
    def tan_half_fov(self) -> float:
        return math.tan(math.radians(self.fov_y) * 0.5)

    # ---------------------------------------------------------- matrices
    def view(self) -> np.ndarray:
        """World -> eye matrix (4, 4), the mirror reflection applied first."""
        v = look_at(self.eye, self.target, self.up)
        if self.mirror_y is not None:
            v = v @ mirror_matrix(self.mirror_y)
        return v

    def projection(self, aspect: float) -> np.ndarray:
        """GL perspective projection (4, 4) for ``aspect = width / height``.

        A camera with ``clip_y`` gets an oblique near plane (Lengyel) in the
        plane ``y = clip_y``, so clipping removes everything on the other
        side: a mirrored camera shows only what lies on the eye's side of
        the water, a refraction camera only what lies beyond it.  (With the
        eye on the plane itself there is no such near plane, and the
        ordinary one is kept.)
        """
        p = perspective(self.fov_y, aspect, self.near, self.far)
        if self.clip_y is not None:
            eye_y = self.world_basis()[0][1]
            if abs(eye_y - self.clip_y) > 1e-6 * max(1.0, abs(self.clip_y)):
                s = 1.0 if self.clip_above else -1.0
                p = oblique_near_plane(p, self.view(), np.array([0.0, s, 0.0, -s * self.clip_y]))
        return p

    def view_projection(self, aspect: float) -> np.ndarray:
        return self.projection(aspect) @ self.view()

    def mirrored(self, plane_y: float) -> "Camera":
        """The camera reflected in the horizontal plane ``y = plane_y``.

        Its near plane lies in the mirror and keeps the side the original
        eye is on: what the mirror shows.
        """
        if self.mirror_y is not None:
            raise ValueError("camera is already mirrored")
        above = float(self.eye[1]) >= float(plane_y)
        return replace(self, mirror_y=float(plane_y), clip_y=float(plane_y), clip_above=above)

    def clipped(self, plane_y: float, keep_above: bool) -> "Camera":
        """This camera with an oblique near plane in ``y = plane_y`` keeping one side of it."""
        return replace(self, clip_y=float(plane_y), clip_above=bool(keep_above))


def mirror_matrix(plane_y: float) -> np.ndarray:
    """Reflection about the horizontal plane y = plane_y as a (4, 4) matrix."""
    return mirror_about_plane((0.0, 1.0, 0.0), (0.0, float(plane_y), 0.0))


def oblique_near_plane(proj: np.ndarray, view: np.ndarray, plane_world: np.ndarray) -> np.ndarray:
    """Replace the near plane of ``proj`` by a world-space plane (Lengyel 2005).

    ``plane_world`` = (a, b, c, d) keeps the points with a x + b y + c z + d > 0.
    The far plane tilts accordingly; depth still increases away from the eye.
    """
    # The plane in eye space: planes transform by the inverse transpose.
    c = np.linalg.inv(view).T @ plane_world
    if c[3] > 0:  # the eye must lie on the negative side in this formulation
        c = -c
    q = np.linalg.inv(proj) @ np.array([np.sign(c[0]), np.sign(c[1]), 1.0, 1.0])
    c = c * (2.0 / (c @ q))
    p = proj.copy()
    p[2] = c - p[3]
    return p
