"""Compiling the frame's kernels on two cores when the kernel cache is empty.

Numba compiles one function at a time per process (a global lock), and a
frame's kernels take tens of seconds to compile the first time.  When the first
:class:`~softgl.scenes.pipeline.Renderer` of a process finds the cache
empty, :func:`start_helper` starts one helper process that runs the
frame's passes (:data:`softgl.scenes.passes.FRAME`) latest first on a tiny
frame, compiling their kernels into the cache, while this process compiles
in frame order (the rasterizer first).  When this process reaches a kernel the helper has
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
            env={**os.environ, "SOFTGL_WARM_HELPER": "0"},   # the helper starts no helper
            preexec_fn=_die_with_parent if sys.platform == "linux" else None)
    except OSError:
        return None


def _covers_without_rasterizing(vis, pos, idx, id_base=0):
    """Stands in for the rasterizer: terrain ids in even columns, water ids in odd ones."""
    vis.tri_id[:, 1 if id_base else 0::2] = id_base
    vis.depth[:, 1 if id_base else 0::2] = 0.5


def compile_late_kernels():
    """Compile (into the cache) the kernels a frame calls after the rasterizer, latest pass first.

    A small renderer runs the frame's own passes (so the cache entries are
    the ones a frame looks up) with a stand-in for the rasterizer, whose
    kernels the frame's process compiles first: the coverage pass, then
    the others in reverse order, then two more frames of the same camera
    for the still camera's kept layers.
    """
    global _started
    _started = True                 # this is the helper: its renderer starts none
    from ..camera import Camera
    from .cold_place import ColdPlace
    from .passes import FrameState
    from .pipeline import Renderer

    scene = ColdPlace(width=8, height=4, terrain_resolution=4, water_resolution=3, camera=Camera())
    r = Renderer(scene)
    r._rasterize = _covers_without_rasterizing
    fs = FrameState(r, scene.frame_inputs(0.0))
    first, *late = [p for p in r.passes if p.runs(scene)]
    first.run(fs)
    for p in reversed(late):
        p.run(fs)
    r.render(0.0)
    r.render(0.0)
