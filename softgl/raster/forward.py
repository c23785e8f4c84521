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

Blending (the GL blend equation ``GL_FUNC_ADD`` on all four channels of the
float target, no clamping, as for an RGBA32F attachment):

* ``None``: replace;
* ``"alpha"``: ``glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA)``,
  ``dst = src * a + dst * (1 - a)`` (alpha too);
* ``"additive"``: ``glBlendFunc(GL_ONE, GL_ONE)``, ``dst = src + dst``.

Scissor: ``scissor=(x, y, width, height)`` in window pixels (y up) is
GL's scissor test; fragments outside the box are neither shaded nor
written, and tiles wholly outside it are skipped.

Depth: as GL, a fragment is shaded only when it passes the depth test
(early depth test: fragment functions cannot write depth or discard);
depth is written only with the test enabled and ``depth_write``.  A target
without a depth attachment draws with the test off.  Pieces that cannot
pass the depth test anywhere in a tile are skipped whole, as in
:func:`softgl.raster.rasterize` (exact: only fragments that would fail are
skipped).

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

import threading

import numba
import numpy as np

from .. import config
from .._jit import kernel, shader_kernel, user_call_kernel
from .interp import barycentrics, triangle_setup
from .tile import (
    DEPTH_ALWAYS, DEPTH_LEQUAL, classify_rect, covers_tile, depth_passes, piece_depth,
    piece_in_tile, row_depth_base, row_walk, scissored, tile_max_depth_bits, tile_rect, walk_row,
)
from .visibility import _check_geometry, _depth_func, _prepare, scissor_box

BLEND_NONE = 0
BLEND_ALPHA = 1
BLEND_ADDITIVE = 2
BLENDS = {None: BLEND_NONE, "none": BLEND_NONE, "alpha": BLEND_ALPHA, "additive": BLEND_ADDITIVE}

_ONE = np.float32(1.0)

#: The lock of targets that have none of their own (bare arrays, other objects).
_BARE_TARGET_LOCK = threading.RLock()


def _target_lock(target):
    lock = getattr(target, "_lock", None)
    return lock if lock is not None and hasattr(lock, "__enter__") else _BARE_TARGET_LOCK


@kernel(inline="always")
def _blend_write(color, r, c, rgba, blend):
    sr = np.float32(rgba[0])
    sg = np.float32(rgba[1])
    sb = np.float32(rgba[2])
    sa = np.float32(rgba[3])
    if blend == BLEND_ALPHA:
        ia = _ONE - sa
        color[r, c, 0] = sr * sa + color[r, c, 0] * ia
        color[r, c, 1] = sg * sa + color[r, c, 1] * ia
        color[r, c, 2] = sb * sa + color[r, c, 2] * ia
        color[r, c, 3] = sa * sa + color[r, c, 3] * ia
    elif blend == BLEND_ADDITIVE:
        color[r, c, 0] += sr
        color[r, c, 1] += sg
        color[r, c, 2] += sb
        color[r, c, 3] += sa
    else:
        color[r, c, 0] = sr
        color[r, c, 1] = sg
        color[r, c, 2] = sb
        color[r, c, 3] = sa


_NO_RGBA = (np.float32(0.0), np.float32(0.0), np.float32(0.0), np.float32(0.0))


@kernel
def _compose(color, src, mask, blend):
    # A compiled program's image into the target: its written pixels through
    # the same blend as a fragment function's (discarded ones leave it as is).
    for r in range(color.shape[0]):
        for c in range(color.shape[1]):
            if mask[r, c]:
                _blend_write(color, r, c, (src[r, c, 0], src[r, c, 1], src[r, c, 2],
                                           src[r, c, 3]), blend)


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
def _draw_tiles(part, nparts, tile_start, tile_items, edges, bbox, zplane, ids, width, height,
                tile, ntx, setup, indices, varyings, fragment, uniforms, depth_test, depth_func,
                depth_write, blend, color, depth, failed, clip):
    # Thread ``part`` of ``nparts`` draws tiles part, part + nparts, ...: tiles
    # dealt round-robin, as tile.tile_order does for prange.  When the
    # fragment raises, row ``part`` of ``failed`` gets (1, tile, x, y, v...)
    # of that fragment and the part returns; every part stops at its next
    # tile once one has failed.
    ntiles = tile_start.shape[0] - 1
    nv = varyings.shape[1]
    early_z = depth_test and depth_func != DEPTH_ALWAYS
    leq = depth_func == DEPTH_LEQUAL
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
                zfar = min(zfar, zhi)
            t = ids[p]
            i0 = indices[t, 0]
            i1 = indices[t, 1]
            i2 = indices[t, 2]
            zc = zplane[p, 0]
            zx = zplane[p, 1]
            zy = zplane[p, 2]
            zx32 = np.float32(zx)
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
                    if depth_test:
                        if not depth_passes(z, depth[r, px], depth_func):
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
                        return
                    _blend_write(color, r, px, rgba, blend)
                    if depth_test and depth_write:
                        depth[r, px] = z


@shader_kernel
def _fullscreen_rows(part, nparts, fragment, uniforms, blend, color, failed):
    # Thread ``part`` of ``nparts`` shades rows part, part + nparts, ...;
    # ``failed`` as in _draw_tiles, with the row for the tile.
    height = color.shape[0]
    width = color.shape[1]
    for r in range(part, height, nparts):
        if _any_failed(failed):
            return
        y = np.float32(height - r - 0.5)
        for c in range(width):
            x = np.float32(c + 0.5)
            ok, rgba = _call_fullscreen(fragment, x, y, uniforms)
            if not ok:
                _record_failure(failed, part, r, x, y)
                return
            _blend_write(color, r, c, rgba, blend)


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


def _blend_mode(blend):
    try:
        return BLENDS[blend if blend is None else str(blend).lower()]
    except KeyError:
        raise ValueError(f"blend must be None, 'alpha' or 'additive', got {blend!r}") from None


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


def draw(framebuffer, pos_clip, varyings, indices, fragment, uniforms=(), *, blend=None,
         depth_test=True, depth_func="less", depth_write=True, cull_back=False, scissor=None):
    """Draw an indexed triangle mesh with a fragment function (forward shading).

    ``framebuffer``: a :class:`softgl.framebuffer.Framebuffer` (or anything
    with ``.color`` (H, W, 4) float32 and ``.depth`` (H, W) float32 or None).
    ``varyings``: (N, V) float32 or None.  See the module docstring for
    ``fragment``, ``blend`` and the depth rules.  ``scissor``: GL's scissor
    test, ``(x, y, width, height)`` in window pixels (y up): fragments
    outside it are neither shaded nor written.
    """

    color = _color_target(framebuffer)
    height, width = color.shape[:2]
    depth = getattr(framebuffer, "depth", None)
    _check_fragment(fragment)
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
    func = _depth_func(depth_func)
    use_depth = bool(depth_test) and depth is not None
    if depth is None:
        depth = np.ones((1, 1), np.float32)
    elif not isinstance(depth, np.ndarray) or depth.shape != (height, width) \
            or depth.dtype != np.float32 or not depth.flags.c_contiguous or not depth.flags.writeable:
        raise ValueError(f"depth attachment must be a writeable C-contiguous ({height}, {width}) "
                         "float32 array or None")
    mode = _blend_mode(blend)
    clip = scissor_box(scissor, width, height)
    _check_returns_rgba(fragment, (numba.float32[::1], numba.float32, numba.float32,
                                   numba.typeof(uniforms)), "fragment(v, x, y, uniforms)")
    pieces = _prepare(pos_clip, indices, width, height, cull_back)   # work arrays of this call only
    if not pieces.count:
        return
    setup = triangle_setup(pos_clip, indices, width, height)
    failed = _failure_record(varyings.shape[1])
    with _target_lock(framebuffer):
        _run_parts(_draw_tiles, pieces.tile_start, pieces.tile_items, pieces.edges, pieces.bbox,
                   pieces.zplane, pieces.ids, width, height, config.TILE_SIZE, pieces.ntx, setup,
                   indices, varyings, fragment, uniforms, use_depth, func, bool(depth_write), mode,
                   color, depth, failed, clip)
    _raise_fragment_error(failed, fragment, uniforms, "draw", True)


def shade_fullscreen(target, fragment, uniforms=(), *, blend=None, textures=None):
    """Run ``fragment(x, y, uniforms) -> (r, g, b, a)`` on every pixel of ``target``.

    ``target`` is a Framebuffer (its colour attachment is written; depth is
    untouched, as a full-screen pass with the depth test off) or an
    (H, W, 4) float32 array.  ``x, y`` are ``gl_FragCoord.xy``.

    ``fragment`` may also be a compiled GLSL fragment program
    (:func:`softgl.compile_glsl`): then ``uniforms`` is a dict by GLSL name,
    ``textures`` binds its samplers by name, output 0 goes through the same
    blend, and the pixels it discards keep the target's colour.
    """
    color = _color_target(target)
    if hasattr(fragment, "render_with_mask"):
        fragment._float_output("shade_fullscreen")
        mode = _blend_mode(blend)
        height, width = color.shape[:2]
        src, mask = fragment.render_with_mask((width, height), uniforms=dict(uniforms or {}),
                                              textures=textures)
        with _target_lock(target):
            _compose(color, src, mask, mode)
        return
    if textures is not None:
        raise TypeError("textures= is for compiled GLSL programs; a fragment function reads "
                        "its textures from its uniforms")
    _check_fragment(fragment)
    mode = _blend_mode(blend)
    _check_returns_rgba(fragment, (numba.float32, numba.float32, numba.typeof(uniforms)),
                        "fragment(x, y, uniforms)")
    failed = _failure_record(0)
    with _target_lock(target):
        _run_parts(_fullscreen_rows, fragment, uniforms, mode, color, failed)
    _raise_fragment_error(failed, fragment, uniforms, "shade_fullscreen", False)
