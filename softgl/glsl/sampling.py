"""GLSL texture lookup functions (GLSL 4.60 §8.9, GLSL ES 3.00 §8.8) for ``sampler2D`` and ``samplerCube``.

``tex`` is the :class:`softgl.texture.TexData` that
:attr:`softgl.texture.Texture2D.data` and :attr:`softgl.texture.TextureCube.data`
hand to kernels; the sampler state (filters, wraps, mip levels) is the
texture's, as in GL.  Arguments follow GLSL's order; vectors are tuples of
``np.float32`` (``P``, ``dPdx``, ``dPdy``) or ``np.int32`` (``offset``, the
``ivec2`` of ``texelFetch``).  Every lookup returns an RGBA 4-tuple padded
as GL pads (missing green and blue 0, missing alpha 1).  ``textureProj``
takes a 3- or 4-tuple ``P``: its coordinates are divided by the last
component (``P.z`` of a ``vec4`` is ignored, as for ``sampler2D`` in GLSL).

Level of detail (OpenGL 4.6 §8.14.1), as llvmpipe (Mesa 22.3) computes it,
measured (``docs/conventions.md``, "Quads and derivatives"):

* ``rho^2 = max((du/dx W)^2 + (dv/dx H)^2, (du/dy W)^2 + (dv/dy H)^2)``
  for the base level's size, and ``lambda = log2(rho^2) / 2`` with log2
  taken piecewise linearly: ``x = m 2^e`` (``1 <= m < 2``) gives
  ``(e - 1) + m``, exact at powers of two and at most 0.086 below the true
  log2 in between (so lambda is at most 0.043 low).  The specification
  leaves the precision of lambda open; this is the approximation that
  llvmpipe (and texture hardware) makes.  ``rho^2`` below ``FLT_MIN``
  counts as ``2^-127`` (``lambda = -63.5``), an infinite one as ``2^128``.
* ``lambda <= 0`` magnifies (the magnification filter on the base level);
  otherwise the minification filter: nearest-mipmap picks level
  ``ceil(lambda + 0.5) - 1`` (GL's rule, ties going down; llvmpipe rounds
  them to even), linear-mipmap blends ``floor(lambda)`` and the next level
  by ``fract(lambda)``, levels past the last clamped to it.
* ``textureLod``: lambda is the ``lod`` argument; ``textureGrad``: from the
  given derivatives, per lane; implicit ``texture``: from the quad's
  derivatives (the ``*_quad`` kernels below) plus the lane's ``bias``.

Implicit level of detail needs a fragment's neighbours, so it has two
kernel forms:

* the plain names (``texture(tex, P[, bias])``, ``textureOffset``,
  ``textureProj``, ``textureProjOffset``, ``textureCube``) evaluate one
  invocation alone, which is GLSL's rule outside fragment shaders (GLSL
  4.60 §8.9.2: "the base texture is used"): the derivatives are zero, so
  lambda is -inf whatever the bias, and the base level is read with the
  magnification filter (as :func:`softgl.texture.texture` does);
* the ``*_quad`` forms take a 2x2 quad's four lanes ``(P00, P10, P01,
  P11)`` (``PXY``: X pixels right of, Y pixels above the bottom-left
  lane, window y up; see :mod:`softgl.glsl.derivatives`) and return the
  four lanes' RGBA tuples in that order.  For ``sampler2D`` lambda is one
  per quad, from the bottom-left lane's differences ``P10 - P00`` and
  ``P01 - P00`` (coarse derivatives, as llvmpipe computes it), plus each
  lane's own bias; for ``samplerCube`` each lane has its own lambda from
  its own face and its fine derivatives (its row's and its column's
  differences), as llvmpipe computes cube maps.

``texelFetch`` and ``texelFetchOffset`` read texel ``P`` of level ``lod``
with no filtering and no wrapping; coordinates or levels out of range are
undefined in GL, and softgl returns ``(0, 0, 0, 0)`` there, as llvmpipe
does.  ``textureSize`` gives ``(max(1, W >> lod), max(1, H >> lod))`` for
the texture's levels and ``(0, 0)`` for a ``lod`` outside them (undefined
in GL; llvmpipe's value too).
"""

import math

import numpy as np

from .._jit import kernel
from ..texture import (
    LINEAR, LINEAR_MIPMAP_LINEAR, LINEAR_MIPMAP_NEAREST, NEAREST, NEAREST_MIPMAP_LINEAR,
    NEAREST_MIPMAP_NEAREST, _fetch, _lerp4, filter_level,
)

__all__ = [
    "texture", "textureOffset", "textureProj", "textureProjOffset",
    "texture_quad", "textureOffset_quad", "textureProj_quad", "textureProjOffset_quad",
    "textureLod", "textureLodOffset", "textureProjLod", "textureProjLodOffset",
    "textureGrad", "textureGradOffset", "textureProjGrad", "textureProjGradOffset",
    "texelFetch", "texelFetchOffset", "textureSize",
    "textureCube", "textureCube_quad", "textureLodCube", "textureGradCube", "textureSizeCube",
    "lod_2d", "lod_cube", "lod_log2", "cube_coords", "sample_lod",
]

F32 = np.float32
_ZERO = np.float32(0.0)
_HALF = np.float32(0.5)
_ONE = np.float32(1.0)
_FLT_MIN = np.float32(np.finfo(np.float32).tiny)
_INF = np.float32(np.inf)
_NO_LOD = np.float32(-np.inf)        # lambda of a lone invocation: derivatives zero
_NO_OFFSET = np.int32(0)
_TRANSPARENT = (np.float32(0.0), np.float32(0.0), np.float32(0.0), np.float32(0.0))


# ------------------------------------------------------------- level of detail

@kernel
def lod_log2(rho2):
    """``log2(rho2) / 2``, log2 taken piecewise linearly: the level of detail of a ``rho^2``.

    ``rho2 = m 2^e`` with ``1 <= m < 2`` gives ``((e - 1) + m) / 2``: exact
    at powers of two, at most 0.043 below ``log2(rho)`` in between (the
    approximation llvmpipe's level-of-detail computation makes).  Below
    ``FLT_MIN`` (zero included) it is ``-63.5``; ``inf`` gives 64.
    """
    x = np.float32(rho2)
    if not (x >= _FLT_MIN):
        return np.float32(-63.5)
    if x == _INF:
        return np.float32(64.0)
    m, e = math.frexp(np.float64(x))       # x = m 2^e, 0.5 <= m < 1: exact
    return _HALF * (np.float32(e - 2) + np.float32(m + m))


@kernel
def lod_2d(tex, dudx, dvdx, dudy, dvdy):
    """The level of detail lambda of a 2D lookup with derivatives ``dP/dx = (dudx, dvdx)``, ``dP/dy``.

    OpenGL 4.6 §8.14.1 with the base level's size ``W, H``:
    ``rho^2 = max((dudx W)^2 + (dvdx H)^2, (dudy W)^2 + (dvdy H)^2)``,
    ``lambda = lod_log2(rho^2)`` (see :func:`lod_log2`).
    """
    w = np.float32(tex.levels[0, 1])
    h = np.float32(tex.levels[0, 2])
    ax = np.float32(dudx) * w
    ay = np.float32(dvdx) * h
    bx = np.float32(dudy) * w
    by = np.float32(dvdy) * h
    return lod_log2(max(ax * ax + ay * ay, bx * bx + by * by))


@kernel
def _cube_major(x, y, z):
    # face (0..5 = +X -X +Y -Y +Z -Z), sc, tc, ma of OpenGL 4.6 Table 8.19;
    # ties between equal largest magnitudes go to z, then y (llvmpipe's rule)
    ax = abs(x)
    ay = abs(y)
    az = abs(z)
    if az >= ax and az >= ay:
        if z >= _ZERO:
            return 4, x, -y, z
        return 5, -x, -y, z
    if ay >= ax:
        if y >= _ZERO:
            return 2, x, z, y
        return 3, x, -z, y
    if x >= _ZERO:
        return 0, -z, -y, x
    return 1, z, -y, x


@kernel
def _cube_minor(face, x, y, z):
    # (sc, tc, ma) of face for a vector (x, y, z): the same linear map, for derivatives
    if face == 4:
        return x, -y, z
    if face == 5:
        return -x, -y, z
    if face == 2:
        return x, z, y
    if face == 3:
        return x, -z, y
    if face == 0:
        return -z, -y, x
    return z, -y, x


@kernel
def cube_coords(P):
    """Face (0..5 = +X, -X, +Y, -Y, +Z, -Z) and face coordinates (s, t) of a direction ``P``.

    OpenGL 4.6 §8.13 and Table 8.19: ``s = (sc / |ma| + 1) / 2``, computed
    in float32 as ``sc * (0.5 / |ma|) + 0.5`` (llvmpipe's order), ties of
    the largest magnitude going to z, then y.
    """
    x = np.float32(P[0])
    y = np.float32(P[1])
    z = np.float32(P[2])
    face, sc, tc, ma = _cube_major(x, y, z)
    half = _HALF / abs(ma)
    return face, sc * half + _HALF, tc * half + _HALF


@kernel
def lod_cube(cube, P, dPdx, dPdy):
    """The level of detail of a cube lookup of direction ``P`` with derivatives ``dPdx``, ``dPdy``.

    The derivatives of the face coordinates by the quotient rule (OpenGL 4.6
    §8.13, on P's own face): ``ds = (dsc - sc d|ma| / |ma|) / (2 |ma|)``,
    likewise ``dt``; then ``rho^2`` and :func:`lod_log2` as in 2D with the
    face size.
    """
    x = np.float32(P[0])
    y = np.float32(P[1])
    z = np.float32(P[2])
    face, sc, tc, ma = _cube_major(x, y, z)
    am = abs(ma)
    sgn = _ONE if ma >= _ZERO else -_ONE
    inv = _ONE / am
    size = np.float32(cube.levels[0, 1])
    dsc, dtc, dma = _cube_minor(face, np.float32(dPdx[0]), np.float32(dPdx[1]), np.float32(dPdx[2]))
    k = sgn * dma * inv
    sx = _HALF * (dsc - sc * k) * inv * size
    tx = _HALF * (dtc - tc * k) * inv * size
    dsc, dtc, dma = _cube_minor(face, np.float32(dPdy[0]), np.float32(dPdy[1]), np.float32(dPdy[2]))
    k = sgn * dma * inv
    sy = _HALF * (dsc - sc * k) * inv * size
    ty = _HALF * (dtc - tc * k) * inv * size
    return lod_log2(max(sx * sx + tx * tx, sy * sy + ty * ty))


# --------------------------------------------------------------- filtering

@kernel
def _sample_level(tex, lvl, u, v, linear, du, dv):
    # level record lvl at (u, v) + texel offset (du, dv), nearest or bilinear
    return filter_level(tex, lvl, np.float32(u) * np.float32(tex.levels[lvl, 1]) + np.float32(du),
                        np.float32(v) * np.float32(tex.levels[lvl, 2]) + np.float32(dv), linear)


@kernel
def sample_lod(tex, layer, u, v, lam, du, dv):
    """Sample layer ``layer`` (0, or a cube face) at (u, v) with level of detail ``lam``.

    ``(du, dv)`` is a texel offset (``textureOffset``), the same at every
    level.  The texture's filters choose as OpenGL 4.6 §8.14.2-8.14.3 say
    (the module docstring has the rules); NaN magnifies.
    """
    base = layer * tex.n_levels
    minf = tex.min_filter
    c = _ZERO
    if tex.mag_filter == LINEAR and (minf == NEAREST_MIPMAP_NEAREST or minf == NEAREST_MIPMAP_LINEAR):
        c = _HALF
    lam = np.float32(lam)
    if not (lam > c):
        return _sample_level(tex, base, u, v, tex.mag_filter == LINEAR, du, dv)
    if minf == NEAREST or minf == LINEAR:
        return _sample_level(tex, base, u, v, minf == LINEAR, du, dv)
    linear = minf == LINEAR_MIPMAP_NEAREST or minf == LINEAR_MIPMAP_LINEAR
    q = tex.n_levels - 1
    if minf == NEAREST_MIPMAP_NEAREST or minf == LINEAR_MIPMAP_NEAREST:
        d = 0
        if lam > _HALF:
            d = min(np.int64(np.ceil(min(lam, np.float32(q + 1)) + _HALF)) - 1, q)
        return _sample_level(tex, base + d, u, v, linear, du, dv)
    if lam >= np.float32(q):
        return _sample_level(tex, base + q, u, v, linear, du, dv)
    fl = np.floor(lam)
    d1 = np.int64(fl)
    t1 = _sample_level(tex, base + d1, u, v, linear, du, dv)
    t2 = _sample_level(tex, base + d1 + 1, u, v, linear, du, dv)
    return _lerp4(t1, t2, lam - fl)


@kernel
def _proj(P):
    # P.xy / P[last] (vec3: P.z, vec4: P.w; the vec4's z is not used)
    q = np.float32(P[len(P) - 1])
    return np.float32(P[0]) / q, np.float32(P[1]) / q


@kernel
def _bias(bias, k):
    if bias is None:
        return _ZERO
    return np.float32(bias[k])


# --------------------------------------------- sampler2D: one invocation alone

@kernel
def texture(tex, P, bias=None):
    """GLSL ``texture(sampler2D sampler, vec2 P [, float bias])`` (GLSL 4.60 §8.9.2) of one invocation.

    Alone (no quad), the derivatives are zero: the base level with the
    magnification filter, whatever ``bias`` (GLSL's rule outside fragment
    shaders).  Fragment shading uses :func:`texture_quad`.
    """
    return sample_lod(tex, 0, P[0], P[1], _NO_LOD, _NO_OFFSET, _NO_OFFSET)


@kernel
def textureOffset(tex, P, offset, bias=None):
    """GLSL ``textureOffset(sampler2D sampler, vec2 P, ivec2 offset [, float bias])`` (§8.9.2), alone.

    ``offset`` (texels) is added to the texel coordinates ``P * size``
    before wrapping.  As :func:`texture`: the base level, magnified;
    fragment shading uses :func:`textureOffset_quad`.
    """
    return sample_lod(tex, 0, P[0], P[1], _NO_LOD, np.int32(offset[0]), np.int32(offset[1]))


@kernel
def textureProj(tex, P, bias=None):
    """GLSL ``textureProj(sampler2D sampler, vec3|vec4 P [, float bias])`` (§8.9.2), alone.

    ``texture(sampler, P.xy / P.z)`` for a 3-tuple, ``P.xy / P.w`` for a
    4-tuple; as :func:`texture` otherwise (fragment shading:
    :func:`textureProj_quad`).
    """
    u, v = _proj(P)
    return sample_lod(tex, 0, u, v, _NO_LOD, _NO_OFFSET, _NO_OFFSET)


@kernel
def textureProjOffset(tex, P, offset, bias=None):
    """GLSL ``textureProjOffset(sampler2D sampler, vec3|vec4 P, ivec2 offset [, float bias])`` (§8.9.2), alone.

    :func:`textureProj` with a texel offset (fragment shading:
    :func:`textureProjOffset_quad`).
    """
    u, v = _proj(P)
    return sample_lod(tex, 0, u, v, _NO_LOD, np.int32(offset[0]), np.int32(offset[1]))


# -------------------------------------------------- sampler2D: a 2x2 quad

@kernel
def _quad_2d(tex, u00, v00, u10, v10, u01, v01, u11, v11, du, dv, bias):
    lam = lod_2d(tex, u10 - u00, v10 - v00, u01 - u00, v01 - v00)
    return (sample_lod(tex, 0, u00, v00, lam + _bias(bias, 0), du, dv),
            sample_lod(tex, 0, u10, v10, lam + _bias(bias, 1), du, dv),
            sample_lod(tex, 0, u01, v01, lam + _bias(bias, 2), du, dv),
            sample_lod(tex, 0, u11, v11, lam + _bias(bias, 3), du, dv))


@kernel
def texture_quad(tex, P00, P10, P01, P11, bias=None):
    """GLSL ``texture(sampler2D sampler, vec2 P [, float bias])`` (GLSL 4.60 §8.9.2) on a 2x2 quad.

    ``P00, P10, P01, P11``: P in the quad's lanes (bottom-left,
    bottom-right, top-left, top-right, window y up); ``bias``: None or the
    four lanes' biases as a 4-tuple.  Lambda is the quad's, from ``P10 -
    P00`` and ``P01 - P00`` (:func:`lod_2d`), plus each lane's bias.
    Returns the four lanes' RGBA tuples in the same order.
    """
    return _quad_2d(tex, np.float32(P00[0]), np.float32(P00[1]), np.float32(P10[0]),
                    np.float32(P10[1]), np.float32(P01[0]), np.float32(P01[1]),
                    np.float32(P11[0]), np.float32(P11[1]), _NO_OFFSET, _NO_OFFSET, bias)


@kernel
def textureOffset_quad(tex, P00, P10, P01, P11, offset, bias=None):
    """GLSL ``textureOffset(sampler2D sampler, vec2 P, ivec2 offset [, float bias])`` (§8.9.2) on a quad.

    As :func:`texture_quad`, the texel ``offset`` (one constant for the
    quad, as GLSL requires) added at every level; the offset does not
    change lambda.
    """
    return _quad_2d(tex, np.float32(P00[0]), np.float32(P00[1]), np.float32(P10[0]),
                    np.float32(P10[1]), np.float32(P01[0]), np.float32(P01[1]),
                    np.float32(P11[0]), np.float32(P11[1]), np.int32(offset[0]),
                    np.int32(offset[1]), bias)


@kernel
def textureProj_quad(tex, P00, P10, P01, P11, bias=None):
    """GLSL ``textureProj(sampler2D sampler, vec3|vec4 P [, float bias])`` (§8.9.2) on a quad.

    Each lane's P is projected (``P.xy / P.z``, or ``/ P.w``) first; lambda
    comes from the projected coordinates, as in :func:`texture_quad`.
    """
    u00, v00 = _proj(P00)
    u10, v10 = _proj(P10)
    u01, v01 = _proj(P01)
    u11, v11 = _proj(P11)
    return _quad_2d(tex, u00, v00, u10, v10, u01, v01, u11, v11, _NO_OFFSET, _NO_OFFSET, bias)


@kernel
def textureProjOffset_quad(tex, P00, P10, P01, P11, offset, bias=None):
    """GLSL ``textureProjOffset(sampler2D sampler, vec3|vec4 P, ivec2 offset [, float bias])`` (§8.9.2) on a quad."""
    u00, v00 = _proj(P00)
    u10, v10 = _proj(P10)
    u01, v01 = _proj(P01)
    u11, v11 = _proj(P11)
    return _quad_2d(tex, u00, v00, u10, v10, u01, v01, u11, v11, np.int32(offset[0]),
                    np.int32(offset[1]), bias)


# ------------------------------------------- sampler2D: explicit level of detail

@kernel
def textureLod(tex, P, lod):
    """GLSL ``textureLod(sampler2D sampler, vec2 P, float lod)`` (GLSL 4.60 §8.9.2): lambda = ``lod``."""
    return sample_lod(tex, 0, P[0], P[1], np.float32(lod), _NO_OFFSET, _NO_OFFSET)


@kernel
def textureLodOffset(tex, P, lod, offset):
    """GLSL ``textureLodOffset(sampler2D sampler, vec2 P, float lod, ivec2 offset)`` (§8.9.2)."""
    return sample_lod(tex, 0, P[0], P[1], np.float32(lod), np.int32(offset[0]), np.int32(offset[1]))


@kernel
def textureProjLod(tex, P, lod):
    """GLSL ``textureProjLod(sampler2D sampler, vec3|vec4 P, float lod)`` (§8.9.2)."""
    u, v = _proj(P)
    return sample_lod(tex, 0, u, v, np.float32(lod), _NO_OFFSET, _NO_OFFSET)


@kernel
def textureProjLodOffset(tex, P, lod, offset):
    """GLSL ``textureProjLodOffset(sampler2D sampler, vec3|vec4 P, float lod, ivec2 offset)`` (§8.9.2)."""
    u, v = _proj(P)
    return sample_lod(tex, 0, u, v, np.float32(lod), np.int32(offset[0]), np.int32(offset[1]))


@kernel
def textureGrad(tex, P, dPdx, dPdy):
    """GLSL ``textureGrad(sampler2D sampler, vec2 P, vec2 dPdx, vec2 dPdy)`` (GLSL 4.60 §8.9.2).

    Lambda from the given derivatives (:func:`lod_2d`), per invocation.
    """
    lam = lod_2d(tex, dPdx[0], dPdx[1], dPdy[0], dPdy[1])
    return sample_lod(tex, 0, P[0], P[1], lam, _NO_OFFSET, _NO_OFFSET)


@kernel
def textureGradOffset(tex, P, dPdx, dPdy, offset):
    """GLSL ``textureGradOffset(sampler2D sampler, vec2 P, vec2 dPdx, vec2 dPdy, ivec2 offset)`` (§8.9.2)."""
    lam = lod_2d(tex, dPdx[0], dPdx[1], dPdy[0], dPdy[1])
    return sample_lod(tex, 0, P[0], P[1], lam, np.int32(offset[0]), np.int32(offset[1]))


@kernel
def textureProjGrad(tex, P, dPdx, dPdy):
    """GLSL ``textureProjGrad(sampler2D sampler, vec3|vec4 P, vec2 dPdx, vec2 dPdy)`` (§8.9.2).

    The derivatives are those of the projected coordinates, used as given
    (the spec: "assumed to be already projected").
    """
    u, v = _proj(P)
    lam = lod_2d(tex, dPdx[0], dPdx[1], dPdy[0], dPdy[1])
    return sample_lod(tex, 0, u, v, lam, _NO_OFFSET, _NO_OFFSET)


@kernel
def textureProjGradOffset(tex, P, dPdx, dPdy, offset):
    """GLSL ``textureProjGradOffset(sampler2D sampler, vec3|vec4 P, vec2 dPdx, vec2 dPdy, ivec2 offset)`` (§8.9.2)."""
    u, v = _proj(P)
    lam = lod_2d(tex, dPdx[0], dPdx[1], dPdy[0], dPdy[1])
    return sample_lod(tex, 0, u, v, lam, np.int32(offset[0]), np.int32(offset[1]))


# --------------------------------------------------------- texel fetches, sizes

@kernel
def texelFetch(tex, P, lod):
    """GLSL ``texelFetch(sampler2D sampler, ivec2 P, int lod)`` (GLSL 4.60 §8.9.2).

    Texel ``(P.x, P.y)`` of level ``lod`` (``P.y = 0`` is the image's
    bottom row, GL's first), unfiltered and unwrapped.  Out of range
    (undefined in GL): ``(0, 0, 0, 0)``, as on llvmpipe.
    """
    lvl = np.int64(lod)
    i = np.int64(P[0])
    j = np.int64(P[1])
    if lvl < 0 or lvl >= tex.n_levels:
        return _TRANSPARENT
    if i < 0 or j < 0 or i >= tex.levels[lvl, 1] or j >= tex.levels[lvl, 2]:
        return _TRANSPARENT
    return _fetch(tex, lvl, i, j)


@kernel
def texelFetchOffset(tex, P, lod, offset):
    """GLSL ``texelFetchOffset(sampler2D sampler, ivec2 P, int lod, ivec2 offset)`` (§8.9.2).

    :func:`texelFetch` of ``P + offset``.
    """
    return texelFetch(tex, (np.int64(P[0]) + np.int64(offset[0]),
                            np.int64(P[1]) + np.int64(offset[1])), lod)


@kernel
def textureSize(tex, lod):
    """GLSL ``textureSize(sampler2D sampler, int lod)`` (GLSL 4.60 §8.9.1): ``ivec2`` as int32.

    ``(max(1, W >> lod), max(1, H >> lod))`` for the texture's levels,
    ``(0, 0)`` for a ``lod`` outside them (undefined in GL; llvmpipe's value).
    """
    lvl = np.int64(lod)
    if lvl < 0 or lvl >= tex.n_levels:
        return np.int32(0), np.int32(0)
    return np.int32(tex.levels[lvl, 1]), np.int32(tex.levels[lvl, 2])


# ---------------------------------------------------------------- samplerCube

@kernel
def textureCube(cube, P, bias=None):
    """GLSL ``texture(samplerCube sampler, vec3 P [, float bias])`` (GLSL 4.60 §8.9.2) of one invocation.

    Alone, the derivatives are zero: the base level of P's face with the
    magnification filter, whatever ``bias``.  Fragment shading uses
    :func:`textureCube_quad`.  Faces do not share texels at their edges
    (no seamless filtering), as :class:`softgl.texture.TextureCube` says.
    """
    face, s, t = cube_coords(P)
    return sample_lod(cube, face, s, t, _NO_LOD, _NO_OFFSET, _NO_OFFSET)


@kernel
def _cube_lane(cube, P, dx, dy, b):
    lam = lod_cube(cube, P, dx, dy) + b
    face, s, t = cube_coords(P)
    return sample_lod(cube, face, s, t, lam, _NO_OFFSET, _NO_OFFSET)


@kernel
def _sub3(a, b):
    return (np.float32(a[0]) - np.float32(b[0]), np.float32(a[1]) - np.float32(b[1]),
            np.float32(a[2]) - np.float32(b[2]))


@kernel
def textureCube_quad(cube, P00, P10, P01, P11, bias=None):
    """GLSL ``texture(samplerCube sampler, vec3 P [, float bias])`` (§8.9.2) on a 2x2 quad.

    Lanes as in :func:`texture_quad`.  Each lane's lambda is its own
    (:func:`lod_cube` on its own face), from its fine derivatives: its
    row's difference for ``dPdx``, its column's for ``dPdy``; plus its bias.
    """
    bottom = _sub3(P10, P00)
    top = _sub3(P11, P01)
    left = _sub3(P01, P00)
    right = _sub3(P11, P10)
    return (_cube_lane(cube, P00, bottom, left, _bias(bias, 0)),
            _cube_lane(cube, P10, bottom, right, _bias(bias, 1)),
            _cube_lane(cube, P01, top, left, _bias(bias, 2)),
            _cube_lane(cube, P11, top, right, _bias(bias, 3)))


@kernel
def textureLodCube(cube, P, lod):
    """GLSL ``textureLod(samplerCube sampler, vec3 P, float lod)`` (GLSL 4.60 §8.9.2)."""
    face, s, t = cube_coords(P)
    return sample_lod(cube, face, s, t, np.float32(lod), _NO_OFFSET, _NO_OFFSET)


@kernel
def textureGradCube(cube, P, dPdx, dPdy):
    """GLSL ``textureGrad(samplerCube sampler, vec3 P, vec3 dPdx, vec3 dPdy)`` (GLSL 4.60 §8.9.2).

    Lambda from the derivatives of the face coordinates (:func:`lod_cube`).
    """
    return _cube_lane(cube, P, dPdx, dPdy, _ZERO)


@kernel
def textureSizeCube(cube, lod):
    """GLSL ``textureSize(samplerCube sampler, int lod)`` (GLSL 4.60 §8.9.1): the face size of level ``lod``.

    ``(0, 0)`` for a ``lod`` outside the levels (undefined in GL).
    """
    lvl = np.int64(lod)
    if lvl < 0 or lvl >= cube.n_levels:
        return np.int32(0), np.int32(0)
    return np.int32(cube.levels[lvl, 1]), np.int32(cube.levels[lvl, 2])
