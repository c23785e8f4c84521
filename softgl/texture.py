"""Textures and samplers: 2D textures and cube maps, GLSL ``texture*`` as kernels.

Conventions (``docs/conventions.md``):

* A texture is made from an image array ``(H, W, C)`` float32, row 0 at
  the **top**, ``C`` in 1..4.  Texture coordinate ``u = 0`` is the left
  column and **``v = 0`` the bottom row** (GL's ``t`` axis runs up from the
  first row GL stores, and softgl's GL reference uploads images flipped, as
  three.js does with ``flipY``).  So a framebuffer's colour attachment used
  as a texture samples the same pixel at ``uv = gl_FragCoord.xy /
  resolution`` as GL.
* Texel centres are at ``((i + 0.5) / W, (j + 0.5) / H)``; nearest picks
  ``floor(u W)``, bilinear filters at ``u W - 0.5`` (OpenGL 4.6 §8.14.2).
* Sampling always returns 4 floats, padded like GL: missing green and blue
  are 0, missing alpha is 1 (``(r, 0, 0, 1)`` for a one-channel texture).
* Wrap modes apply to integer texel coordinates (OpenGL 4.6 Table 8.20):
  ``"repeat"`` (``i mod size``), ``"clamp_to_edge"`` (clamp to
  ``[0, size-1]``) and ``"mirrored_repeat"`` (``(size-1) - mirror((i mod
  2 size) - size)`` with ``mirror(a) = a >= 0 ? a : -(1 + a)``).  One mode
  for both axes, or a pair ``(wrap_s, wrap_t)``.
* Filters: ``"nearest"``, ``"linear"`` (bilinear), and the mipmapped GL
  minification filters ``"nearest_mipmap_nearest"``,
  ``"linear_mipmap_nearest"``, ``"nearest_mipmap_linear"``,
  ``"linear_mipmap_linear"`` (alias ``"trilinear"``).  With
  ``mipmaps=True`` and a plain ``"linear"`` (``"nearest"``) filter the
  minification filter becomes ``linear_mipmap_linear``
  (``nearest_mipmap_nearest``), which is what asking for mipmaps means.
  The magnification filter is ``nearest`` for the nearest-in-level filters
  and ``linear`` otherwise.
* Mipmaps: ``mipmaps=True`` builds the chain as glGenerateMipmap does on
  llvmpipe (each level sampled bilinearly, clamp-to-edge, at the texel
  centres of the next, a 2x2 box for even sizes); or pass the levels below
  the base yourself as a list of images of GL's sizes ``max(1, W >> l)``.
  The level of detail follows §8.14.1: ``lambda = log2(rho)`` with
  ``rho = max(|(du/dx W, dv/dx H)|, |(du/dy W, dv/dy H)|)``; ``lambda <= c``
  magnifies (``c = 0.5`` for a linear magnifier with a nearest-in-level
  mipmap filter, else 0); nearest-mipmap picks level
  ``ceil(lambda + 0.5) - 1``; linear-mipmap blends levels ``floor(lambda)``
  and the next by ``fract(lambda)``.

The kernels (``kernel``: fast-math float32, as GLSL ``highp``):

* ``texture(tex, u, v)``: GLSL ``texture(sampler2D, vec2)`` at level of
  detail 0 (the magnification filter on the base level; kernels have no
  implicit derivatives);
* ``texture_lod(tex, u, v, lod)``: ``textureLod``;
* ``texture_grad(tex, u, v, dudx, dvdx, dudy, dvdy)``: ``textureGrad``,
  e.g. with derivatives from :func:`softgl.raster.barycentric_derivatives`;
* ``texture_cube(cube, dir)``, ``texture_cube_lod(cube, dir, lod)`` for
  cube maps.

``tex`` is :attr:`Texture2D.data`, a :class:`TexData` namedtuple of
arrays and ints: every texture has the same Numba type, so a shading
kernel that takes textures compiles (and caches) once.  Texels are stored as
``(N, 4)`` float32 with every level packed one after the other, row 0 at
the top; ``levels[l] = (offset, width, height)``.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import prange

from ._jit import kernel, parallel_kernel

_TEXDATA_FIELDS = ("texels", "levels", "n_levels", "min_filter", "mag_filter", "wrap_s", "wrap_t",
                   "channels")

TexData = namedtuple("TexData", _TEXDATA_FIELDS)
TexData.__doc__ = """A texture as kernels see it: pass it to ``texture(tex, u, v)`` and friends.

Fields: ``texels`` (N, 4) float32, ``levels`` (L, 3) int64 rows
``(offset, width, height)`` (L = n_levels for a 2D texture, 6 * n_levels
for a cube map, face f level l at f * n_levels + l), ``n_levels``, the
filters and wraps as this module's integer constants, ``channels``.

A plain namedtuple: Numba keeps its fields in registers, so sampling in a
pixel loop costs only the arithmetic.  (A StructRef, which can nest in any
``prange`` kernel, was measured 8x slower per sample: every field read
touches a reference count shared by all threads.)  Numba's ``prange``
cannot take tuples that nest other tuples, so kernels that receive a
user's uniforms namedtuple -- :func:`softgl.raster.draw` and
:func:`softgl.raster.shade_fullscreen` -- run their tiles on a thread pool
instead of ``prange``.
"""


# Filters (GL's names).
NEAREST = 0
LINEAR = 1
NEAREST_MIPMAP_NEAREST = 2
LINEAR_MIPMAP_NEAREST = 3
NEAREST_MIPMAP_LINEAR = 4
LINEAR_MIPMAP_LINEAR = 5
FILTERS = {
    "nearest": NEAREST, "linear": LINEAR,
    "nearest_mipmap_nearest": NEAREST_MIPMAP_NEAREST, "linear_mipmap_nearest": LINEAR_MIPMAP_NEAREST,
    "nearest_mipmap_linear": NEAREST_MIPMAP_LINEAR, "linear_mipmap_linear": LINEAR_MIPMAP_LINEAR,
    "trilinear": LINEAR_MIPMAP_LINEAR,
}
# Wrap modes.
REPEAT = 0
CLAMP_TO_EDGE = 1
MIRRORED_REPEAT = 2
WRAPS = {"repeat": REPEAT, "clamp_to_edge": CLAMP_TO_EDGE, "mirrored_repeat": MIRRORED_REPEAT}

_ZERO = np.float32(0.0)
_HALF = np.float32(0.5)
_ONE = np.float32(1.0)
_BIG = np.float32(2.0 ** 30)  # texel coordinates are clamped here before the int conversion


# ------------------------------------------------------------------ kernels
@kernel
def wrap_texel(i, size, mode):
    """An integer texel coordinate wrapped into [0, size) (OpenGL 4.6 Table 8.20)."""
    if mode == REPEAT:
        return i % size
    if mode == CLAMP_TO_EDGE:
        return min(max(i, 0), size - 1)
    m = i % (2 * size) - size
    if m < 0:
        m = -(1 + m)
    return size - 1 - m


@kernel
def _texel_floor(x):
    x = min(max(x, -_BIG), _BIG)
    if not (x == x):  # NaN: texel 0, like a zero coordinate
        x = _ZERO
    return np.int64(np.floor(x))


@kernel
def _fetch(tex, lvl, i, j):
    off = tex.levels[lvl, 0]
    w = tex.levels[lvl, 1]
    h = tex.levels[lvl, 2]
    k = off + (h - 1 - j) * w + i    # t index j counts from the bottom row
    return (tex.texels[k, 0], tex.texels[k, 1], tex.texels[k, 2], tex.texels[k, 3])


@kernel
def _lerp4(a, b, t):
    return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]),
            a[2] + t * (b[2] - a[2]), a[3] + t * (b[3] - a[3]))


@kernel
def sample_level(tex, lvl, u, v, linear):
    """Sample level record ``lvl`` at (u, v), nearest or bilinear, with the texture's wraps."""
    return filter_level(tex, lvl, np.float32(u) * np.float32(tex.levels[lvl, 1]),
                        np.float32(v) * np.float32(tex.levels[lvl, 2]), linear)


@kernel(inline="always")
def filter_level(tex, lvl, x, y, linear):
    """Level record ``lvl`` at texel coordinates (x, y) (u times the width), nearest or
    bilinear, wrapped with the texture's modes (OpenGL 4.6 §8.14.2, eqs. 8.9-8.11)."""
    w = tex.levels[lvl, 1]
    h = tex.levels[lvl, 2]
    if not linear:
        i = wrap_texel(_texel_floor(x), w, tex.wrap_s)
        j = wrap_texel(_texel_floor(y), h, tex.wrap_t)
        return _fetch(tex, lvl, i, j)
    x = x - _HALF
    y = y - _HALF
    fx = np.floor(x)
    fy = np.floor(y)
    a = x - fx
    b = y - fy
    i0 = _texel_floor(fx)
    j0 = _texel_floor(fy)
    i1 = wrap_texel(i0 + 1, w, tex.wrap_s)
    j1 = wrap_texel(j0 + 1, h, tex.wrap_t)
    i0 = wrap_texel(i0, w, tex.wrap_s)
    j0 = wrap_texel(j0, h, tex.wrap_t)
    bottom = _lerp4(_fetch(tex, lvl, i0, j0), _fetch(tex, lvl, i1, j0), a)
    top = _lerp4(_fetch(tex, lvl, i0, j1), _fetch(tex, lvl, i1, j1), a)
    return _lerp4(bottom, top, b)


@kernel
def sample_lod(tex, layer, u, v, lod):
    """Sample layer (0, or a cube face) at level of detail ``lod`` with the texture's filters."""
    base = layer * tex.n_levels
    minf = tex.min_filter
    c = _ZERO
    if tex.mag_filter == LINEAR and (minf == NEAREST_MIPMAP_NEAREST or minf == NEAREST_MIPMAP_LINEAR):
        c = _HALF
    lam = np.float32(lod)
    if not (lam > c):  # magnification (or NaN)
        return sample_level(tex, base, u, v, tex.mag_filter == LINEAR)
    if minf == NEAREST or minf == LINEAR:
        return sample_level(tex, base, u, v, minf == LINEAR)
    linear = minf == LINEAR or minf == LINEAR_MIPMAP_NEAREST or minf == LINEAR_MIPMAP_LINEAR
    q = tex.n_levels - 1
    if minf == NEAREST_MIPMAP_NEAREST or minf == LINEAR_MIPMAP_NEAREST:
        d = 0
        if lam > _HALF:
            d = min(np.int64(np.ceil(min(lam, np.float32(q + 1)) + _HALF)) - 1, q)
        return sample_level(tex, base + d, u, v, linear)
    if lam >= np.float32(q):
        return sample_level(tex, base + q, u, v, linear)
    fl = np.floor(lam)
    d1 = np.int64(fl)
    t1 = sample_level(tex, base + d1, u, v, linear)
    t2 = sample_level(tex, base + d1 + 1, u, v, linear)
    return _lerp4(t1, t2, lam - fl)


@kernel
def texture(tex, u, v):
    """GLSL ``texture(sampler2D, vec2(u, v))`` at level of detail 0: an RGBA 4-tuple."""
    return sample_level(tex, 0, u, v, tex.mag_filter == LINEAR)


@kernel
def texture_lod(tex, u, v, lod):
    """GLSL ``textureLod(sampler2D, vec2(u, v), lod)``."""
    return sample_lod(tex, 0, u, v, lod)


@kernel
def lod_from_gradients(tex, dudx, dvdx, dudy, dvdy):
    """``lambda = log2(rho)`` of OpenGL 4.6 §8.14.1 for the base level's size."""
    w = np.float32(tex.levels[0, 1])
    h = np.float32(tex.levels[0, 2])
    ax = np.float32(dudx) * w
    ay = np.float32(dvdx) * h
    bx = np.float32(dudy) * w
    by = np.float32(dvdy) * h
    rho2 = max(ax * ax + ay * ay, bx * bx + by * by)
    return _HALF * np.log2(rho2)


@kernel
def texture_grad(tex, u, v, dudx, dvdx, dudy, dvdy):
    """GLSL ``textureGrad(sampler2D, uv, dFdx(uv), dFdy(uv))``."""
    return sample_lod(tex, 0, u, v, lod_from_gradients(tex, dudx, dvdx, dudy, dvdy))


# ------------------------------------------------- span (vectorisable) form
#
# ``texture(tex, u, v)`` with a linear magnification filter, split in two so
# that a shading loop over many fragments vectorises: the footprint (two
# weights and four texel indices; float arithmetic and selects only, the
# wrap included) inside the SIMD loop, and the four indirect loads in a
# separate scalar loop (LLVM will not vectorise a loop that mixes indirect
# loads with stores it cannot prove apart).  The two together give
# texture()'s result to the bit; tests/test_texture.py checks it.

@kernel(inline="always")
def _wrap_pair(f, size, mode):
    # wrap_texel of the integer-valued float64 f and of f + 1 (|f| <= 2^30:
    # exact).  i mod m as i - m * floor(i / m): the quotient may be one off
    # (fast-math turns the division into a multiplication by 1/m), and the
    # two corrections put it right.  Written out flat: Numba inlines a
    # function marked inline="always" by copying its IR, and nested ones
    # multiply the compile time.
    two = size + size
    r = f - size * np.floor(f / size)
    r = r - size if r >= size else r
    r = r + size if r < 0.0 else r
    m = f - two * np.floor(f / two)
    m = m - two if m >= two else m
    m = m + two if m < 0.0 else m
    r1 = r + 1.0
    r1 = 0.0 if r1 >= size else r1
    m1 = m + 1.0
    m1 = 0.0 if m1 >= two else m1
    m = m - size
    m = -(1.0 + m) if m < 0.0 else m
    m1 = m1 - size
    m1 = -(1.0 + m1) if m1 < 0.0 else m1
    c0 = min(max(f, 0.0), size - 1.0)
    c1 = min(max(f + 1.0, 0.0), size - 1.0)
    if mode == REPEAT:
        return np.int32(r), np.int32(r1)
    if mode == CLAMP_TO_EDGE:
        return np.int32(c0), np.int32(c1)
    return np.int32(size - 1.0 - m), np.int32(size - 1.0 - m1)


@kernel(inline="always")
def bilinear_footprint(u, v, width, height, wrap_s, wrap_t):
    """The texels and weights of a bilinear base-level lookup at (u, v).

    ``(a, b, k00, k10, k01, k11)``: weights along s and t, and int32 row
    indices into the level's texels (``k10`` is one texel right of
    ``k00``, ``k01`` one up), wraps applied.  Branch-free, so it vectorises.
    """
    x = np.float32(u) * np.float32(width) - _HALF
    y = np.float32(v) * np.float32(height) - _HALF
    fx = np.floor(x)
    fy = np.floor(y)
    a = x - fx
    b = y - fy
    fx = min(max(fx, -_BIG), _BIG)
    fy = min(max(fy, -_BIG), _BIG)
    fx = _ZERO if fx != fx else fx
    fy = _ZERO if fy != fy else fy
    i0, i1 = _wrap_pair(np.float64(fx), np.float64(width), wrap_s)
    j0, j1 = _wrap_pair(np.float64(fy), np.float64(height), wrap_t)
    r0 = (np.int32(height) - 1 - j0) * np.int32(width)   # t index j counts from the bottom row
    r1 = (np.int32(height) - 1 - j1) * np.int32(width)
    return a, b, r0 + i0, r0 + i1, r1 + i0, r1 + i1


@kernel(inline="always")
def bilinear_blend(texels, ch, a, b, k00, k10, k01, k11):
    """Channel ``ch`` of the bilinear lookup whose footprint is (a, b, k00, k10, k01, k11)."""
    bottom = texels[k00, ch] + a * (texels[k10, ch] - texels[k00, ch])
    top = texels[k01, ch] + a * (texels[k11, ch] - texels[k01, ch])
    return bottom + b * (top - bottom)


def base_level_linear(texture_2d, name="texture"):
    """``(texels, width, height, wrap_s, wrap_t)`` of a texture for the span form.

    The span form is ``texture()`` when the magnification filter is linear
    (``texture`` samples the base level with it); anything else is refused.
    """
    d = texture_2d.data
    if int(d.mag_filter) != LINEAR:
        raise ValueError(f"{name}: this kernel needs a linear (bilinear) texture filter")
    off, w, h = (int(x) for x in d.levels[0])
    return d.texels[off:off + w * h], w, h, int(d.wrap_s), int(d.wrap_t)


@kernel
def cube_face(x, y, z):
    """Face index (0..5 = +X -X +Y -Y +Z -Z) and face coordinates (s, t) of a direction.

    OpenGL 4.6 Table 8.19.  Ties between equal largest components (edges,
    corners) go to Z before Y before X, as on llvmpipe.
    """
    x = np.float32(x)
    y = np.float32(y)
    z = np.float32(z)
    ax = abs(x)
    ay = abs(y)
    az = abs(z)
    if az >= ax and az >= ay:
        ma = az
        if z >= _ZERO:
            face, sc, tc = 4, x, -y
        else:
            face, sc, tc = 5, -x, -y
    elif ay >= ax:
        ma = ay
        if y >= _ZERO:
            face, sc, tc = 2, x, z
        else:
            face, sc, tc = 3, x, -z
    else:
        ma = ax
        if x >= _ZERO:
            face, sc, tc = 0, -z, -y
        else:
            face, sc, tc = 1, z, -y
    inv = _ONE / ma
    return face, _HALF * (sc * inv + _ONE), _HALF * (tc * inv + _ONE)


@kernel
def texture_cube(cube, direction):
    """GLSL ``texture(samplerCube, dir)`` at level of detail 0 (``dir`` a 3-tuple)."""
    face, s, t = cube_face(direction[0], direction[1], direction[2])
    return sample_level(cube, face * cube.n_levels, s, t, cube.mag_filter == LINEAR)


@kernel
def texture_cube_lod(cube, direction, lod):
    """GLSL ``textureLod(samplerCube, dir, lod)``."""
    face, s, t = cube_face(direction[0], direction[1], direction[2])
    return sample_lod(cube, face, s, t, lod)


@parallel_kernel
def _sample_many(tex, u, v, lod, mode, out):
    for k in prange(u.shape[0]):
        if mode == 0:
            r = texture(tex, u[k], v[k])
        else:
            r = texture_lod(tex, u[k], v[k], lod[k])
        out[k, 0] = r[0]
        out[k, 1] = r[1]
        out[k, 2] = r[2]
        out[k, 3] = r[3]


@parallel_kernel
def _sample_cube_many(cube, dirs, out):
    for k in prange(dirs.shape[0]):
        r = texture_cube(cube, (dirs[k, 0], dirs[k, 1], dirs[k, 2]))
        out[k, 0] = r[0]
        out[k, 1] = r[1]
        out[k, 2] = r[2]
        out[k, 3] = r[3]


# --------------------------------------------------------------- host side
def _as_image(image, name="image"):
    a = np.asarray(image)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or not (1 <= a.shape[2] <= 4) or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"{name} must be (H, W) or (H, W, C) with C in 1..4, got shape {np.shape(image)}")
    if not np.issubdtype(a.dtype, np.floating):
        raise ValueError(f"{name} must be a float array (as GL float textures hold), got {a.dtype}")
    return a.astype(np.float32, copy=False)


def _rgba(img):
    """(H, W, C) -> (H, W, 4) float32 padded like GL: g, b = 0, a = 1."""
    h, w, c = img.shape
    out = np.zeros((h, w, 4), np.float32)
    out[..., 3] = 1.0
    out[..., :c] = img
    return out


def _downsample(img):
    """The next mip level of an (H, W, 4) image: bilinear at the new texel centres, clamped."""
    h, w = img.shape[:2]
    h2, w2 = max(1, h >> 1), max(1, w >> 1)
    img = img.astype(np.float32)

    def weights(n, n2):
        x = (np.arange(n2, dtype=np.float32) + np.float32(0.5)) * np.float32(n / n2) - np.float32(0.5)
        x0 = np.floor(x)
        a = (x - x0).astype(np.float32)
        i0 = np.clip(x0.astype(np.int64), 0, n - 1)
        i1 = np.clip(x0.astype(np.int64) + 1, 0, n - 1)
        return i0, i1, a

    c0, c1, a = weights(w, w2)
    r0, r1, b = weights(h, h2)
    a = a[None, :, None]
    b = b[:, None, None]
    rows0 = img[r0]
    rows1 = img[r1]
    top = rows0[:, c0] + a * (rows0[:, c1] - rows0[:, c0])
    bot = rows1[:, c0] + a * (rows1[:, c1] - rows1[:, c0])
    return (top + b * (bot - top)).astype(np.float32)


def _mip_chain(rgba, mipmaps, name):
    """List of (H_l, W_l, 4) levels, the base first."""
    levels = [rgba]
    h, w = rgba.shape[:2]
    if mipmaps is True:
        while h > 1 or w > 1:
            levels.append(_downsample(levels[-1]))
            h, w = levels[-1].shape[:2]
    elif mipmaps:
        for k, im in enumerate(mipmaps, start=1):
            im = _as_image(im, f"{name} mip level {k}")
            want = (max(1, rgba.shape[0] >> k), max(1, rgba.shape[1] >> k))
            if im.shape[:2] != want:
                raise ValueError(f"{name} mip level {k} must be {want[0]} x {want[1]}, got {im.shape[:2]}")
            levels.append(_rgba(im))
    return levels


def _filters(filter, has_mips):
    f = str(filter).lower()
    if f not in FILTERS:
        raise ValueError(f"filter must be one of {sorted(FILTERS)}, got {filter!r}")
    minf = FILTERS[f]
    if has_mips and minf == LINEAR:
        minf = LINEAR_MIPMAP_LINEAR
    elif has_mips and minf == NEAREST:
        minf = NEAREST_MIPMAP_NEAREST
    if minf >= NEAREST_MIPMAP_NEAREST and not has_mips:
        raise ValueError(f"filter {filter!r} samples mipmaps: pass mipmaps=True or a list of levels")
    magf = NEAREST if minf in (NEAREST, NEAREST_MIPMAP_NEAREST, NEAREST_MIPMAP_LINEAR) else LINEAR
    return minf, magf


def _wraps(wrap):
    try:
        pair = (wrap, wrap) if isinstance(wrap, str) else tuple(wrap)
    except TypeError:
        pair = ()
    if len(pair) != 2 or any(str(m).lower() not in WRAPS for m in pair):
        raise ValueError(f"wrap must be one of {sorted(WRAPS)} or a pair of them, got {wrap!r}")
    return WRAPS[str(pair[0]).lower()], WRAPS[str(pair[1]).lower()]


def _pack(level_lists):
    """Concatenate levels (list over layers of lists over levels) into texels + level table."""
    table = []
    chunks = []
    offset = 0
    for levels in level_lists:
        for im in levels:
            h, w = im.shape[:2]
            table.append((offset, w, h))
            chunks.append(im.reshape(h * w, 4))
            offset += h * w
    texels = np.ascontiguousarray(np.concatenate(chunks, axis=0), dtype=np.float32)
    return texels, np.asarray(table, dtype=np.int64).reshape(-1, 3)


class Texture2D:
    """A 2D float texture with its sampler state (see the module docstring).

    ``Texture2D(image, filter="linear", wrap="repeat", mipmaps=False)``;
    pass :attr:`data` to kernels.
    """

    def __init__(self, image, filter="linear", wrap="repeat", mipmaps=False, *, _share=False):
        img = _as_image(image)
        self.height, self.width, self.channels = img.shape
        if not (mipmaps is True or mipmaps is False or mipmaps is None
                or isinstance(mipmaps, (list, tuple))):
            raise ValueError(f"mipmaps must be True, False or a list of level images, got {mipmaps!r}")
        has_mips = bool(mipmaps is True or (mipmaps is not False and mipmaps is not None and len(mipmaps)))
        self.min_filter, self.mag_filter = _filters(filter, has_mips)
        self.wrap_s, self.wrap_t = _wraps(wrap)
        if _share and img.shape[2] == 4 and img.flags.c_contiguous and img is image:
            # Render-to-texture: the texels are the attachment itself.
            texels = img.reshape(self.height * self.width, 4)
            table = np.array([[0, self.width, self.height]], np.int64)
            n_levels = 1
        else:
            levels = _mip_chain(_rgba(img), mipmaps if has_mips else False, "image")
            texels, table = _pack([levels])
            n_levels = len(levels)
        self.n_levels = n_levels
        self._texels = texels
        self._table = table
        self.data = TexData(texels, table, np.int64(n_levels), np.int64(self.min_filter),
                            np.int64(self.mag_filter), np.int64(self.wrap_s), np.int64(self.wrap_t),
                            np.int64(self.channels))

    def level(self, lvl: int) -> np.ndarray:
        """Mip level ``lvl`` as an (H_l, W_l, 4) float32 view, row 0 at the top."""
        off, w, h = (int(v) for v in self._table[lvl])
        return self._texels[off:off + w * h].reshape(h, w, 4)

    def sample(self, u, v, lod=None) -> np.ndarray:
        """Sample at arrays of (u, v) (and optional lod): (..., 4) float32; for tests and tools."""
        u = np.asarray(u, np.float32)
        v = np.asarray(v, np.float32)
        shape = np.broadcast(u, v).shape
        uu = np.ascontiguousarray(np.broadcast_to(u, shape).ravel())
        vv = np.ascontiguousarray(np.broadcast_to(v, shape).ravel())
        out = np.empty((uu.shape[0], 4), np.float32)
        if lod is None:
            ll = np.zeros(0, np.float32)
            mode = 0
        else:
            ll = np.ascontiguousarray(np.broadcast_to(np.asarray(lod, np.float32), shape).ravel())
            mode = 1
        _sample_many(self.data, uu, vv, ll, mode, out)
        return out.reshape(shape + (4,))

    def __repr__(self):
        return (f"Texture2D({self.width}x{self.height}x{self.channels}, levels={self.n_levels}, "
                f"min_filter={self.min_filter}, mag_filter={self.mag_filter}, "
                f"wrap=({self.wrap_s}, {self.wrap_t}))")


class TextureCube:
    """A cube map: six square (S, S, C) float faces in GL order +X, -X, +Y, -Y, +Z, -Z.

    Face images follow GL's cube-map convention (OpenGL 4.6 Table 8.19), not
    the 2D one: row 0 of a face is ``t = 0``, which for the four side faces
    is the top of the face as seen from the centre of the cube (the way
    skybox images are usually drawn), and no flip is applied.  Sampling
    clamps to the edge of each face (GL without seamless cube maps).
    """

    def __init__(self, faces, filter="linear", mipmaps=False):
        if isinstance(faces, np.ndarray) and faces.ndim in (3, 4):
            faces = list(faces)
        if faces is None or isinstance(faces, (str, bytes)) or not hasattr(faces, "__iter__"):
            raise ValueError(f"a cube map needs a list of 6 face images, got {type(faces).__name__}")
        faces = [_as_image(f, f"face {k}") for k, f in enumerate(faces)]
        if len(faces) != 6:
            raise ValueError(f"a cube map needs 6 faces, got {len(faces)}")
        s = faces[0].shape[0]
        for k, f in enumerate(faces):
            if f.shape[:2] != (s, s) or f.shape[2] != faces[0].shape[2]:
                raise ValueError(f"cube faces must all be square {s} x {s} with the same channels; "
                                 f"face {k} is {f.shape}")
        self.size = s
        self.channels = faces[0].shape[2]
        self.min_filter, self.mag_filter = _filters(filter, bool(mipmaps))
        # Stored flipped so that the 2D fetch (t index from the bottom row)
        # reads face row j at t index j, as GL's cube convention wants.
        chains = [_mip_chain(_rgba(f[::-1]), bool(mipmaps), f"face {k}") for k, f in enumerate(faces)]
        texels, table = _pack(chains)
        self.n_levels = len(chains[0])
        self.data = TexData(texels, table, np.int64(self.n_levels), np.int64(self.min_filter),
                            np.int64(self.mag_filter), np.int64(CLAMP_TO_EDGE), np.int64(CLAMP_TO_EDGE),
                            np.int64(self.channels))

    def sample(self, directions) -> np.ndarray:
        """Sample at (..., 3) directions at level 0: (..., 4) float32."""
        d = np.asarray(directions, np.float32)
        if d.ndim < 1 or d.shape[-1] != 3:
            raise ValueError(f"directions must be (..., 3), got shape {d.shape}")
        flat = np.ascontiguousarray(d.reshape(-1, 3))
        out = np.empty((flat.shape[0], 4), np.float32)
        _sample_cube_many(self.data, flat, out)
        return out.reshape(d.shape[:-1] + (4,))

    def __repr__(self):
        return f"TextureCube({self.size}x{self.size}x{self.channels}, levels={self.n_levels})"
