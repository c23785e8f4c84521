"""Inline, vectorisable float32 polynomials for exp2, log2, pow, sin and cos.

The built-ins in :mod:`softgl.glsl.exponential` and :mod:`softgl.glsl.trig`
call the C library, and a libm call in a loop stops LLVM's loop vectoriser
(Numba has no SVML).  The functions here are straight-line float32
arithmetic, float bit tricks and selects, inlined into the caller, so a
pixel loop that uses them still compiles to SIMD code.  They are for hot
kernels; everything else should keep using the exact built-ins.

Arguments and results are float32 (float64 arguments are computed at
float32 accuracy).  Accuracy, checked against
NumPy's float64 functions by ``tests/glsl/test_fastmath.py`` (ulp = the
float32 spacing at the true result):

=========  =================================================================
exp2(x)    relative error <= 2 ulp for x in [-126, 128); 0 below -126 (GLSL
           may flush denormals), +inf from 128 up, NaN for NaN.  GLSL
           allows 3 + 2|x| ulp.
log2(x)    absolute error <= 2^-22 for x in [0.5, 2], relative <= 2 ulp
           elsewhere on normal numbers; -inf for 0 and denormals, NaN for
           x < 0 or NaN, +inf for +inf.  GLSL allows 2^-21 / 3 ulp.
pow(x, y)  ``exp2(y * log2(x))``, as GLSL defines it: exp2's 2 ulp plus
           ln(2) times the absolute error of y * log2(x), relative; 0 for
           x == 0 and y > 0, NaN for x < 0.
sin, cos   absolute error <= 2^-23 (about 1.2e-7) for |x| <= 8192; the
           three-part reduction loses accuracy beyond.  GLSL allows 2^-11
           in [-pi, pi].
=========  =================================================================

Techniques: exp2 splits x = k + f with |f| <= 1/2 and scales a degree-6
polynomial for 2^f by 2^k built directly as float bits; log2 reads the
exponent and mantissa from the bits, centres the mantissa on [sqrt(1/2),
sqrt(2)) and uses a degree-9 polynomial for log2(1 + u); sin and cos reduce
by a three-part pi/2 (Cody and Waite) and pick the sine or cosine
polynomial on [-pi/4, pi/4] by quadrant with selects.  The coefficients
are least-squares fits on Chebyshev nodes refined towards minimax
(Lawson's iteration), rounded to float32.
"""

import numpy as np
from llvmlite import ir
from numba import config as _numba_config
from numba.core import types
from numba.extending import intrinsic

from .._jit import kernel

# ----------------------------------------------------------------- bit casts
# Numba has no scalar float <-> int bit cast; these two intrinsics emit a
# single LLVM ``bitcast`` (a no-op in registers, so it vectorises).


@intrinsic
def _float_as_int_intrinsic(typingctx, x):
    if x != types.float32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(32))

    return types.int32(types.float32), codegen


@intrinsic
def _int_as_float_intrinsic(typingctx, i):
    if i != types.int32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.FloatType())

    return types.float32(types.int32), codegen


if _numba_config.DISABLE_JIT:  # pure-Python twins for NUMBA_DISABLE_JIT=1 runs
    def float_as_int(x):
        """GLSL ``floatBitsToInt(x)`` for a float32 (pure-Python mode)."""
        return np.float32(x).view(np.int32)

    def int_as_float(i):
        """GLSL ``intBitsToFloat(i)`` for an int32 (pure-Python mode)."""
        return np.int32(i).view(np.float32)
else:
    @kernel(inline="always")
    def float_as_int(x):
        """GLSL ``floatBitsToInt(x)``: the bits of a float32 as an int32."""
        return _float_as_int_intrinsic(np.float32(x))

    @kernel(inline="always")
    def int_as_float(i):
        """GLSL ``intBitsToFloat(i)``: an int32's bits read as a float32."""
        return _int_as_float_intrinsic(np.int32(i))


# ---------------------------------------------------------------------- fma
# GLSL's fma(a, b, c) (GLSL 4.00 §8.3): a * b + c with one rounding.  softgl
# compiles without LLVM's ``contract`` flag (see softgl.config.FASTMATH), so
# a multiply and an add are fused only where a kernel asks for it here,
# the same way in a vector lane, in a scalar remainder, in the JIT and in
# the cached object code.


@intrinsic
def _fma_intrinsic(typingctx, a, b, c):
    if not (a == b == c == types.float32):
        return None

    def codegen(context, builder, signature, args):
        flt = ir.FloatType()
        f = builder.module.declare_intrinsic("llvm.fma", [flt], ir.FunctionType(flt, [flt] * 3))
        return builder.call(f, args)

    return types.float32(types.float32, types.float32, types.float32), codegen


if _numba_config.DISABLE_JIT:
    def fma(a, b, c):
        """GLSL ``fma(a, b, c)`` for float32s (pure-Python mode: exact in float64, then rounded)."""
        from fractions import Fraction

        exact = Fraction(float(np.float32(a))) * Fraction(float(np.float32(b))) \
            + Fraction(float(np.float32(c)))
        return np.float32(float(exact))
else:
    @kernel(inline="always")
    def fma(a, b, c):
        """GLSL ``fma(a, b, c)``: ``a * b + c`` in float32 with a single rounding."""
        return _fma_intrinsic(np.float32(a), np.float32(b), np.float32(c))


# ------------------------------------------------------------------ constants
_ZERO = np.float32(0.0)
_HALF = np.float32(0.5)
_ONE = np.float32(1.0)
_FOUR = np.float32(4.0)
_QUARTER = np.float32(0.25)
_INF = np.float32(np.inf)
_NAN = np.float32(np.nan)

_EXP2_MIN = np.float32(-126.0)       # below: the result would be denormal, flushed to 0
_EXP2_MAX = np.float32(128.0)        # from here up: +inf
_EXP_BIAS = np.float32(127.0)
_MANT_SCALE = np.float32(8388608.0)  # 2^23: one unit of the exponent field
# 2^f = 1 + f * (E1 + f * (E2 + ...)) on [-1/2, 1/2]; relative error 2e-9.
_E1 = np.float32(0.693147203)
_E2 = np.float32(0.240226479)
_E3 = np.float32(0.0555033247)
_E4 = np.float32(0.00961843739)
_E5 = np.float32(0.00133988762)
_E6 = np.float32(0.000153533573)

_MIN_NORMAL = np.float32(1.17549435e-38)
_SQRT2 = np.float32(1.41421356)
_I23 = np.int32(23)
_MANT_MASK = np.int32(0x007FFFFF)
_ONE_BITS = np.int32(0x3F800000)     # the bits of 1.0f
# log2(1 + u) = u * (L1 + u * (L2 + ...)) for u in [sqrt(1/2) - 1, sqrt(2) - 1];
# relative error 3e-8.
_L1 = np.float32(1.442695)
_L2 = np.float32(-0.721347347)
_L3 = np.float32(0.480910644)
_L4 = np.float32(-0.360703659)
_L5 = np.float32(0.287916206)
_L6 = np.float32(-0.238945341)
_L7 = np.float32(0.21571656)
_L8 = np.float32(-0.20726653)
_L9 = np.float32(0.125830449)

_TWO_OVER_PI = np.float32(0.636619772)
# pi/2 = PIO2_1 + PIO2_2 + PIO2_3; PIO2_1 and PIO2_2 have few mantissa bits,
# so q * PIO2_1 and q * PIO2_2 are exact for |q| < 2^13 or so (Cody-Waite).
_PIO2_1 = np.float32(1.5703125)
_PIO2_2 = np.float32(4.837512969970703125e-4)
_PIO2_3 = np.float32(7.54978995489188216e-8)
# sin(r) = r + r^3 * (S1 + r^2 * (S2 + r^2 * S3)), cos(r) = 1 - r^2/2 +
# r^4 * (C1 + r^2 * (C2 + r^2 * C3)) on [-pi/4, pi/4]; relative error 4e-9.
_R_MAX = np.float32(0.8)     # a little above pi/4
_S1 = np.float32(-0.166666546)
_S2 = np.float32(0.00833216079)
_S3 = np.float32(-0.000195152858)
_C1 = np.float32(0.0416666457)
_C2 = np.float32(-0.00138873162)
_C3 = np.float32(2.44331539e-05)


# ------------------------------------------------------------------ exp2/log2
@kernel(inline="always")
def exp2(x):
    """GLSL ``exp2(x)`` (§8.2) as an inline float32 polynomial."""
    xc = x if x > _EXP2_MIN else _EXP2_MIN
    xc = xc if xc < _EXP2_MAX else _EXP2_MAX
    k = np.floor(xc + _HALF)           # nearest integer, in [-126, 128]
    f = xc - k                         # in [-1/2, 1/2]
    p = _ONE + f * (_E1 + f * (_E2 + f * (_E3 + f * (_E4 + f * (_E5 + f * _E6)))))
    # 2^k as float bits, in two halves so that k = 128 (and k = -126) stay in
    # the normal exponent range; (k + 127) * 2^23 is the biased exponent field.
    h = np.floor(k * _HALF)
    s1 = int_as_float(np.int32((h + _EXP_BIAS) * _MANT_SCALE))
    s2 = int_as_float(np.int32((k - h + _EXP_BIAS) * _MANT_SCALE))
    r = (p * s1) * s2                  # 2^128 and up overflows to +inf here
    r = _ZERO if x < _EXP2_MIN else r  # flush what would be denormal
    return x if x != x else r          # NaN stays NaN


_LOG2E = np.float32(1.4426950408889634)


@kernel(inline="always")
def exp(x):
    """GLSL ``exp(x)`` (§8.2) as ``exp2(x * log2(e))``, as GPUs compute it.

    Relative error: exp2's 2 ulp plus the rounding of ``x * log2(e)``, which
    grows as ``|x| ln2 2^-24`` (GLSL allows ``3 + 2|x|`` ulp).
    """
    return exp2(x * _LOG2E)


@kernel(inline="always")
def log2(x):
    """GLSL ``log2(x)`` (§8.2) as an inline float32 polynomial."""
    bits = float_as_int(x)
    # x = 2^e * m with m in [1, 2), read from the exponent and mantissa fields
    e = np.float32(np.int32(bits >> _I23)) - _EXP_BIAS
    m = int_as_float(np.int32((bits & _MANT_MASK) | _ONE_BITS))
    # centre the mantissa on 1: m in [sqrt(1/2), sqrt(2))
    big = m > _SQRT2
    m = m * _HALF if big else m
    e = e + _ONE if big else e
    u = m - _ONE
    r = e + u * (_L1 + u * (_L2 + u * (_L3 + u * (_L4 + u * (
        _L5 + u * (_L6 + u * (_L7 + u * (_L8 + u * _L9))))))))
    r = -_INF if x < _MIN_NORMAL else r   # 0 and denormals
    r = _NAN if x < _ZERO else r          # (NaN's sign bit makes r garbage too)
    r = x if x != x else r
    return _INF if x == _INF else r


@kernel(inline="always")
def pow(x, y):
    """GLSL ``pow(x, y)`` (§8.2): ``exp2(y * log2(x))``, as GLSL defines it.

    0 for x == 0 and y > 0; NaN for x < 0 (undefined in GLSL).
    """
    return exp2(y * log2(x))


# ------------------------------------------------------------------ sin/cos
# One flat helper for both: Numba inlines a function marked
# inline="always" by copying its IR, and nested ones multiply the compile
# time of every kernel that uses them.
@kernel(inline="always")
def _sin_quadrant(x, shift):
    """sin(x + shift * pi/2) for shift 0 (sin) or 1 (cos)."""
    # x = q * pi/2 + r with |r| <= pi/4 (three-part Cody-Waite reduction).
    q = np.floor(x * _TWO_OVER_PI + _HALF)
    r = ((x - q * _PIO2_1) - q * _PIO2_2) - q * _PIO2_3
    # r overshoots pi/4 by up to about ulp(x) where x * 2/pi rounds across a
    # quadrant boundary (the polynomials are still accurate there); far
    # beyond |x| = 8192 the reduction breaks down and the clamp keeps r, and
    # so the result, bounded.  The selects keep NaN.
    r = _R_MAX if r > _R_MAX else r
    r = -_R_MAX if r < -_R_MAX else r
    quadrant = q - _FOUR * np.floor(q * _QUARTER) + shift
    quadrant = _ZERO if quadrant == _FOUR else quadrant
    r2 = r * r
    sp = r + r * r2 * (_S1 + r2 * (_S2 + r2 * _S3))
    cp = _ONE - _HALF * r2 + r2 * r2 * (_C1 + r2 * (_C2 + r2 * _C3))
    # sin(q * pi/2 + r) for q = 0, 1, 2, 3 is  s, c, -s, -c
    odd = (quadrant == _ONE) | (quadrant == np.float32(3.0))
    v = cp if odd else sp
    return -v if quadrant >= np.float32(2.0) else v


@kernel(inline="always")
def sin(x):
    """GLSL ``sin(x)`` (§8.1) as an inline float32 polynomial."""
    return _sin_quadrant(x, _ZERO)


@kernel(inline="always")
def cos(x):
    """GLSL ``cos(x)`` (§8.1) as an inline float32 polynomial: sin(x + pi/2)."""
    return _sin_quadrant(x, _ONE)
