"""The scene of "A Really Cold Place": terrain, water, aurora, snow.

:class:`ColdPlace` holds everything a frame depends on except the time:
image size, camera path, height and normal maps, the parameters of each
shader and which passes run.  :meth:`ColdPlace.frame_inputs` turns a time
into the per-frame values (cameras, matrices, uniforms) that both softgl's
pipeline (:mod:`softgl.scenes.pipeline`) and the GLSL pipeline on llvmpipe
(:mod:`softgl.reference.scene`) consume, so the two render the same frame.

The frame, as the paper's FBO pipeline composes it::

    reflection pass   camera mirrored in the water plane (oblique near plane
                      at the water, so only what is above it is drawn):
                      terrain + sky -> reflection texture R
    main pass         camera: terrain + water (sampling R) + sky where
                      nothing else was drawn -> framebuffer S
    snow pass         full screen over S's colour texture -> the frame
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, NamedTuple

import numpy as np

from .. import config
from ..camera import Camera
from ..shaders.terrain import TerrainParams, TerrainShading
from ..shaders.water import WaterParams
from .camera_path import OrbitPath, StillCamera
from .maps import as_height_map, as_normal_map, default_height_map, default_normal_map

PASSES = ("reflection", "terrain", "water", "sky", "snow")
SNOW_METHODS = ("fast", "reference")
MAX_PIXELS = 8192 * 8192


def check_size(width, height):
    """Validate an image size; return it as two ints."""
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            if isinstance(v, float) and v.is_integer():
                continue
            raise ValueError(f"image {name} must be a whole number, got {v!r}")
    w, h = int(width), int(height)
    if w < 1 or h < 1:
        raise ValueError(f"image size must be at least 1x1, got {w}x{h}")
    if w > config.MAX_FRAMEBUFFER_SIZE or h > config.MAX_FRAMEBUFFER_SIZE or w * h > MAX_PIXELS:
        raise ValueError(f"image size {w}x{h} is too large: at most {config.MAX_FRAMEBUFFER_SIZE} "
                         f"per side and {MAX_PIXELS} pixels")
    return w, h


def check_time(t) -> float:
    try:
        tf = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"time must be a number, got {t!r}") from None
    if not math.isfinite(tf):
        raise ValueError(f"time must be finite, got {t!r}")
    return tf


class FrameInputs(NamedTuple):
    """Everything one frame depends on, derived from a scene and a time."""

    t: float
    width: int
    height: int
    camera: Camera
    mirror: Camera              # the camera reflected in the water's rest plane
    view_proj: np.ndarray       # (4, 4) float64, world -> clip
    mirror_view_proj: np.ndarray


@dataclass
class ColdPlace:
    """The paper's scene, with every knob a user will want to turn.

    ``camera`` is a :class:`~softgl.camera.Camera` (a still camera) or a
    callable ``t -> Camera`` (a camera path; the default swings slowly
    along the south shore).  ``height_map`` and ``normal_map`` are arrays
    or image paths (8- or 16-bit PNG); ``None`` generates the defaults from
    ``seed``.  ``passes`` names the passes that run (see :data:`PASSES`).
    """

    width: int = 1280
    height: int = 720
    camera: Camera | Callable[[float], Camera] = field(default_factory=OrbitPath)
    seed: int = 7
    height_map: object = None
    normal_map: object = None
    terrain_resolution: int = 256
    water_resolution: int = 96
    terrain: TerrainParams = TerrainParams()
    shading: TerrainShading = TerrainShading()
    water: WaterParams = WaterParams()
    passes: tuple = PASSES
    snow: str = "fast"
    snow_count: int = 200
    snow_intensity: float = 0.65

    def __post_init__(self):
        self.width, self.height = check_size(self.width, self.height)
        if isinstance(self.passes, str):
            self.passes = tuple(p.strip() for p in self.passes.split(",") if p.strip())
        unknown = [p for p in self.passes if p not in PASSES]
        if unknown:
            raise ValueError(f"unknown pass {unknown[0]!r}; passes are {', '.join(PASSES)}")
        self.passes = tuple(p for p in PASSES if p in self.passes)
        if self.snow not in SNOW_METHODS:
            raise ValueError(f"snow must be one of {', '.join(SNOW_METHODS)}, got {self.snow!r}")
        for name, lo in (("terrain_resolution", 2), ("water_resolution", 2)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= 4096:
                raise ValueError(f"{name} must be a whole number in [{lo}, 4096], got {v!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative whole number, got {self.seed!r}")
        if not (isinstance(self.camera, Camera) or callable(self.camera)):
            raise ValueError("camera must be a softgl.Camera or a callable t -> Camera")
        if isinstance(self.snow_count, bool) or not isinstance(self.snow_count, (int, np.integer)) \
                or not 0 <= self.snow_count <= 100000:
            raise ValueError(f"snow_count must be a whole number in [0, 100000], got {self.snow_count!r}")
        # Load and validate the maps now, so a bad file fails before any rendering.
        self._height = (default_height_map(seed=self.seed) if self.height_map is None
                        else as_height_map(self.height_map))
        self._normal = (default_normal_map(seed=self.seed + 4) if self.normal_map is None
                        else as_normal_map(self.normal_map))

    # ---------------------------------------------------------- derived
    @property
    def height_image(self) -> np.ndarray:
        """The height map in use, (H, W) float32 in [0, 1], row 0 at the north edge."""
        return self._height

    @property
    def normal_image(self) -> np.ndarray:
        """The normal map in use, (H, W, 3) float32 (tangent space, n * 0.5 + 0.5)."""
        return self._normal

    def camera_at(self, t: float) -> Camera:
        cam = self.camera if isinstance(self.camera, Camera) else self.camera(t)
        if not isinstance(cam, Camera):
            raise ValueError(f"the camera path returned {type(cam).__name__}, not a softgl.Camera")
        return cam

    @property
    def still(self) -> bool:
        """True when the camera does not move (static passes can be reused)."""
        return isinstance(self.camera, Camera) or isinstance(self.camera, StillCamera)

    def frame_inputs(self, t) -> FrameInputs:
        t = check_time(t)
        cam = self.camera_at(t)
        aspect = self.width / self.height
        mirror = cam.mirrored(self.water.level)
        return FrameInputs(t, self.width, self.height, cam, mirror,
                           cam.view_projection(aspect), mirror.view_projection(aspect))

    def with_size(self, width, height) -> "ColdPlace":
        """The same scene at another image size (maps are shared, not reloaded)."""
        w, h = check_size(width, height)
        new = object.__new__(ColdPlace)
        new.__dict__.update(self.__dict__)
        new.width, new.height = w, h
        new.__dict__.pop("_cache", None)
        return new
