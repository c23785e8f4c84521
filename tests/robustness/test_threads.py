"""Buffers and renderers shared between threads give the bits a serial run gives.

Several Python threads rasterize into one VisibilityBuffer, draw into one
Framebuffer and render with one Renderer at once.  The scenes are built so
that the right answer does not depend on the order the calls run in (each
thread's triangles lie in a depth band of their own; blended values are
small whole numbers, whose float32 sums are exact in any order), so every
result is compared bit for bit with a serial run.  Before the buffers had
locks, the shared grow-only work store of a VisibilityBuffer corrupted the
heap (``malloc(): corrupted top size``) or returned wrong ids.
"""

import threading

import numpy as np
import pytest
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import VisibilityBuffer, draw, rasterize

THREADS = 4
ROUNDS = 6
W, H = 96, 64


def _mesh(seed, band, triangles):
    """Random triangles with window depth in band ``band`` of THREADS; some cross the viewport's edge."""
    rng = np.random.default_rng(seed)
    n = 3 * triangles
    xy = rng.uniform(-1.3, 1.3, (n, 2))
    lo, hi = -1.0 + 2.0 * band / THREADS, -1.0 + 2.0 * (band + 1) / THREADS
    z = rng.uniform(lo + 1e-3, hi - 1e-3, n)
    w = rng.uniform(0.5, 2.0, n)
    pos = np.stack([xy[:, 0] * w, xy[:, 1] * w, z * w, w], axis=1).astype(np.float32)
    idx = np.arange(n, dtype=np.int32).reshape(-1, 3)
    var = np.full((n, 1), float(band + 1), np.float32)
    return pos, idx, var


# A different triangle count per thread and per round, so the buffer's work
# store is regrown while another call may be using it.
MESHES = [[_mesh(100 * r + k, k, 200 + 150 * ((r + k) % 4)) for k in range(THREADS)]
          for r in range(ROUNDS)]


def _in_threads(work):
    """Run ``work(k)`` for k in range(THREADS) on threads that start together; re-raise errors."""
    barrier = threading.Barrier(THREADS)
    errors = []

    def run(k):
        try:
            barrier.wait()
            work(k)
        except BaseException as exc:   # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]


def _id_base(k):
    return 100000 * k


def test_one_visibility_buffer_rasterized_from_several_threads():
    for r in range(ROUNDS):
        serial = VisibilityBuffer(W, H)
        for k, (pos, idx, _) in enumerate(MESHES[r]):
            rasterize(serial, pos, idx, id_base=_id_base(k))
        shared = VisibilityBuffer(W, H)

        def work(k):
            pos, idx, _ = MESHES[r][k]
            rasterize(shared, pos, idx, id_base=_id_base(k))

        _in_threads(work)
        assert (serial.tri_id >= 0).mean() > 0.5   # a real picture, most pixels covered
        assert np.array_equal(shared.tri_id, serial.tri_id), f"round {r}: ids differ"
        assert shared.depth.tobytes() == serial.depth.tobytes(), f"round {r}: depth differs"


def test_own_visibility_buffers_in_several_threads():
    expected = []
    for k in range(THREADS):
        v = VisibilityBuffer(W, H)
        for r in range(ROUNDS):
            rasterize(v, *MESHES[r][k][:2])
        expected.append((v.tri_id.copy(), v.depth.copy()))
    got = [VisibilityBuffer(W, H) for _ in range(THREADS)]

    def work(k):
        for r in range(ROUNDS):
            rasterize(got[k], *MESHES[r][k][:2])

    _in_threads(work)
    for k in range(THREADS):
        assert np.array_equal(got[k].tri_id, expected[k][0])
        assert got[k].depth.tobytes() == expected[k][1].tobytes()


@njit
def _count(v, x, y, uniforms):
    return (np.float32(1.0), v[0], np.float32(0.0), np.float32(1.0))


@pytest.mark.parametrize("blend, depth", [("additive", False), (None, True)])
def test_one_framebuffer_drawn_from_several_threads(blend, depth):
    """Additive: per-pixel sums of whole numbers (exact in any order); opaque: the nearest band wins."""
    serial = Framebuffer(W, H, depth=depth)
    for r in range(ROUNDS):
        for pos, idx, var in MESHES[r]:
            draw(serial, pos, var, idx, _count, blend=blend)
    shared = Framebuffer(W, H, depth=depth)

    def work(k):
        for r in range(ROUNDS):
            pos, idx, var = MESHES[r][k]
            draw(shared, pos, var, idx, _count, blend=blend)

    _in_threads(work)
    assert serial.color[..., 0].max() >= (THREADS if blend else 1)
    assert shared.color.tobytes() == serial.color.tobytes()
    if depth:
        assert shared.depth.tobytes() == serial.depth.tobytes()


def test_bare_colour_arrays_drawn_from_several_threads():
    serial = np.zeros((H, W, 4), np.float32)
    for r in range(ROUNDS):
        for pos, idx, var in MESHES[r]:
            draw(serial, pos, var, idx, _count, blend="additive")
    shared = np.zeros((H, W, 4), np.float32)

    def work(k):
        for r in range(ROUNDS):
            pos, idx, var = MESHES[r][k]
            draw(shared, pos, var, idx, _count, blend="additive")

    _in_threads(work)
    assert shared.tobytes() == serial.tobytes()


SHARED_RENDERER = """
import sys, threading
from softgl.scenes.cold_place import ColdPlace
from softgl.scenes.pipeline import Renderer

scene = ColdPlace(width=64, height=36, terrain_resolution=16, water_resolution=8)
times = [0.0, 0.4, 0.8, 1.2, 1.6, 2.0]
expected = [Renderer(scene).render(t).tobytes() for t in times]
shared = Renderer(scene)
barrier = threading.Barrier(4)
bad = []

def work(k):
    barrier.wait()
    for j in range(k, k + len(times)):   # each thread renders every time, in its own order
        i = j % len(times)
        if shared.render(times[i]).tobytes() != expected[i]:
            bad.append((k, i))

threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
for t in threads:
    t.start()
for t in threads:
    t.join()
print(f"{len(bad)} of {4 * len(times)} frames differ from a serial render: {sorted(bad)}")
sys.exit(1 if bad else 0)
"""


def test_one_renderer_shared_by_several_threads():
    """In a child process, so that memory corruption fails the test instead of ending the run."""
    import os
    import subprocess
    import sys

    from .common import ROOT

    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (ROOT, os.environ.get("PYTHONPATH")) if p))
    r = subprocess.run([sys.executable, "-c", SHARED_RENDERER], capture_output=True, text=True, env=env,
                       timeout=600)
    assert r.returncode == 0, f"exit status {r.returncode}: {r.stdout.strip()} {r.stderr[-2000:]}"
