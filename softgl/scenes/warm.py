"""Compiling the frame's kernels on two cores when the kernel cache is empty.

Numba compiles one function at a time per process (a global lock), and a
frame needs about 40 s of compiling the first time.  When the first
:class:`~softgl.scenes.pipeline.Renderer` of a process finds the cache
empty, :func:`start_helper` starts one helper process that compiles the
kernels the frame needs last (sky, water, terrain shading, snow, masks)
into the cache, while this process compiles in frame order (the
rasterizer first).  When this process reaches a kernel the helper has
finished, Numba loads it from the cache instead of compiling it.  The
kernels are the same either way (same source, flags and CPU features: the
helper inherits the environment), so frames are the same bits.

The helper writes only into Numba's cache (whose files are replaced
atomically), ends with its parent (Linux), and is skipped when the cache
already has the kernels, with one CPU, with ``NUMBA_DISABLE_JIT=1``, or
with ``SOFTGL_WARM_HELPER=0``.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

_started = False


def _die_with_parent():   # pragma: no cover - runs in the child
    try:
        import ctypes
        import signal

        ctypes.CDLL("libc.so.6").prctl(1, signal.SIGTERM)   # PR_SET_PDEATHSIG
    except Exception:
        pass


def start_helper():
    """Start the helper process if the cache is empty; return it (or None)."""
    global _started
    from numba import config as numba_config

    if _started or numba_config.DISABLE_JIT or (os.cpu_count() or 1) < 2:
        return None
    if os.environ.get("SOFTGL_WARM_HELPER", "1").strip() in ("0", "no", "false", ""):
        return None
    _started = True
    from .. import info

    if info.kernels_cached():
        return None
    try:
        return subprocess.Popen(
            [sys.executable, "-c", "from softgl.scenes.warm import compile_late_kernels as f; f()"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            env=dict(os.environ), preexec_fn=_die_with_parent if sys.platform == "linux" else None)
    except OSError:
        return None


def compile_late_kernels():
    """Compile (into the cache) the kernels a frame calls after the rasterizer, latest first.

    Each call uses the same argument types as the frame pipeline, so the
    cache entries are the ones a frame looks up.
    """
    from ..raster import VisibilityBuffer, triangle_setup
    from ..shaders import aurora, snow, terrain, water
    from ..texture import Texture2D
    from . import masks
    from .cold_place import ColdPlace

    scene = ColdPlace(width=8, height=4, terrain_resolution=4, water_resolution=3)
    h, w = 4, 8
    out = np.zeros((h, w, 4), np.float32)
    cam = scene.frame_inputs(0.0).camera
    eye = cam.world_basis()[0]
    # 1. the sky (main view and reflection: the same kernel)
    u = aurora.AuroraUniforms.look_at((0.0, 1.7, 9.0), (0.0, 3.0, -4.0), 55.0, 2.0)
    aurora.shade_sky(out, np.ones((h, w), np.bool_), u)
    # 2. the water's fragment stage
    xz, widx = water.water_grid(scene.terrain.size, 3)
    vp = cam.view_projection(w / h)
    wpos, wworld = water.water_vertex(xz, vp, 0.0, scene.water)
    tri_id = np.zeros((h, w), np.int32)
    height = np.ascontiguousarray(scene.height_image, np.float32)
    refl = Texture2D(out, filter="linear", wrap="clamp_to_edge", _share=True)
    hmap = Texture2D(height[:, :, None], filter="linear", wrap="clamp_to_edge")
    water.shade_water(out, tri_id, 0, triangle_setup(wpos, widx, w, h), widx, wworld, 0.0, refl,
                      refl, hmap, scene.water, eye, scene.terrain, view_proj=vp,
                      mirror_view_proj=vp, sky=u)
    # 3. the terrain's fragment stage, unmasked and masked
    uv, tidx = terrain.grid_uv(4)
    world, normal = terrain.terrain_geometry(uv, height, scene.terrain)
    tpos = terrain.to_clip(world, vp)
    setup = triangle_setup(tpos, tidx, w, h)
    nmap = Texture2D(scene.normal_image, filter="linear", wrap="repeat")
    mask = np.ones((h, w), np.bool_)
    terrain.shade_terrain(out, tri_id, 0, setup, tidx, world, normal, uv, nmap, scene.shading, eye)
    terrain.shade_terrain(out, tri_id, 0, setup, tidx, world, normal, uv, nmap, scene.shading, eye,
                          mask)
    # 4. snow, 5. the masks
    snow.apply_snow(out, snow.SnowUniforms(time=0.0), out=np.empty_like(out))
    need = masks.id_range_mask(tri_id, 0, 1, 1, 1,
                               work=(np.empty((h, w), np.uint8), np.empty((h, w), np.uint8)))
    masks.copy_where_ids(out, out.copy(), tri_id, 0, 1, need)
    masks.copy_where_ids(out, out.copy(), tri_id, 0, 1)
    masks.stencil_clear(VisibilityBuffer(w, h), need)
