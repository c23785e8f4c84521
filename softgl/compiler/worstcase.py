"""Built-ins at the least accuracy GLSL ES 3.00 allows (``precision="spec-minimum"``).

Every function takes its GLSL inputs and ``half`` (1 for a ``mediump``
operation, whose bounds are counted in binary16 ULPs, 0 for ``highp``,
binary32) and returns the value of that format farthest from the true
result (the float64 one, correctly rounded) that the bound allows, above
or below it as a hash of the inputs says.  Each function is a pure function of its inputs,
as a GPU's is: the same arguments give the same (wrong) answer on every
pixel.

The bounds, per operation (``n ULP`` is n times the spec's ulp of the true
result in the result's format: the smallest gap between representable
values around it, the gap below at a power of two):

============================  ===============================  ==========================
operation                     highp (binary32)                 mediump (binary16)
============================  ===============================  ==========================
``a / b``                     2.5 ULP, 2^-126 <= |b| <= 2^126  2.5 ULP, 2^-14 <= |b| <= 2^14
``exp``, ``exp2``             3 + 2|x| ULP                     1 + 2|x| ULP
``log``, ``log2``             3 ULP outside [0.5, 2];          3 ULP outside [0.5, 2];
                              absolute 2^-21 inside            absolute 2^-7 inside
``inversesqrt``               2 ULP                            2 ULP
``sin``, ``cos`` (*)          absolute 2^-11                   absolute 2^-7
``atan`` (*)                  4096 ULP                         5 ULP
============================  ===============================  ==========================

The highp column is GLSL ES 3.00's table (§4.5.1); ES 3.00 leaves the
trigonometric functions (*) undefined, and softgl takes their bounds, and
the whole mediump column, from the Vulkan environment's "Precision of
GLSL.std.450 Instructions", the one Khronos table that has them.  Outside
the ranges given (a divisor beyond 2^126, a sine of more than pi) the spec
allows anything; softgl applies the absolute bound of sin and cos to every
argument and leaves such a quotient correctly rounded.  A result of 0 under
an ULP bound stays 0: the spec's ulp(0) is the smallest subnormal, and
every GPU's ``0 / b`` (a product with a reciprocal) is exactly 0.

The functions the table defines by a formula are evaluated by that
formula with the functions above (``pow(x, y) = exp2(y * log2(x))``,
``sqrt(x) = 1 / inversesqrt(x)``, ``tan = sin / cos``, ``asin(x) =
atan(x, sqrt(1 - x * x))``, ``sinh``..``atanh`` from ``exp``, ``log`` and
``sqrt``, ``mod(x, y) = x - y * floor(x / y)``, ``smoothstep`` with its
division), so each inherits the error of its formula, as the spec says;
with ``half``, each intermediate value is rounded to binary16 as well.
"""

import math

import numpy as np

from .._jit import exact_kernel
from ..glsl.common import floatBitsToInt, intBitsToFloat
from .runtime import f16

_TWO = np.float32(2.0)


# ------------------------------------------------ steps, signs and rounding

@exact_kernel
def mix32(h):
    """A 32-bit integer hash (xor-shift and multiply twice); int64 in, [0, 2^32) out."""
    h = h & 0xFFFFFFFF
    h = ((h ^ (h >> 16)) * 0x45D9F3B) & 0xFFFFFFFF
    h = ((h ^ (h >> 16)) * 0x45D9F3B) & 0xFFFFFFFF
    return h ^ (h >> 16)


@exact_kernel
def direction(a, b, salt):
    """+1.0 or -1.0 from the bits of the inputs a and b (float32) and the operation's salt."""
    ha = np.int64(floatBitsToInt(np.float32(a))) & 0xFFFFFFFF
    hb = np.int64(floatBitsToInt(np.float32(b))) & 0xFFFFFFFF
    h = mix32(ha ^ mix32(hb ^ mix32(np.int64(salt))))
    return 1.0 if (h & 1) == 1 else -1.0


@exact_kernel
def step16(v, d):
    """The binary16 value next to the binary16 value v (a float32) toward d (+1 or -1)."""
    if v != v or math.isinf(v):
        return np.float32(v)
    a = abs(np.float64(v))
    if a < 6.103515625e-05:
        gap_up = gap_down = 5.960464477539063e-08          # subnormals: 2^-24
    else:
        m, e = math.frexp(a)
        gap_up = math.ldexp(1.0, e - 11)
        gap_down = gap_up * 0.5 if m == 0.5 and a > 6.103515625e-05 else gap_up
    away = (v > 0 and d > 0) or (v < 0 and d < 0)
    if v == 0:
        return np.float32(d * 5.960464477539063e-08)
    g = gap_up if away else gap_down
    return f16(np.float32(np.float64(v) + d * g))


@exact_kernel
def step32(v, d):
    """The binary32 value next to v toward d (+1 or -1), through zero to the other side."""
    if v != v or math.isinf(v):
        return np.float32(v)
    bits = np.int64(floatBitsToInt(np.float32(v)))
    mag = bits & 0x7FFFFFFF
    neg = bits < 0
    mag = mag + 1 if (d > 0) != neg else mag - 1            # away from zero, or toward it
    if mag < 0:
        mag = 1
        neg = not neg
    # the int32 encoding: the magnitude, less 2^31 when the sign bit is set
    return intBitsToFloat(np.int32(mag - 0x80000000 if neg else mag))


@exact_kernel
def step(v, d, half):
    """The value of the format next to v toward d."""
    return step16(v, d) if half else step32(v, d)


@exact_kernel
def rounded(t, half):
    """The float64 t correctly rounded to binary16 (half) or binary32, as float32."""
    r = np.float32(t)
    return f16(r) if half else r


@exact_kernel
def by_absolute(t, e, a, b, salt, half):
    """The exact value t moved by the absolute error e, rounded toward t (so within e)."""
    if t != t or math.isinf(t):
        return np.float32(t)
    d = direction(a, b, salt)
    target = t + d * e
    r = rounded(target, half)
    # rounding may have gone past the target: one step back toward t
    if (d > 0 and np.float64(r) > target) or (d < 0 and np.float64(r) < target):
        r = step(r, -d, half)
    return r


@exact_kernel
def gap(t, half):
    """Vulkan's ulp(t) in the format: the smallest gap between representable a <= t <= b."""
    c = rounded(t, half)
    if c != c or math.isinf(c):
        return 32.0 if half else 2.028240960365167e31          # the gap below the largest value
    up = np.float64(step(c, 1.0, half))
    down = np.float64(step(c, -1.0, half))
    cd = np.float64(c)
    if cd == t:
        return min(up - cd, cd - down)
    return up - cd if cd < t else cd - down


@exact_kernel
def by_ulps(t, n, a, b, salt, half):
    """The exact value t (float64) moved by n ULP of the format (see :func:`by_absolute`)."""
    if t != t or math.isinf(t) or t == 0:
        return rounded(t, half)
    return by_absolute(t, n * gap(t, half), a, b, salt, half)


@exact_kernel
def _h(x, half):
    """An intermediate value of a formula: binary16 for mediump, as it is for highp."""
    return f16(x) if half else np.float32(x)


# ------------------------------------------------ the operations with their own bounds
# salts: one per operation, so exp and log of the same x do not share a direction

@exact_kernel
def div(a, b, half):
    """``a / b``: 2.5 ULP while |b| is in [2^-126, 2^126] (mediump [2^-14, 2^14])."""
    t = np.float64(a) / np.float64(b) if b != 0 else np.float64(np.float32(a) / np.float32(b))
    lo, hi = (6.103515625e-05, 16384.0) if half else (1.1754943508222875e-38, 8.507059173023462e37)
    ab = abs(np.float64(b))
    if not (lo <= ab <= hi):
        return rounded(t, half)
    return by_ulps(t, 2.5, a, b, 1, half)


@exact_kernel
def exp(x, half):
    """``exp(x)``: 3 + 2|x| ULP (mediump 1 + 2|x|)."""
    return by_ulps(np.exp(np.float64(x)), (1.0 if half else 3.0) + 2.0 * abs(np.float64(x)),
                   x, x, 2, half)


@exact_kernel
def exp2(x, half):
    """``exp2(x)``: 3 + 2|x| ULP (mediump 1 + 2|x|)."""
    return by_ulps(np.exp2(np.float64(x)), (1.0 if half else 3.0) + 2.0 * abs(np.float64(x)),
                   x, x, 3, half)


@exact_kernel
def _log_bound(t, x, salt, half):
    xd = np.float64(x)
    if 0.5 <= xd <= 2.0:
        # "absolute error < 2^-21" (mediump 2^-7): just inside the bound
        return by_absolute(t, (2.0 ** -7 if half else 2.0 ** -21) * (1.0 - 2.0 ** -20),
                           x, x, salt, half)
    return by_ulps(t, 3.0, x, x, salt, half)


@exact_kernel
def log(x, half):
    """``log(x)``: 3 ULP outside [0.5, 2], absolute 2^-21 (mediump 2^-7) inside."""
    return _log_bound(np.log(np.float64(x)), x, 4, half)


@exact_kernel
def log2(x, half):
    """``log2(x)``: 3 ULP outside [0.5, 2], absolute 2^-21 (mediump 2^-7) inside."""
    return _log_bound(np.log2(np.float64(x)), x, 5, half)


@exact_kernel
def inversesqrt(x, half):
    """``inversesqrt(x)``: 2 ULP."""
    xd = np.float64(x)
    t = 1.0 / np.sqrt(xd) if xd > 0 else np.float64(np.float32(1.0) / np.sqrt(np.float32(x)))
    return by_ulps(t, 2.0, x, x, 6, half)


@exact_kernel
def sin(x, half):
    """``sin(x)``: absolute 2^-11 (mediump 2^-7); softgl's bound, ES 3.00 gives none."""
    return by_absolute(np.sin(np.float64(x)), 2.0 ** -7 if half else 2.0 ** -11, x, x, 7, half)


@exact_kernel
def cos(x, half):
    """``cos(x)``: absolute 2^-11 (mediump 2^-7); softgl's bound, ES 3.00 gives none."""
    return by_absolute(np.cos(np.float64(x)), 2.0 ** -7 if half else 2.0 ** -11, x, x, 8, half)


@exact_kernel
def atan(y_over_x, half):
    """``atan(y_over_x)``: 4096 ULP (mediump 5); softgl's bound, ES 3.00 gives none."""
    return by_ulps(np.arctan(np.float64(y_over_x)), 5.0 if half else 4096.0,
                   y_over_x, y_over_x, 9, half)


@exact_kernel
def atan2(y, x, half):
    """``atan(y, x)``: 4096 ULP (mediump 5); softgl's bound, ES 3.00 gives none."""
    return by_ulps(np.arctan2(np.float64(y), np.float64(x)), 5.0 if half else 4096.0,
                   y, x, 10, half)


# ------------------------------------------------ the operations defined by a formula

@exact_kernel
def sqrt(x, half):
    """``sqrt(x)`` = ``1.0 / inversesqrt(x)``."""
    return div(np.float32(1.0), inversesqrt(x, half), half)


@exact_kernel
def pow(x, y, half):
    """``pow(x, y)`` = ``exp2(y * log2(x))``."""
    return exp2(_h(np.float32(y) * log2(x, half), half), half)


@exact_kernel
def tan(x, half):
    """``tan(x)`` = ``sin(x) / cos(x)``."""
    return div(sin(x, half), cos(x, half), half)


@exact_kernel
def _sqrt_one_minus_square(x, half):
    """``sqrt(1 - x * x)``, the other side of asin's and acos's triangle."""
    return sqrt(_h(np.float32(1.0) - _h(x * x, half), half), half)


@exact_kernel
def asin(x, half):
    """``asin(x)`` = ``atan(x, sqrt(1 - x * x))``."""
    x = np.float32(x)
    return atan2(x, _sqrt_one_minus_square(x, half), half)


@exact_kernel
def acos(x, half):
    """``acos(x)`` = ``atan(sqrt(1 - x * x), x)``."""
    x = np.float32(x)
    return atan2(_sqrt_one_minus_square(x, half), x, half)


@exact_kernel
def sinh(x, half):
    """``sinh(x)`` = ``(exp(x) - exp(-x)) * 0.5``."""
    x = np.float32(x)
    return _h(_h(exp(x, half) - exp(-x, half), half) * np.float32(0.5), half)


@exact_kernel
def cosh(x, half):
    """``cosh(x)`` = ``(exp(x) + exp(-x)) * 0.5``."""
    x = np.float32(x)
    return _h(_h(exp(x, half) + exp(-x, half), half) * np.float32(0.5), half)


@exact_kernel
def tanh(x, half):
    """``tanh(x)`` = ``sinh(x) / cosh(x)`` (NaN once both overflow, as the formula is)."""
    return div(sinh(x, half), cosh(x, half), half)


@exact_kernel
def asinh(x, half):
    """``asinh(x)`` = ``log(x + sqrt(x * x + 1))``."""
    x = np.float32(x)
    return log(_h(x + sqrt(_h(_h(x * x, half) + np.float32(1.0), half), half), half), half)


@exact_kernel
def acosh(x, half):
    """``acosh(x)`` = ``log(x + sqrt(x * x - 1))``."""
    x = np.float32(x)
    return log(_h(x + sqrt(_h(_h(x * x, half) - np.float32(1.0), half), half), half), half)


@exact_kernel
def atanh(x, half):
    """``atanh(x)`` = ``log((1 + x) / (1 - x)) * 0.5``."""
    x = np.float32(x)
    q = div(_h(np.float32(1.0) + x, half), _h(np.float32(1.0) - x, half), half)
    return _h(log(q, half) * np.float32(0.5), half)


@exact_kernel
def _less_multiple(x, y, n, half):
    """``x - y * n``: the last two operations of the remainder formulas."""
    return _h(np.float32(x) - _h(np.float32(y) * n, half), half)


@exact_kernel
def mod(x, y, half):
    """``mod(x, y)`` = ``x - y * floor(x / y)``."""
    return _less_multiple(x, y, np.floor(div(x, y, half)), half)


@exact_kernel
def frem(x, y, half):
    """SPIR-V ``OpFRem`` = ``x - y * trunc(x / y)``."""
    return _less_multiple(x, y, np.trunc(div(x, y, half)), half)


@exact_kernel
def smoothstep(edge0, edge1, x, half):
    """``smoothstep`` = ``t * t * (3 - 2 t)``, ``t = clamp((x - edge0) / (edge1 - edge0), 0, 1)``."""
    e0 = np.float32(edge0)
    t = div(_h(np.float32(x) - e0, half), _h(np.float32(edge1) - e0, half), half)
    t = min(max(t, np.float32(0.0)), np.float32(1.0))
    return _h(_h(t * t, half) * _h(np.float32(3.0) - _h(_TWO * t, half), half), half)
