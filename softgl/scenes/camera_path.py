"""Camera paths: where the camera is at time t."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..camera import Camera


@dataclass(frozen=True)
class StillCamera:
    """The same camera at every time."""

    camera: Camera = Camera()

    def __call__(self, t: float) -> Camera:
        return self.camera


@dataclass(frozen=True)
class OrbitPath:
    """A slow swing around the lake: the eye moves on an arc, looking at the centre.

    ``angle(t) = start + amplitude * sin(speed * t)`` in degrees around the
    vertical axis through ``center``; the eye sits ``radius`` away at
    ``height``.  The default swings gently across the south shore.
    """

    center: tuple = (0.0, 0.5, -4.0)
    radius: float = 13.0
    height: float = 1.7
    start: float = 0.0
    amplitude: float = 14.0
    speed: float = 0.12
    fov_y: float = 55.0

    def __call__(self, t: float) -> Camera:
        a = math.radians(self.start + self.amplitude * math.sin(self.speed * float(t)))
        cx, cy, cz = self.center
        eye = (cx + self.radius * math.sin(a), self.height, cz + self.radius * math.cos(a))
        return Camera(eye=eye, target=(cx, cy, cz), fov_y=self.fov_y)
