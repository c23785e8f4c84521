"""Helpers shared by the robustness tests: guarded buffers, the checks every frame must pass.

Kernels compile once per signature (and, for the forward path, once per
fragment function in each process), and this folder also runs with
``NUMBA_BOUNDSCHECK=1`` and a fresh cache, so every test here draws with
the one fragment function below and the same array types.
"""

import os
import subprocess
import sys

import numpy as np
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import VisibilityBuffer, draw, rasterize
from softgl.raster.reference import coverage_count_ref, rasterize_ref

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

#: Rows of sentinel values before and after every guarded buffer.
GUARD_ROWS = 2
TID_SENTINEL = np.int32(-7777)
DEPTH_SENTINEL = np.float32(-3.0)
COLOR_SENTINEL = np.float32(-5.0)
STENCIL_SENTINEL = np.uint8(0xA5)


@njit
def first_varying(v, x, y, uniforms):
    """The one fragment function: (1, v[0], 0, 1), or (1, 0, 0, 1) with no varyings.

    Red counts coverage under additive blending; alpha 1 marks a shaded pixel
    whatever v[0] holds (NaN and infinity included).
    """
    g = v[0] if v.shape[0] > 0 else np.float32(0.0)
    return (np.float32(1.0), g, np.float32(0.0), np.float32(1.0))


def _guarded(shape, dtype, fill, sentinel):
    """A C-contiguous array of ``shape`` inside a bigger one with sentinel rows around it.

    Flat writes one element before or after the buffer land in the guard rows
    (the kernels index the buffers flat or by row), so an out-of-bounds write
    shows up as a changed sentinel even without NUMBA_BOUNDSCHECK.
    """
    outer = np.full((shape[0] + 2 * GUARD_ROWS,) + tuple(shape[1:]), sentinel, dtype)
    inner = outer[GUARD_ROWS:GUARD_ROWS + shape[0]]
    inner[...] = fill
    assert inner.flags.c_contiguous and inner.base is outer
    return (outer, sentinel), inner


def guarded_vis(width, height):
    """A VisibilityBuffer whose arrays are views into guarded ones; returns (vis, guards)."""
    vis = VisibilityBuffer(width, height)
    tid_outer, vis.tri_id = _guarded((height, width), np.int32, -1, TID_SENTINEL)
    depth_outer, vis.depth = _guarded((height, width), np.float32, 1.0, DEPTH_SENTINEL)
    return vis, (tid_outer, depth_outer)


def guarded_fb(width, height, depth=True, clear=0.0, stencil=False):
    """A Framebuffer whose attachments are views into guarded arrays; returns (fb, guards)."""
    fb = Framebuffer(width, height, depth=depth)
    color_outer, fb.color = _guarded((height, width, 4), np.float32, clear, COLOR_SENTINEL)
    guards = [color_outer]
    if depth:
        depth_outer, fb.depth = _guarded((height, width), np.float32, 1.0, DEPTH_SENTINEL)
        guards.append(depth_outer)
    if stencil:
        stencil_outer, fb.stencil = _guarded((height, width), np.uint8, 0, STENCIL_SENTINEL)
        guards.append(stencil_outer)
    return fb, tuple(guards)


def assert_guards_intact(guards):
    for outer, sentinel in guards:
        for rows in (outer[:GUARD_ROWS], outer[-GUARD_ROWS:]):
            assert (rows == sentinel).all(), "a kernel wrote outside its buffer"


def finite_triangles(pos, idx):
    """Boolean (T,): every coordinate of the triangle's three vertices is finite."""
    if idx.shape[0] == 0:
        return np.zeros(0, bool)
    return np.isfinite(pos[idx]).all(axis=(1, 2))


#: Snapped vertex coordinates (1/256 pixel) beyond this magnitude make the
#: int64 edge functions overflow, in the kernels and in the reference alike.
FIXED_LIMIT = 2 ** 30


def reference_applies(pos, idx, width, height):
    """True when every vertex the setup projects snaps to within FIXED_LIMIT.

    In exact arithmetic clipping leaves every vertex inside the viewport; in
    float32, coordinates near FLT_MAX overflow the plane distances, and
    mixing magnitudes (1e30 next to 1) cancels catastrophically, so a
    clipper-made vertex can land far outside it.  There the fixed-point
    coordinates and edge functions leave int64 and neither the kernels nor
    the reference are exact; only the invariants are checked.  (The walk is
    the reference's own: finite, not trivially outside, clipped.)
    """
    import warnings

    from softgl.raster import reference as ref

    def snapped_ok(v, kept):
        ok, xf, yf, *_ = ref._fixed(v, width, height, kept)
        return not ok or (abs(xf) <= FIXED_LIMIT and abs(yf) <= FIXED_LIMIT)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for tri in np.asarray(idx):
            vs = [tuple(np.float32(c) for c in pos[i]) for i in tri]
            if not all(np.isfinite(c) for v in vs for c in v):
                continue
            outs = [ref._outside(v) for v in vs]
            if outs[0] & outs[1] & outs[2]:
                continue
            try:
                if not (outs[0] | outs[1] | outs[2]) and all(v[3] > 0 for v in vs):
                    ok = all(snapped_ok(v, True) for v in vs)
                else:
                    ok = all(snapped_ok(v, orig is not None)
                             for v, orig in ref.clip_triangle(vs, outs[0] | outs[1] | outs[2]))
            except OverflowError:            # a window coordinate that snaps to infinity
                ok = False
            if not ok:
                _event("reference not applicable: a clipped vertex beyond the fixed-point range")
                return False
    return True


def _event(message):
    """hypothesis.event inside a hypothesis test (shown with --hypothesis-show-statistics)."""
    from hypothesis import event
    from hypothesis.errors import InvalidArgument

    try:
        event(message)
    except InvalidArgument:
        pass


def check_visibility(vis, pos, idx, *, id_base=0, guards=(), reference=True, **kw):
    """The properties every rasterization must have, and agreement with the reference.

    ``kw`` are rasterize's options (cull_back, depth_func, depth_write); the
    buffer must have been cleared before the call.
    """
    t = idx.shape[0]
    tid = vis.tri_id
    drawn = tid >= 0
    # ids: -1 or a valid id of this mesh
    assert np.all((tid == -1) | ((tid >= id_base) & (tid < id_base + t)))
    # depth: in [0, 1] (never NaN), untouched where nothing was drawn
    assert np.all((vis.depth >= 0.0) & (vis.depth <= 1.0))
    assert np.all(vis.depth[~drawn] == 1.0)
    # triangles with a non-finite coordinate cover nothing
    bad = np.flatnonzero(~finite_triangles(pos, idx)) + id_base
    if bad.size:
        assert not np.isin(tid, bad).any(), "a non-finite triangle was drawn"
    assert_guards_intact(guards)
    if reference and reference_applies(pos, idx, vis.width, vis.height):
        with np.errstate(over="ignore", invalid="ignore"):    # float32 overflow, as the kernels
            ref_tid, ref_depth = rasterize_ref(pos, idx, vis.width, vis.height, id_base=id_base,
                                               **kw)
        np.testing.assert_array_equal(tid, ref_tid)
        np.testing.assert_array_equal(vis.depth, ref_depth)


def rasterize_checked(pos, idx, width, height, *, id_base=0, reference=True, **kw):
    """Rasterize into a fresh guarded buffer, check it, return (vis, stats)."""
    vis, guards = guarded_vis(width, height)
    stats = rasterize(vis, pos, idx, id_base=id_base, **kw)
    assert stats.triangles == idx.shape[0]
    check_visibility(vis, pos, idx, id_base=id_base, guards=guards, reference=reference, **kw)
    return vis, stats


def draw_checked(pos, idx, width, height, varyings=None, *, vis=None, cull_back=False,
                 reference=True):
    """The forward path on the same input: coverage and depth as rasterize's, guards intact.

    An additive draw without depth counts coverage per pixel (against the
    reference's count); an opaque draw with depth must shade exactly the
    pixels the visibility buffer drew, with the same depth to the bit.
    """
    if vis is None:
        vis, _ = rasterize_checked(pos, idx, width, height, cull_back=cull_back, reference=False)
    fb, guards = guarded_fb(width, height)
    draw(fb, pos, varyings, idx, first_varying, (), cull_back=cull_back)
    assert_guards_intact(guards)
    np.testing.assert_array_equal(fb.depth, vis.depth)
    np.testing.assert_array_equal(fb.color[..., 3] == 1.0, vis.tri_id >= 0)
    np.testing.assert_array_equal(fb.color[..., 0] == 1.0, vis.tri_id >= 0)
    count_fb, guards = guarded_fb(width, height, depth=False)
    draw(count_fb, pos, varyings, idx, first_varying, (), blend="additive", depth_test=False,
         cull_back=cull_back)
    assert_guards_intact(guards)
    count = count_fb.color[..., 0]
    assert np.all(count[vis.tri_id >= 0] >= 1)
    if reference and reference_applies(pos, idx, width, height):
        with np.errstate(over="ignore", invalid="ignore"):
            ref_count = coverage_count_ref(pos, idx, width, height, cull_back=cull_back)
        np.testing.assert_array_equal(count, ref_count)
    return fb


def soup(n):
    """Indices of a triangle soup: triangle t is vertices 3t, 3t+1, 3t+2."""
    return np.arange(3 * n, dtype=np.int32).reshape(n, 3)


def subprocess_env(**extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (ROOT, env.get("PYTHONPATH")) if p)
    env.update({k: str(v) for k, v in extra.items()})
    return env


def run_python(code, timeout=600, **env):
    """Run ``python -c code`` in a fresh interpreter (the tree on its path); return stdout."""
    r = subprocess.run([sys.executable, "-c", code], env=subprocess_env(**env), capture_output=True,
                       text=True, timeout=timeout)
    assert r.returncode == 0, r.stderr
    return r.stdout
