"""The scene of "A Really Cold Place": terrain, water, aurora, snow.

:class:`ColdPlace` holds everything a frame depends on except the time:
image size, camera path, height and normal maps, the parameters of each
shader and which passes run.  :meth:`ColdPlace.frame_inputs` turns a time
into the per-frame values (cameras, matrices, uniforms) that both softgl's
pipeline (:mod:`softgl.scenes.pipeline`) and the GLSL pipeline on llvmpipe
(:mod:`softgl.reference.scene`) consume, so the two render the same frame.

The frame, in passes rendered into framebuffers whose colour textures
later passes read (the paper describes that pipeline for its snow pass;
softgl composes the water's inputs the same way)::

    reflection pass   camera mirrored in the water plane (oblique near plane
                      at the water, keeping the eye's side): terrain ->
                      reflection texture R
    refraction pass   camera with its near plane at the water, keeping the
                      far side: the lake bed -> refraction texture B
    main pass         camera: terrain + water (reading R and B along the
                      reflected and refracted rays, the aurora where they
                      miss the terrain) + sky where nothing else was drawn
                      -> framebuffer S
    snow pass         full screen over S's colour texture -> the frame

``preset="paper"`` renders only what the paper describes (no fog, the
bare aurora march over one dark blue); the default preset is softgl's look
(README, "Deviations from the paper").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, NamedTuple

import numpy as np

from .. import config
from ..buffers import check_size as _check_size
from ..camera import Camera
from ..shaders.aurora import DEFAULT_STYLE, PAPER_STYLE, AuroraStyle
from ..shaders.terrain import TerrainParams, TerrainShading
from ..shaders.water import WaterParams, swell_bound
from .camera_path import OrbitPath
from .maps import as_height_map, as_normal_map, default_height_map, default_normal_map
from .passes import SWITCHES as PASSES
PRESETS = ("default", "paper")


def preset_parameters(preset: str):
    """(TerrainShading, WaterParams, AuroraStyle) of a preset: "default" or "paper".

    "paper" keeps only what the paper describes: no distance fog on the
    terrain and the water, and the aurora march as printed (gain 1, no
    smoothstep, horizon fade, gradient or glow band) over one dark blue.
    """
    if preset == "default":
        return TerrainShading(), WaterParams(), DEFAULT_STYLE
    if preset == "paper":
        return TerrainShading(fog_density=0.0), WaterParams(fog_density=0.0), PAPER_STYLE
    raise ValueError(f"preset must be one of {', '.join(PRESETS)}, got {preset!r}")
SNOW_METHODS = ("fast", "reference")
SHADER_SOURCES = ("ports", "glsl")      # the hand ports, or the GLSL originals compiled
MAX_PIXELS = 8192 * 8192
MAX_TIME = config.MAX_TIME


def check_size(width, height):
    """Validate an image size; return it as two ints."""
    return _check_size(width, height, what="image size", max_pixels=MAX_PIXELS)


def check_time(t) -> float:
    try:
        tf = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"time must be a number, got {t!r}") from None
    if not math.isfinite(tf) or abs(tf) > MAX_TIME:
        raise ValueError(f"time must be a finite number of seconds in [-{MAX_TIME:g}, "
                         f"{MAX_TIME:g}], got {t!r}")
    return tf


def _finite(name, values, lo=-math.inf, hi=math.inf, lo_open=False):
    for v in np.atleast_1d(np.asarray(values, dtype=np.float64)).reshape(-1):
        ok = math.isfinite(v) and (v > lo if lo_open else v >= lo) and v <= hi
        if not ok or abs(v) > 3.0e38:
            bound = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
            raise ValueError(f"{name} must be finite and in {bound}, got {values!r}")


def _check_parameters(scene):
    """Reject shader parameters that float32 cannot hold or that make the shaders give NaN."""
    w, sh, sky = scene.water, scene.shading, scene.sky
    if not isinstance(w, WaterParams):
        raise ValueError("water must be a softgl WaterParams")
    if not isinstance(sh, TerrainShading):
        raise ValueError("shading must be a softgl TerrainShading")
    if not isinstance(sky, AuroraStyle):
        raise ValueError("sky must be a softgl AuroraStyle")
    _finite("water.level", w.level, -1e4, 1e4)
    _finite("water.waves", w.waves, -1e4, 1e4)
    _finite("water.amplitudes", w.amplitudes, -10.0, 10.0)
    _finite("water.eta1", w.eta1, 0.0, 100.0, lo_open=True)
    _finite("water.eta2", w.eta2, 0.0, 100.0, lo_open=True)
    _finite("water.lookup_distance", w.lookup_distance, 0.0, 1e4)
    _finite("water.max_offset", w.max_offset, 0.0, 1.0)
    for name in ("deep_color", "absorption", "fog_color"):
        _finite(f"water.{name}", getattr(w, name), 0.0, 1e4)
    _finite("water.fog_density", w.fog_density, 0.0, 1e4)
    _finite("shading.light_position", sh.light_position, -1e6, 1e6)
    for name in ("light_color", "ambient", "albedo", "fog_color"):
        _finite(f"shading.{name}", getattr(sh, name), 0.0, 1e4)
    _finite("shading.fog_density", sh.fog_density, 0.0, 1e4)
    _finite("shading.bump", sh.bump, 0.0, 1.0)
    _finite("shading.normal_tiling", sh.normal_tiling, 0.0, 1e4)
    sky.flags()
    _finite("snow_intensity", scene.snow_intensity, 0.0, 1e4)


class FrameInputs(NamedTuple):
    """Everything one frame depends on, derived from a scene and a time."""

    t: float
    width: int
    height: int
    camera: Camera
    mirror: Camera              # the camera reflected in the water's rest plane
    view_proj: np.ndarray       # (4, 4) float64, world -> clip
    mirror_view_proj: np.ndarray
    refraction_view_proj: np.ndarray   # the camera, near plane at the swell's bound, far side kept
    under: bool                 # the eye is below the water's rest plane


@dataclass
class ColdPlace:
    """The paper's scene, with every knob a user will want to turn.

    ``camera`` is a :class:`~softgl.camera.Camera` (a still camera) or a
    callable ``t -> Camera`` (a camera path; the default swings slowly
    along the south shore).  ``height_map`` and ``normal_map`` are arrays
    or image paths (8- or 16-bit PNG); ``None`` generates the defaults from
    ``seed``.  ``passes`` names the passes that run (see :data:`PASSES`).
    ``shaders="glsl"`` renders the frame from the GLSL originals through
    softgl's compiler (:mod:`softgl.scenes.glsl_frame`) instead of the hand
    ports ("ports", the default and the fast path).  ``post`` adds the
    user's own full-screen passes after the paper's, each reading the frame
    so far as a texture (:mod:`softgl.scenes.post`): GLSL source, an
    ``@njit`` fragment function or a :class:`~softgl.scenes.post.PostPass`.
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
    shading: TerrainShading | None = None     # None: the preset's
    water: WaterParams | None = None          # None: the preset's
    sky: AuroraStyle | None = None            # None: the preset's
    preset: str = "default"
    passes: tuple = PASSES
    snow: str = "fast"
    snow_count: int = 200
    snow_intensity: float = 0.65
    shaders: str = "ports"
    post: tuple = ()

    def __post_init__(self):
        self.width, self.height = check_size(self.width, self.height)
        shading, water, sky = preset_parameters(self.preset)
        self.shading = shading if self.shading is None else self.shading
        self.water = water if self.water is None else self.water
        self.sky = sky if self.sky is None else self.sky
        _check_parameters(self)
        if isinstance(self.passes, str):
            self.passes = tuple(p.strip() for p in self.passes.split(",") if p.strip())
        unknown = [p for p in self.passes if p not in PASSES]
        if unknown:
            raise ValueError(f"unknown pass {unknown[0]!r}; passes are {', '.join(PASSES)}")
        self.passes = tuple(p for p in PASSES if p in self.passes)
        if self.shaders not in SHADER_SOURCES:
            raise ValueError(f"shaders must be one of {', '.join(SHADER_SOURCES)}, got "
                             f"{self.shaders!r}")
        from .post import as_post_passes

        self.post = as_post_passes(self.post)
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

    def passes_on(self, *names) -> bool:
        """Whether every one of the passes ``names`` is switched on."""
        return all(n in self.passes for n in names)

    def frame_inputs(self, t) -> FrameInputs:
        t = check_time(t)
        cam = self.camera_at(t)
        aspect = self.width / self.height
        level = float(self.water.level)
        under = bool(float(cam.eye[1]) < level)
        mirror = cam.mirrored(level)
        # The refraction view keeps what lies beyond the water, up to the
        # swell's crests (a shallow bed just above the rest plane is still
        # seen through a crest), from below down to its troughs.
        bound = swell_bound(self.water)
        beyond = cam.clipped(level - bound if under else level + bound, keep_above=under)
        return FrameInputs(t, self.width, self.height, cam, mirror,
                           cam.view_projection(aspect), mirror.view_projection(aspect),
                           beyond.view_projection(aspect), under)

    def with_size(self, width, height) -> "ColdPlace":
        """The same scene at another image size (maps are shared, not reloaded)."""
        w, h = check_size(width, height)
        new = object.__new__(ColdPlace)
        new.__dict__.update(self.__dict__)
        new.width, new.height = w, h
        return new
