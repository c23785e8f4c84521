"""Forward shading with user fragment functions, blending and full-screen passes.

The visibility buffer (:func:`softgl.raster.rasterize`) is the fast path
for the scene's opaque meshes.  This module is the general one, for user
shaders and for passes that blend: it reuses the same setup and tile bins,
and for every fragment that passes the depth test calls your fragment
function right away, in submission order within each tile (so blending is
order-correct), tiles in parallel.

Shader interface (GLSL's, with explicit arguments instead of globals):

* **Vertex stage**: any Python, NumPy or ``@njit`` function you like that
  returns ``pos_clip`` (N, 4) float32 (``gl_Position``) and ``varyings``
  (N, V) float32 (the ``out`` variables, packed into columns).  It runs
  once per vertex array before :func:`draw`; nothing here calls it.
* **Fragment stage**: an ``@njit`` function
  ``fragment(v, x, y, uniforms) -> (r, g, b, a)`` where ``v`` is a float32
  array of the V perspective-correct interpolated varyings (valid only
  during the call; do not keep it), ``x, y`` are ``gl_FragCoord.xy``
  (GL window coordinates, y up, pixel centres at .5) and ``uniforms`` is
  whatever you pass (a namedtuple or tuple of scalars, arrays and
  :attr:`softgl.texture.Texture2D.data`).
* **Full-screen stage**: ``fragment(x, y, uniforms) -> (r, g, b, a)``,
  called once per pixel of the target.

State: GL's fixed-function state of a draw is a
:class:`softgl.raster.RenderState` (``state=``) or its fields as keyword
arguments (:mod:`softgl.raster.state` lists them): blend factors and
equations (RGB and alpha separately; ``blend="alpha"`` is
``("src_alpha", "one_minus_src_alpha")``, ``"additive"`` is ``("one",
"one")``), the blend colour, the colour write mask, the depth function (all
eight of GL's) and depth writes, culling of back, front or both faces with
either winding as the front, polygon offset and the scissor box.  Blending
is GL's for an RGBA32F attachment: float32, nothing clamped.

Scissor: ``scissor=(x, y, width, height)`` in window pixels (y up) is
GL's scissor test; fragments outside the box are neither shaded nor
written, and tiles wholly outside it are skipped.

Depth: as GL, a fragment is shaded only when it passes the depth test
(early depth test: fragment functions cannot write depth or discard);
depth is written only with the test enabled and ``depth_write``.  A target
without a depth attachment draws with the test off.  With ``less`` and
``lequal``, pieces that cannot pass the depth test anywhere in a tile are
skipped whole, as in :func:`softgl.raster.rasterize` (exact: only fragments
that would fail are skipped).

The tile loop is an ``exact_kernel`` (no fast-math): coverage and depth are
bit-identical to :func:`softgl.raster.rasterize`'s, and blending is plain
IEEE float32 like GL's; your fragment function keeps its own flags.

Errors: your fragment function runs under the error model (and fast-math
flags) you compiled it with, exactly as when you call it from Python:
with Numba's default ``error_model='python'``, ``1 // 0`` or ``x / 0.0``
raises ``ZeroDivisionError``; with ``error_model='numpy'`` they give 0 and
inf.  (Numba hands a function that sets no error model its caller's; softgl
calls yours through a frame compiled with Numba's defaults,
:func:`softgl._jit.user_call_kernel`, so it never gets the rasterizer's
``'numpy'``.)  The rasterizer's own arithmetic keeps ``'numpy'`` whatever
yours uses: zero-area triangles, vertices at w = 0 and NaN positions never
raise.  An exception raised in your function (a division by zero, an
``IndexError`` under bounds checks, your own ``raise``) ends the call and
reaches its caller as that exception, with its own message and a note
naming the function and the pixel (Python 3.11+): the tile loop stops it,
every thread stops at its next tile, and your function is called once
more, from Python, with the arguments it raised on (so a function that
counts its calls in a uniform array sees one more; one that does not raise
again gives a RuntimeError saying so).  The target is then as a draw cut
short leaves it: pixels already shaded keep their new colour (and depth),
the failing one and the rest of its thread's share are untouched, and
other threads' tiles or rows may be complete or not.  GL has no such case
(a shader cannot raise).  The target's lock is released and no reference
to it is kept, so it can be cleared or drawn into again at once, from any
thread.  (Numba itself keeps a few bytes of an exception built at run time,
e.g. an ``IndexError`` naming its index, when it is caught as here.)

Threads: :func:`draw` and :func:`shade_fullscreen` may be called from
several threads at once.  Each holds its target's lock (a
:class:`~softgl.framebuffer.Framebuffer`'s own; one lock shared by all
bare colour arrays) for the whole call, so draws into one target run one
after another, each whole, and draws into different targets in parallel.
Everything a call works on is its own (no arrays kept between calls).

Cost note: a kernel that takes a function argument is compiled for that
function in each process (Numba cannot load it from the on-disk cache), so
the first :func:`draw` with a new fragment function costs a compile.
"""

import dataclasses
import math
import threading

import numba
import numpy as np

from .. import config
from .._jit import exact_kernel, kernel, shader_kernel, user_call_kernel
from .interp import barycentrics, triangle_setup
from .lines import LINE_MODES, MAX_LINE_WIDTH, line_pieces, line_width_value, segments
from .multisample import MultisampleFramebuffer, at_sample, line_rectangles, sample_offsets
from .setup import CULL_MULTISAMPLE
from .primitives import assemble, point_quads, point_size_array, vertex_list
from .state import (
    CONSTANT_ALPHA, CONSTANT_COLOR, DECR, DST_ALPHA, DST_COLOR, FUNC_ADD, FUNC_SUBTRACT, F_COLOR,
    F_OFFSET_FACTOR, F_OFFSET_UNITS, INCR, INCR_WRAP, INVERT, KEEP, MAX, MIN, ONE,
    ONE_MINUS_CONSTANT_ALPHA, ONE_MINUS_CONSTANT_COLOR, ONE_MINUS_DST_ALPHA, ONE_MINUS_DST_COLOR,
    ONE_MINUS_SRC_ALPHA, ONE_MINUS_SRC_COLOR, REPLACE, SF_DPFAIL, SF_DPPASS, SF_FUNC, SF_REF,
    SF_SFAIL, SF_VALUE_MASK, SF_WRITE_MASK, SRC_ALPHA, SRC_COLOR, S_BLEND, S_DEPTH_FUNC,
    S_DEPTH_TEST, S_DEPTH_WRITE, S_DST_ALPHA, S_DST_RGB, S_EQ_ALPHA, S_EQ_RGB, S_FRONT_CCW, S_MASK,
    S_OFFSET, S_SRC_ALPHA, S_SRC_RGB, S_STENCIL, S_STENCIL_BACK, S_STENCIL_FRONT, S_WRITE,
    WRITE_ALPHA, WRITE_GENERAL, WRITE_PLAIN, ZERO, RenderState,
)
from .tile import (
    DEPTH_LEQUAL, DEPTH_LESS, classify_rect, covers_tile, depth_bounds, depth_passes, piece_depth,
    piece_in_tile, row_depth_base, row_walk, scissored, tile_max_depth_bits, tile_rect, walk_row,
)
from .visibility import _check_geometry, _prepare, scissor_box

_ONE = np.float32(1.0)
_ZERO = np.float32(0.0)

#: The lock of targets that have none of their own (bare arrays, other objects).
_BARE_TARGET_LOCK = threading.RLock()


def _target_lock(target):
    lock = getattr(target, "_lock", None)
    return lock if lock is not None and hasattr(lock, "__enter__") else _BARE_TARGET_LOCK


@kernel(inline="always")
def _blend_factor(f, s, d, sa, da, k, ka, alpha):
    """GL's blend factor ``f`` for one channel: source ``s``, destination ``d``,
    their alphas, the blend colour's channel ``k`` and alpha ``ka`` (all float32)."""
    if f == ZERO:
        return _ZERO
    if f == ONE:
        return _ONE
    if f == SRC_ALPHA:
        return sa
    if f == ONE_MINUS_SRC_ALPHA:
        return _ONE - sa
    if f == SRC_COLOR:
        return s
    if f == ONE_MINUS_SRC_COLOR:
        return _ONE - s
    if f == DST_COLOR:
        return d
    if f == ONE_MINUS_DST_COLOR:
        return _ONE - d
    if f == DST_ALPHA:
        return da
    if f == ONE_MINUS_DST_ALPHA:
        return _ONE - da
    if f == CONSTANT_COLOR:
        return k
    if f == ONE_MINUS_CONSTANT_COLOR:
        return _ONE - k
    if f == CONSTANT_ALPHA:
        return ka
    if f == ONE_MINUS_CONSTANT_ALPHA:
        return _ONE - ka
    # SRC_ALPHA_SATURATE: min(As, 1 - Ad) for colour, 1 for alpha
    if alpha:
        return _ONE
    ida = _ONE - da
    return sa if sa < ida else ida


@kernel(inline="always")
def _blend_channel(eq, fs, fd, s, d, sa, da, k, ka, alpha):
    """GL's blend equation ``eq`` for one channel, in float32, nothing clamped."""
    if eq == MIN:
        return min(s, d)
    if eq == MAX:
        return max(s, d)
    a = s * _blend_factor(fs, s, d, sa, da, k, ka, alpha)
    b = d * _blend_factor(fd, s, d, sa, da, k, ka, alpha)
    if eq == FUNC_ADD:
        return a + b
    if eq == FUNC_SUBTRACT:
        return a - b
    return b - a


@kernel(inline="always")
def _write(color, r, c, rgba, kind):
    """Pixel (r, c) of ``color`` gets ``rgba`` stored (WRITE_PLAIN) or through one of the
    two common blends (the kinds of softgl.raster.state.write_kind).

    The two are GL's general blend with those factors, term for term
    (``s * a + d * (1 - a)``; ``s * 1 + d * 1`` is ``s + d``), so they give
    _blend_write's bits.  Any other blend or a colour mask goes through
    ``pending`` and :func:`_flush` after the span, written out in the loops
    themselves: handing one more array to an inlined helper, or a call, in
    the per-pixel loop slowed the default path several times over (Numba's
    reference counts on the arrays, kept per pixel).
    """
    sr = np.float32(rgba[0])
    sg = np.float32(rgba[1])
    sb = np.float32(rgba[2])
    sa = np.float32(rgba[3])
    if kind == WRITE_PLAIN:
        color[r, c, 0] = sr
        color[r, c, 1] = sg
        color[r, c, 2] = sb
        color[r, c, 3] = sa
    elif kind == WRITE_ALPHA:
        ia = _ONE - sa
        color[r, c, 0] = sr * sa + color[r, c, 0] * ia
        color[r, c, 1] = sg * sa + color[r, c, 1] * ia
        color[r, c, 2] = sb * sa + color[r, c, 2] * ia
        color[r, c, 3] = sa * sa + color[r, c, 3] * ia
    else:
        color[r, c, 0] = sr + color[r, c, 0]
        color[r, c, 1] = sg + color[r, c, 1]
        color[r, c, 2] = sb + color[r, c, 2]
        color[r, c, 3] = sa + color[r, c, 3]


@exact_kernel
def _flush(color, r, c0, pending, n, bs, kc):
    """The general blend of the fragments left in ``pending[:n]`` (row k is column
    ``c0 + k`` of row ``r``), in column order; clears their flags."""
    for k in range(n):
        if pending[k, 4] != _ZERO:
            _blend_write(color, r, c0 + k, (pending[k, 0], pending[k, 1], pending[k, 2],
                                             pending[k, 3]), bs, kc)
            pending[k, 4] = _ZERO


@kernel(inline="always")
def _blend_args(st, cst):
    """(bs, kc) for :func:`_blend_write`: the state's blend slots and the blend colour."""
    return ((st[0], st[1], st[2], st[3], st[4], st[5], st[6], st[7]),
            (np.float32(cst[F_COLOR]), np.float32(cst[F_COLOR + 1]), np.float32(cst[F_COLOR + 2]),
             np.float32(cst[F_COLOR + 3])))


@kernel(inline="always")
def _face(st, base):
    """A face's seven stencil slots (func, ref, value mask, sfail, dpfail, dppass, write mask)."""
    return (st[base + SF_FUNC], st[base + SF_REF], st[base + SF_VALUE_MASK],
            st[base + SF_SFAIL], st[base + SF_DPFAIL], st[base + SF_DPPASS],
            st[base + SF_WRITE_MASK])


# The stencil's and the polygon offset's per-fragment operations are
# functions of their own, cached, and not inlined by Numba: the tile loops
# that call them are compiled anew for every fragment function, and Numba's
# IR inlining of their branches made that compile take several times as
# long.  The general blend, larger still, runs after each span (_flush).
@exact_kernel(inline="always")     # into _flush and _compose, compiled once and cached
def _blend_write(color, r, c, rgba, bs, kc):
    """Pixel (r, c) of ``color`` gets ``rgba`` through the blend and the colour mask.

    ``bs``: the packed state's first eight slots (blend on, the equations,
    the four factors, the mask), ``kc`` the blend colour as float32.
    """
    sr = np.float32(rgba[0])
    sg = np.float32(rgba[1])
    sb = np.float32(rgba[2])
    sa = np.float32(rgba[3])
    if bs[S_BLEND] != 0:
        dr = color[r, c, 0]
        dg = color[r, c, 1]
        db = color[r, c, 2]
        da = color[r, c, 3]
        ka = kc[3]
        er = bs[S_EQ_RGB]
        fs = bs[S_SRC_RGB]
        fd = bs[S_DST_RGB]
        sr, sg, sb, sa = (
            _blend_channel(er, fs, fd, sr, dr, sa, da, kc[0], ka, False),
            _blend_channel(er, fs, fd, sg, dg, sa, da, kc[1], ka, False),
            _blend_channel(er, fs, fd, sb, db, sa, da, kc[2], ka, False),
            _blend_channel(bs[S_EQ_ALPHA], bs[S_SRC_ALPHA], bs[S_DST_ALPHA], sa, da, sa, da, ka,
                           ka, True))
    mask = bs[S_MASK]
    if mask == 15:
        color[r, c, 0] = sr
        color[r, c, 1] = sg
        color[r, c, 2] = sb
        color[r, c, 3] = sa
    else:
        if mask & 1:
            color[r, c, 0] = sr
        if mask & 2:
            color[r, c, 1] = sg
        if mask & 4:
            color[r, c, 2] = sb
        if mask & 8:
            color[r, c, 3] = sa


@exact_kernel
def _polygon_offset(zplane, bbox, p, factor, units):
    """glPolygonOffset's ``m factor + r units`` for piece ``p`` (float64).

    ``m = max(|dz/dx|, |dz/dy|)``; ``r = 2**(e - 23)``, ``e`` the exponent of
    the plane's largest depth over the piece's bounding box (at least
    2**-126): the float32 depth buffer's resolution there (softgl.raster.state).
    """
    _lo, hi = depth_bounds(zplane, p, np.int64(bbox[p, 0]), np.int64(bbox[p, 2]),
                           np.int64(bbox[p, 1]), np.int64(bbox[p, 3]))
    _mant, e = math.frexp(max(hi, 2.0 ** -126))
    return max(abs(zplane[p, 1]), abs(zplane[p, 2])) * factor + math.ldexp(1.0, e - 24) * units


@exact_kernel
def _offset_depth(z, offset):
    """A fragment's depth moved by the polygon offset, in float64, then float32 in [0, 1].

    An offset that is NaN (``inf - inf`` from a huge factor and units of
    opposite signs) leaves the depth as it is.
    """
    if offset != offset:
        return z
    zo = np.float32(np.float64(z) + offset)
    return _ZERO if zo < _ZERO else (_ONE if zo > _ONE else zo)


@exact_kernel
def _stencil_passes(face, stored):
    """GL's stencil test of a face (:func:`_face`'s seven): ``(ref & value_mask) func
    (stored & value_mask)``."""
    vm = face[2]
    return depth_passes(face[1] & vm, np.int64(stored) & vm, face[0])


@exact_kernel
def _stencil_write(stencil, r, c, op, ref, write_mask):
    """GL's stencil operation ``op`` on pixel (r, c) of the 8-bit buffer, through the write mask."""
    old = np.int64(stencil[r, c])
    if op == KEEP:
        return
    if op == ZERO:
        new = np.int64(0)
    elif op == REPLACE:
        new = np.int64(ref)
    elif op == INCR:
        new = min(old + 1, 255)
    elif op == DECR:
        new = max(old - 1, 0)
    elif op == INVERT:
        new = ~old & 255
    elif op == INCR_WRAP:
        new = (old + 1) & 255
    else:                                   # DECR_WRAP
        new = (old - 1) & 255
    stencil[r, c] = np.uint8((old & ~write_mask) | (new & write_mask))


_NO_RGBA = (np.float32(0.0), np.float32(0.0), np.float32(0.0), np.float32(0.0))


@kernel
def _compose(color, src, mask, st, cst, clip, stencil):
    # A compiled program's image into the target: its written pixels inside
    # the scissor box that pass the stencil test through the same blend and
    # mask as a fragment function's (discarded ones leave it as is).
    height = color.shape[0]
    face = _face(st, S_STENCIL_FRONT)
    bs, kc = _blend_args(st, cst)
    kind = st[S_WRITE]
    for py in range(max(clip[2], 0), min(clip[3], height - 1) + 1):
        r = height - 1 - py
        for c in range(max(clip[0], 0), min(clip[1], color.shape[1] - 1) + 1):
            if mask[r, c]:
                if st[S_STENCIL] != 0 and not _stencil_passes(face, stencil[r, c]):
                    _stencil_write(stencil, r, c, face[3], face[1], face[6])
                    continue
                rgba = (src[r, c, 0], src[r, c, 1], src[r, c, 2], src[r, c, 3])
                if kind == WRITE_GENERAL:
                    _blend_write(color, r, c, rgba, bs, kc)
                else:
                    _write(color, r, c, rgba, kind)
                if st[S_STENCIL] != 0:
                    _stencil_write(stencil, r, c, face[5], face[1], face[6])


# The frames between the tile loops and a user's fragment function.  They
# give the function Numba's default flags (see user_call_kernel) and stop an
# exception it raises: ``ok`` is False and the loop returns normally.  An
# exception let through would make the loop return at once without releasing
# its references (Numba's caller does not clean up after a callee that
# raised), leaking the target's arrays with every failed draw; the exception
# is raised again from Python (_raise_fragment_error).

@user_call_kernel
def _call_fragment(fragment, v, x, y, uniforms):
    try:
        rgba = fragment(v, x, y, uniforms)
    except Exception:
        return False, _NO_RGBA
    return True, (np.float32(rgba[0]), np.float32(rgba[1]), np.float32(rgba[2]),
                  np.float32(rgba[3]))


@user_call_kernel
def _call_fullscreen(fragment, x, y, uniforms):
    try:
        rgba = fragment(x, y, uniforms)
    except Exception:
        return False, _NO_RGBA
    return True, (np.float32(rgba[0]), np.float32(rgba[1]), np.float32(rgba[2]),
                  np.float32(rgba[3]))


@shader_kernel(exact=True)
def _draw_tiles(part, nparts, tile_start, tile_items, edges, bbox, zplane, ids, ccw, width,
                height, tile, ntx, setup, indices, varyings, fragment, uniforms, st, cst, color,
                depth, stencil, failed, clip):
    # Thread ``part`` of ``nparts`` draws tiles part, part + nparts, ...: tiles
    # dealt round-robin, as tile.tile_order does for prange.  When the
    # fragment raises, row ``part`` of ``failed`` gets (1, tile, x, y, v...)
    # of that fragment and the part returns; every part stops at its next
    # tile once one has failed.
    ntiles = tile_start.shape[0] - 1
    nv = varyings.shape[1]
    depth_test = st[S_DEPTH_TEST] != 0
    depth_func = st[S_DEPTH_FUNC]
    depth_write = st[S_DEPTH_WRITE] != 0
    # Early-z needs a bound on the tile's farthest depth: less and lequal only.
    leq = depth_func == DEPTH_LEQUAL
    offset = depth_test and st[S_OFFSET] != 0
    factor = cst[F_OFFSET_FACTOR]
    units = cst[F_OFFSET_UNITS]
    use_stencil = st[S_STENCIL] != 0
    front_ccw = st[S_FRONT_CCW] != 0
    # Early-z needs a bound on the tile's farthest depth (less and lequal),
    # the plane's own depths (no polygon offset), and no stencil test (whose
    # operations see the fragments that fail the depth test).
    early_z = depth_test and (depth_func == DEPTH_LESS or leq) and not offset \
        and not use_stencil
    zo = 0.0
    face = _face(st, S_STENCIL_FRONT)
    bs, kc = _blend_args(st, cst)
    kind = st[S_WRITE]
    pending = np.zeros((tile, 5), np.float32)
    zfar_bits = np.zeros(1, np.int32)
    zfar_f32 = zfar_bits.view(np.float32)
    depth_bits = depth.reshape(-1).view(np.int32)
    for k in range(part, ntiles, nparts):
        if _any_failed(failed):
            return
        v = np.empty(nv, np.float32)
        rect = tile_rect(k, ntx, tile, width, height)
        c_lo, c_hi, py_lo, py_hi = rect
        box = scissored(rect, clip)
        if box[0] > box[1] or box[2] > box[3]:
            continue
        # Early-z as in tile.raster_tiles: skip pieces that fail everywhere.
        zfar = 1.0
        if early_z:
            zfar_bits[0] = tile_max_depth_bits(depth_bits, c_lo, c_hi, py_lo, py_hi, width, height)
            zfar = np.float64(zfar_f32[0])
        for j in range(tile_start[k], tile_start[k + 1]):
            p = tile_items[j]
            drawn, x0, x1, y0, y1, zhi = piece_in_tile(bbox, zplane, p, box, early_z, zfar, leq)
            if not drawn:
                continue
            mask = classify_rect(edges, p, x0, x1, y0, y1)
            if mask < 0:
                continue
            if early_z and depth_write and covers_tile(mask, x0, x1, y0, y1, rect):
                zfar = min(zfar, zhi)   # zhi is clamped to [0, 1], as every depth is
            t = ids[p]
            i0 = indices[t, 0]
            i1 = indices[t, 1]
            i2 = indices[t, 2]
            zc = zplane[p, 0]
            zx = zplane[p, 1]
            zy = zplane[p, 2]
            zx32 = np.float32(zx)
            if offset:
                zo = _polygon_offset(zplane, bbox, p, factor, units)
            if use_stencil:
                face = _face(st, S_STENCIL_FRONT if ccw[p] == front_ccw else S_STENCIL_BACK)
            # The same row walk as tile.raster_piece; the pixels then go one
            # at a time, as each one calls the fragment function (the
            # visibility path's depth span is a select-and-store SIMD loop,
            # which a call per pixel rules out).
            walk = row_walk(edges, p, mask, y0)
            for py in range(y0, y1 + 1):
                lo, hi, walk = walk_row(walk, x0, x1)
                if lo > hi:
                    continue
                r = height - 1 - py
                zb = row_depth_base(zc, zx, zy, py, c_lo)
                y = py + 0.5
                for px in range(lo, hi + 1):
                    z = piece_depth(zb, zx32, px - c_lo)
                    if offset:
                        z = _offset_depth(z, zo)
                    if use_stencil and not _stencil_passes(face, stencil[r, px]):
                        _stencil_write(stencil, r, px, face[3], face[1], face[6])
                        continue
                    if depth_test:
                        if not depth_passes(z, depth[r, px], depth_func):
                            if use_stencil:
                                _stencil_write(stencil, r, px, face[4], face[1], face[6])
                            continue
                    x = px + 0.5
                    b0, b1, b2 = barycentrics(setup, t, x, y)
                    for m in range(nv):
                        v[m] = np.float32(b0 * varyings[i0, m] + b1 * varyings[i1, m]
                                          + b2 * varyings[i2, m])
                    ok, rgba = _call_fragment(fragment, v, np.float32(x), np.float32(y), uniforms)
                    if not ok:
                        # v again: the function may have written into its copy.
                        for m in range(nv):
                            failed[part, 4 + m] = np.float32(b0 * varyings[i0, m]
                                                             + b1 * varyings[i1, m]
                                                             + b2 * varyings[i2, m])
                        _record_failure(failed, part, k, x, y)
                        if kind == WRITE_GENERAL:
                            _flush(color, r, lo, pending, px - lo, bs, kc)
                        return
                    if kind == WRITE_GENERAL:
                        pending[px - lo, 0] = rgba[0]
                        pending[px - lo, 1] = rgba[1]
                        pending[px - lo, 2] = rgba[2]
                        pending[px - lo, 3] = rgba[3]
                        pending[px - lo, 4] = _ONE
                    else:
                        _write(color, r, px, rgba, kind)
                    if depth_test and depth_write:
                        depth[r, px] = z
                    if use_stencil:
                        _stencil_write(stencil, r, px, face[5], face[1], face[6])
                if kind == WRITE_GENERAL:
                    _flush(color, r, lo, pending, hi - lo + 1, bs, kc)


@shader_kernel
def _fullscreen_rows(part, nparts, fragment, uniforms, st, cst, color, stencil, failed, clip):
    # Thread ``part`` of ``nparts`` shades rows part, part + nparts, ... (of
    # the scissor box ``clip``); ``failed`` as in _draw_tiles, with the row
    # for the tile.
    height = color.shape[0]
    width = color.shape[1]
    r_lo = height - 1 - min(clip[3], height - 1)
    r_hi = height - 1 - max(clip[2], 0)
    c_lo = max(clip[0], 0)
    c_hi = min(clip[1], width - 1)
    bs, kc = _blend_args(st, cst)
    kind = st[S_WRITE]
    use_stencil = st[S_STENCIL] != 0
    face = _face(st, S_STENCIL_FRONT)
    pending = np.zeros((max(c_hi - c_lo + 1, 1), 5), np.float32)
    for r in range(r_lo + part, r_hi + 1, nparts):
        if _any_failed(failed):
            return
        y = np.float32(height - r - 0.5)
        for c in range(c_lo, c_hi + 1):
            # a full-screen pass is one front face; no depth test
            if use_stencil and not _stencil_passes(face, stencil[r, c]):
                _stencil_write(stencil, r, c, face[3], face[1], face[6])
                continue
            x = np.float32(c + 0.5)
            ok, rgba = _call_fullscreen(fragment, x, y, uniforms)
            if not ok:
                _record_failure(failed, part, r, x, y)
                if kind == WRITE_GENERAL:
                    _flush(color, r, c_lo, pending, c - c_lo, bs, kc)
                return
            if kind == WRITE_GENERAL:
                pending[c - c_lo, 0] = rgba[0]
                pending[c - c_lo, 1] = rgba[1]
                pending[c - c_lo, 2] = rgba[2]
                pending[c - c_lo, 3] = rgba[3]
                pending[c - c_lo, 4] = _ONE
            else:
                _write(color, r, c, rgba, kind)
            if use_stencil:
                _stencil_write(stencil, r, c, face[5], face[1], face[6])
        if kind == WRITE_GENERAL:
            _flush(color, r, c_lo, pending, c_hi - c_lo + 1, bs, kc)


@kernel(inline="always")
def _any_failed(failed):
    for i in range(failed.shape[0]):
        if failed[i, 0] != 0.0:
            return True
    return False


@kernel(inline="always")
def _record_failure(failed, part, where, x, y):
    failed[part, 1] = where
    failed[part, 2] = x
    failed[part, 3] = y
    failed[part, 0] = 1.0


def _part_count():
    return max(1, numba.get_num_threads())


def _run_parts(kernel_fn, *args):
    """Run ``kernel_fn(part, nparts, *args)`` for every part on a thread pool.

    The kernels release the GIL, so the parts run in parallel on
    ``numba.get_num_threads()`` threads; each part owns fixed tiles or rows
    (no shared writes), so the image does not depend on the thread count.
    ``prange`` is not used here because Numba's parallel loops cannot take
    a uniforms namedtuple that nests other tuples (a texture inside a
    user's uniforms, say).
    """
    n = _part_count()
    if n == 1:
        kernel_fn(0, 1, *args)
        return
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=n) as pool:
        for f in [pool.submit(kernel_fn, part, n, *args) for part in range(n)]:
            f.result()


def _failure_record(nv):
    """The kernels' ``failed`` rows: (failed, tile or row, x, y, v[0..nv)), one per part.

    float64 holds every float32 varying, coordinate and tile index exactly.
    """
    return np.zeros((_part_count(), 4 + nv), np.float64)


def _raise_fragment_error(failed, fragment, uniforms, what, with_varyings):
    """Raise the exception the fragment raised inside a kernel, if one did.

    The kernel stopped it (see _call_fragment); the fragment is called once
    more, from Python, with the arguments it raised on (the first failure in
    tile or row order), which raises the same exception with its own message
    from the same compiled code.  A function that does not raise again (one
    that depends on state it changes) gets a RuntimeError saying so.
    """
    rows = np.flatnonzero(failed[:, 0])
    if not rows.size:
        return
    row = failed[rows[np.argmin(failed[rows, 1])]]
    x, y = np.float32(row[2]), np.float32(row[3])
    args = (x, y, uniforms)
    if with_varyings:
        args = (row[4:].astype(np.float32),) + args
    name = getattr(fragment, "__name__", repr(fragment))
    note = (f"raised by the fragment function {name!r} at gl_FragCoord.xy = ({x}, {y}) "
            f"in softgl.raster.{what}; the pixels shaded before it keep their new values")
    try:
        fragment(*args)
    except Exception as e:
        if hasattr(e, "add_note"):   # Python 3.11+
            e.add_note(note)
        raise
    raise RuntimeError(f"the fragment function {name!r} raised an exception in softgl.raster.{what} "
                       f"at gl_FragCoord.xy = ({x}, {y}), but not when called again there "
                       "from Python")


#: Options of a full-screen pass: the per-fragment operations that apply
#: without geometry or depth.
_FULLSCREEN_OPTIONS = ("blend", "blend_equation", "blend_color", "color_mask", "scissor",
                       "stencil")


def _stencil_attachment(target, st, height, width):
    """``(st, stencil)``: the target's stencil array (or a stand-in) and the packed state
    with the test off where there is none (GL: it passes and nothing is kept)."""
    stencil = getattr(target, "stencil", None)
    if stencil is None:
        return st[:S_STENCIL] + (0,) + st[S_STENCIL + 1:], np.zeros((1, 1), np.uint8)
    if not isinstance(stencil, np.ndarray) or stencil.shape != (height, width) \
            or stencil.dtype != np.uint8 or not stencil.flags.c_contiguous \
            or not stencil.flags.writeable:
        raise ValueError(f"stencil attachment must be a writeable C-contiguous ({height}, "
                         f"{width}) uint8 array or None")
    return st, stencil


def _fullscreen_state(state, options):
    """The RenderState of a full-screen pass; options that need geometry or depth are refused
    (a ``state=`` record's other fields are simply not used)."""
    rs = RenderState.of(state, options)
    ignored = [k for k in options if k not in _FULLSCREEN_OPTIONS]
    if ignored:
        raise ValueError(f"shade_fullscreen has no geometry or depth: {ignored[0]}= does not "
                         f"apply (it takes {list(_FULLSCREEN_OPTIONS)})")
    return rs


def _color_target(target):
    color = getattr(target, "color", target)
    if not isinstance(color, np.ndarray) or color.ndim != 3 or color.shape[2] != 4 \
            or color.dtype != np.float32 or not color.flags.c_contiguous:
        raise ValueError("target must be a Framebuffer or a C-contiguous (H, W, 4) float32 array")
    if not color.flags.writeable:
        raise ValueError("target's colour array is read-only")
    return color


def _check_fragment(fragment):
    # Numba types its function arguments: a plain Python function (or None)
    # would fail deep inside the compiler with a typing error.
    import inspect

    if fragment is None or not callable(fragment) or inspect.isfunction(fragment) \
            or inspect.ismethod(fragment) or inspect.isbuiltin(fragment):
        kind = "a plain Python function" if callable(fragment) else repr(fragment)
        raise ValueError(f"fragment must be a Numba-compiled function (@numba.njit), got {kind}")


def _check_returns_rgba(fragment, argtypes, what):
    """Compile ``fragment`` for ``argtypes`` and check it returns 4 numbers (r, g, b, a).

    A tuple of another length would be read past its end by the blend
    (garbage alpha, silently, without bounds checks).
    """
    from numba import types

    try:
        fragment.compile(argtypes)
        rt = fragment.overloads[argtypes].signature.return_type
    except Exception:   # typing errors surface as before, when the kernel compiles
        return
    ok = isinstance(rt, types.BaseTuple) and len(rt) == 4 and all(
        isinstance(t, (types.Number, types.Boolean)) for t in rt)
    if not ok:
        raise ValueError(f"{what} must return (r, g, b, a), a tuple of 4 numbers; "
                         f"{getattr(fragment, '__name__', 'it')} returns {rt}")


def draw(framebuffer, pos_clip, varyings, indices, fragment, uniforms=(), *, mode="triangles",
         point_size=None, line_width=None, state=None, **options):
    """Draw an indexed triangle mesh with a fragment function (forward shading).

    ``framebuffer``: a :class:`softgl.framebuffer.Framebuffer` (or anything
    with ``.color`` (H, W, 4) float32, ``.depth`` (H, W) float32 or None and
    optionally ``.stencil`` (H, W) uint8).  ``varyings``: (N, V) float32 or
    None.  See the module docstring for ``fragment`` and the depth rules.
    ``mode``: ``"triangles"`` (``indices`` (T, 3) int32),
    ``"triangle_strip"`` or ``"triangle_fan"`` (``indices`` a 1-D int32
    list of vertices, or None for all in order), assembled as GL does
    (:mod:`softgl.raster.primitives`), or ``"points"`` (``indices`` as for a
    strip), squares of ``point_size`` (a number, default 1, or one per
    vertex: gl_PointSize) whose fragments get ``gl_PointCoord`` after the
    varyings in ``v``, or ``"lines"``, ``"line_strip"`` or ``"line_loop"``
    (``indices`` as for a strip), segments of ``line_width`` (default 1)
    rasterized by GL's diamond-exit rule (:mod:`softgl.raster.lines`).

    The fixed-function state is a :class:`softgl.raster.RenderState`
    (``state=``) and/or its fields as keywords, which override it:
    ``blend``, ``blend_equation``, ``blend_color``, ``color_mask``,
    ``depth_test``, ``depth_func``, ``depth_write``, ``cull``
    (``cull_back=True`` is ``cull="back"``), ``front_face``,
    ``polygon_offset``, ``depth_clamp``, ``stencil``, ``stencil_back`` and
    ``scissor`` (``(x, y, width, height)`` in window
    pixels, y up: fragments outside it are neither shaded nor written).

    ``framebuffer`` may be a
    :class:`softgl.raster.multisample.MultisampleFramebuffer`: coverage,
    depth, stencil and blending per sample, the fragment shaded at the
    pixel centre; lines are then GL's multisample rectangles.
    """
    rs = RenderState.of(state, options)
    planes = framebuffer.planes() if isinstance(framebuffer, MultisampleFramebuffer) else None
    target = planes[0] if planes else framebuffer
    color = _color_target(target)
    height, width = color.shape[:2]
    depth = getattr(target, "depth", None)
    _check_fragment(fragment)
    points = isinstance(mode, str) and mode == "points"
    lines = isinstance(mode, str) and mode in LINE_MODES
    if point_size is not None and not points:
        raise ValueError(f"point_size is for mode='points', not {mode!r}")
    if line_width is not None and not lines:
        raise ValueError(f"line_width is for the line modes {list(LINE_MODES)}, not {mode!r}")
    if lines:
        lw = 1.0 if line_width is None else line_width
        width_px = line_width_value(lw)      # checks it
        if planes:      # GL's multisample lines: rectangles of the width, not rounded
            width_px = min(max(float(lw), 1.0), float(MAX_LINE_WIDTH))
    if points or lines:
        pos_clip, _ = _check_geometry(pos_clip, np.zeros((0, 3), np.int32))
        vertices = vertex_list(mode, indices, pos_clip.shape[0])
    else:
        if not (isinstance(mode, str) and mode == "triangles"):
            indices = assemble(mode, indices, np.shape(pos_clip)[0] if np.ndim(pos_clip) else 0)
        pos_clip, indices = _check_geometry(pos_clip, indices)
    if varyings is None:
        varyings = np.zeros((pos_clip.shape[0], 0), np.float32)
    varyings = np.asarray(varyings)
    if varyings.ndim == 1:
        varyings = varyings[:, None]
    if varyings.ndim != 2 or varyings.shape[0] != pos_clip.shape[0]:
        raise ValueError(f"varyings must be (N, V) with N = {pos_clip.shape[0]}, got {varyings.shape}")
    if varyings.dtype != np.float32:
        raise ValueError(f"varyings must be float32, got {varyings.dtype}")
    varyings = np.ascontiguousarray(varyings)
    if points:
        sizes = point_size_array(1.0 if point_size is None else point_size, pos_clip.shape[0])
        pos_clip, varyings, indices = point_quads(pos_clip, varyings, vertices, sizes, width,
                                                  height, rs.depth_clamp)
    if points or lines:
        # points and lines are front faces, never culled, and take no polygon offset
        rs = dataclasses.replace(rs, cull=None, front_face="ccw", polygon_offset=None)
    st, cst = rs.packed()
    use_depth = bool(rs.depth_test) and depth is not None
    if depth is None:
        depth = np.ones((1, 1), np.float32)
    elif not isinstance(depth, np.ndarray) or depth.shape != (height, width) \
            or depth.dtype != np.float32 or not depth.flags.c_contiguous or not depth.flags.writeable:
        raise ValueError(f"depth attachment must be a writeable C-contiguous ({height}, {width}) "
                         "float32 array or None")
    st = st[:S_DEPTH_TEST] + (int(use_depth),) + st[S_DEPTH_TEST + 1:]
    st, stencil = _stencil_attachment(target, st, height, width)
    clip = scissor_box(rs.scissor, width, height)
    _check_returns_rgba(fragment, (numba.float32[::1], numba.float32, numba.float32,
                                   numba.typeof(uniforms)), "fragment(v, x, y, uniforms)")
    if lines and planes:
        pos_clip, varyings, indices = line_rectangles(pos_clip, varyings, segments(mode, vertices),
                                                      width, height, width_px, rs.depth_clamp)
        lines = False
    if lines:
        pieces, pos_clip, varyings, indices = line_pieces(
            pos_clip, varyings, segments(mode, vertices), width, height, width_px,
            rs.depth_clamp)
    else:
        cull = rs.cull_bits() | (CULL_MULTISAMPLE if planes else 0)
        pieces = _prepare(pos_clip, indices, width, height, cull)   # this call's own arrays
    if not pieces.count:
        return
    setup = triangle_setup(pos_clip, indices, width, height)
    failed = _failure_record(varyings.shape[1])
    if planes is None:
        passes = [(pieces.edges, pieces.zplane, color, depth, stencil)]
    else:
        # one pass per sample, the edges and depths moved to it (module multisample)
        passes = []
        for plane, offset in zip(planes, sample_offsets(len(planes))):
            edges, zplane = at_sample(pieces.edges, pieces.zplane, offset)
            passes.append((edges, zplane, plane.color,
                           plane.depth if plane.depth is not None else depth,
                           plane.stencil if plane.stencil is not None else stencil))
    with _target_lock(framebuffer):
        for edges, zplane, color_s, depth_s, stencil_s in passes:
            _run_parts(_draw_tiles, pieces.tile_start, pieces.tile_items, edges, pieces.bbox,
                       zplane, pieces.ids, pieces.ccw, width, height, config.TILE_SIZE,
                       pieces.ntx, setup, indices, varyings, fragment, uniforms, st, cst, color_s,
                       depth_s, stencil_s, failed, clip)
            if failed[:, 0].any():
                break
    _raise_fragment_error(failed, fragment, uniforms, "draw", True)


def shade_fullscreen(target, fragment, uniforms=(), *, textures=None, state=None, **options):
    """Run ``fragment(x, y, uniforms) -> (r, g, b, a)`` on every pixel of ``target``.

    ``target`` is a Framebuffer (its colour attachment is written; depth is
    untouched, as a full-screen pass with the depth test off) or an
    (H, W, 4) float32 array.  ``x, y`` are ``gl_FragCoord.xy``.  The
    state's ``blend``, ``blend_equation``, ``blend_color``, ``color_mask``
    and ``scissor`` apply as in :func:`draw` (``state=`` and/or keywords).

    ``fragment`` may also be a compiled GLSL fragment program
    (:func:`softgl.compile_glsl`): then ``uniforms`` is a dict by GLSL name,
    ``textures`` binds its samplers by name, output 0 goes through the same
    blend, and the pixels it discards keep the target's colour.

    On a :class:`softgl.raster.multisample.MultisampleFramebuffer` the pass
    covers every sample: each pixel's colour goes to all its samples
    (blended, stencil-tested per sample).
    """
    if isinstance(target, MultisampleFramebuffer):
        with _target_lock(target):
            for plane in target.planes():
                shade_fullscreen(plane, fragment, uniforms, textures=textures, state=state,
                                 **options)
        return
    color = _color_target(target)
    rs = _fullscreen_state(state, options)
    st, cst = rs.packed()
    height, width = color.shape[:2]
    st, stencil = _stencil_attachment(target, st, height, width)
    clip = scissor_box(rs.scissor, width, height)
    if hasattr(fragment, "render_with_mask"):
        fragment._float_output("shade_fullscreen")
        src, mask = fragment.render_with_mask((width, height), uniforms=dict(uniforms or {}),
                                              textures=textures)
        with _target_lock(target):
            _compose(color, src, mask, st, cst, clip, stencil)
        return
    if textures is not None:
        raise TypeError("textures= is for compiled GLSL programs; a fragment function reads "
                        "its textures from its uniforms")
    _check_fragment(fragment)
    _check_returns_rgba(fragment, (numba.float32, numba.float32, numba.typeof(uniforms)),
                        "fragment(x, y, uniforms)")
    failed = _failure_record(0)
    with _target_lock(target):
        _run_parts(_fullscreen_rows, fragment, uniforms, st, cst, color, stencil, failed, clip)
    _raise_fragment_error(failed, fragment, uniforms, "shade_fullscreen", False)
