"""Small kernels the generated code calls besides :mod:`softgl.glsl`.

Comparisons whose NaN rules Python's operators do not spell (SPIR-V's
ordered not-equal, unordered equal), ``OpFRem``, and the texture lookups
a scalar program can make (explicit level of detail, texel fetches, sizes).
"""

import math

import numpy as np

from .._jit import kernel
from .. import texture as _tex


@kernel
def ford_ne(a, b):
    """SPIR-V ``OpFOrdNotEqual``: a != b and neither is NaN."""
    return a < b or a > b


@kernel
def funord_eq(a, b):
    """SPIR-V ``OpFUnordEqual``: a == b or either is NaN."""
    return not (a < b or a > b)


@kernel
def frem(a, b):
    """SPIR-V ``OpFRem``: ``a - b * trunc(a / b)`` (the sign of a)."""
    return a - b * np.trunc(a / b)


@kernel
def check_implicit_lod(tex):
    """Implicit-LOD lookups in a program evaluated pixel by pixel: only where LOD cannot matter.

    With one level and the same filter for minification and magnification,
    every level of detail gives the same texel, so the lookup is exact
    without derivatives; otherwise it needs 2x2 quads (the SoA backend's),
    and this raises rather than guess.
    """
    if tex.n_levels != 1 or tex.min_filter != tex.mag_filter:
        raise ValueError("texture() with an implicit level of detail on a mipmapped texture "
                         "(or one whose min and mag filters differ) needs derivatives, which "
                         "need 2x2 quads: compile with backend='soa' (or use textureLod)")
    return 0


# ------------------------------------------------ quad evaluation (the SoA backend)
# A lane's part of softgl.glsl.sampling's *_quad lookups: the SoA backend
# evaluates 2x2 quads together and passes each lane its quad's values, so a
# lane gets the bits its quad form gives that lane.

from ..glsl import common as _common  # noqa: E402
from ..glsl import sampling as _sampling  # noqa: E402


@kernel
def texture_2d_lane(tex, u00, v00, u10, v10, u01, v01, u, v, bias, du, dv):
    """One lane of ``texture_quad`` (and its Offset and Proj forms): the quad's lambda
    (from ``P10 - P00`` and ``P01 - P00``) plus this lane's bias, sampled at its own (u, v)."""
    lam = _sampling.lod_2d(tex, u10 - u00, v10 - v00, u01 - u00, v01 - v00)
    return _sampling.sample_lod(tex, 0, u, v, lam + bias, du, dv)


@kernel
def texture_cube_lane(cube, P, dPdx, dPdy, bias):
    """One lane of ``textureCube_quad``: its own lambda from its fine derivatives."""
    return _sampling._cube_lane(cube, P, dPdx, dPdy, bias)



# ------------------------------------------------ the checked build (softgl.compiler.sanitize)

@kernel
def hit(S, SI, pix, bi, bf, f0, f1, f2, i0, i1, i2):
    """Record that a check at site (bi, bf) fired at the current pixel.

    ``SI[pix]`` is the pixel's id (row-major from the top, from 1), ``SI[pix
    + 1: pix + 3]`` its window x and y.  A site (a source line and a
    rule) counts each invocation once, and keeps the pixel with the
    smallest id it fired at (its first invocation there) with the
    operation's inputs, so the example does not depend on the order threads
    visit pixels in.
    """
    pid = SI[pix]
    if SI[bi + 1] == pid:
        return 0
    SI[bi + 1] = pid
    if SI[bi] == 0 or pid < SI[bi + 2]:
        SI[bi + 2] = pid
        SI[bi + 3] = SI[pix + 1]
        SI[bi + 4] = SI[pix + 2]
        S[bf] = f0
        S[bf + 1] = f1
        S[bf + 2] = f2
        SI[bi + 5] = i0
        SI[bi + 6] = i1
        SI[bi + 7] = i2
    SI[bi] += 1
    return 0


@kernel
def hit_if(cond, S, SI, pix, bi, bf, f0, f1, f2, i0, i1, i2):
    """:func:`hit` where ``cond`` holds (the checked build's one call per check)."""
    if cond:
        hit(S, SI, pix, bi, bf, f0, f1, f2, i0, i1, i2)
    return 0


@kernel
def hit_nan_or_inf(cond, is_nan, S, SI, pix, nan_bi, nan_bf, inf_bi, inf_bf, f0, f1, f2, i0, i1,
                   i2):
    """Where ``cond`` holds: a hit at the NaN site if ``is_nan``, else at the infinity site."""
    if cond:
        if is_nan:
            hit(S, SI, pix, nan_bi, nan_bf, f0, f1, f2, i0, i1, i2)
        else:
            hit(S, SI, pix, inf_bi, inf_bf, f0, f1, f2, i0, i1, i2)
    return 0


# ------------------------------------------------ the traced build (softgl.compiler.trace)

@kernel
def tr_begin(SI, tr, site, n):
    """Start a record of ``n`` words for ``site`` at the cursor ``SI[tr]`` if this is the
    traced pixel (``SI[tr + 5]``); a trace that would pass the end of SI is cut there
    (``SI[tr + 2] = 1``)."""
    if SI[tr + 5] == 0:                     # not the traced pixel
        SI[tr + 1] = -1
        return 0
    c = SI[tr]
    if c + 2 + n > SI.shape[0] or SI[tr + 2] != 0:
        SI[tr + 2] = 1
        SI[tr + 1] = -1
        return 0
    SI[c] = site
    SI[c + 1] = n
    SI[tr + 1] = c + 2
    SI[tr] = c + 2 + n
    return 0


@kernel
def tr_f(SI, tr, k, v):
    """Word k of the current record: a float, as its bits."""
    p = SI[tr + 1]
    if p >= 0:
        SI[p + k] = _common.floatBitsToInt(v)
    return 0


@kernel
def tr_i(SI, tr, k, v):
    """Word k of the current record: an int, uint (its bits) or bool."""
    p = SI[tr + 1]
    if p >= 0:
        SI[p + k] = np.int64(v)          # stored as its low 32 bits
    return 0


# ------------------------------------------------ mediump (precision="mediump")

@kernel
def f16(x):
    """``x`` rounded to the nearest IEEE binary16 value (ties to even), as float32.

    Overflow gives infinity (|x| >= 65520, the midpoint above 65504), small
    values round to half's subnormals (steps of 2^-24); NaN stays NaN.
    """
    if x != x:
        return x
    a = abs(np.float64(x))
    if a >= 65520.0:
        return np.float32(np.inf) if x > 0 else np.float32(-np.inf)
    if a < 6.103515625e-05:                  # 2^-14: half's subnormals, a fixed step
        q = 5.960464477539063e-08            # 2^-24
    else:
        q = math.ldexp(1.0, math.frexp(a)[1] - 11)
    return np.float32(np.rint(np.float64(x) / q) * q)
