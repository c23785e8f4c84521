"""GLSL 4.60 §8.3 common functions on scalars.

Each function is a cached nopython kernel: call it from other kernels, or
from Python with ``np.float32`` arguments for single-precision results.
Vector (component-wise) forms live in :mod:`softgl.glsl.vector`; NumPy
array forms in :mod:`softgl.glsl.arrays`.
"""

import numpy as np

from .._jit import kernel

_ZERO = np.float32(0.0)
_ONE = np.float32(1.0)
_TWO = np.float32(2.0)
_THREE = np.float32(3.0)


@kernel
def abs(x):
    """GLSL ``abs(x)`` (§8.3): ``x >= 0 ? x : -x``; ``abs(-0.0)`` is ``+0.0``."""
    return np.abs(x)


@kernel
def sign(x):
    """GLSL ``sign(x)`` (§8.3): 1.0 if x > 0, 0.0 if x == 0, -1.0 if x < 0.

    ``sign(-0.0)`` is 0.0 (the sign of zero is not kept).  NaN maps to 0.0
    (the spec leaves it open; it is what the select chain
    ``x > 0 ? 1 : (x < 0 ? -1 : 0)`` gives).
    """
    if x > _ZERO:
        return _ONE
    if x < _ZERO:
        return -_ONE
    return _ZERO


@kernel
def floor(x):
    """GLSL ``floor(x)`` (§8.3): the nearest integer less than or equal to x."""
    return np.floor(x)


@kernel
def ceil(x):
    """GLSL ``ceil(x)`` (§8.3): the nearest integer greater than or equal to x."""
    return np.ceil(x)


@kernel
def fract(x):
    """GLSL ``fract(x)`` (§8.3): ``x - floor(x)``, in [0, 1) for finite x.

    For tiny negative x the subtraction rounds to exactly 1.0 in float32
    (e.g. ``fract(-1e-9) == 1.0``), which is what the spec's formula gives
    and what GPUs return.
    """
    return x - np.floor(x)


@kernel
def mod(x, y):
    """GLSL ``mod(x, y)`` (§8.3): ``x - y * floor(x / y)``.

    The sign follows y (unlike C's ``fmod``): ``mod(-1.0, 3.0) == 2.0``.
    """
    return x - y * np.floor(x / y)


@kernel
def min(x, y):
    """GLSL ``min(x, y)`` (§8.3): ``y < x ? y : x``."""
    return y if y < x else x


@kernel
def max(x, y):
    """GLSL ``max(x, y)`` (§8.3): ``x < y ? y : x``."""
    return y if x < y else x


@kernel
def clamp(x, min_val, max_val):
    """GLSL ``clamp(x, minVal, maxVal)`` (§8.3): ``min(max(x, minVal), maxVal)``.

    Undefined in GLSL when minVal > maxVal; here the formula is applied as is.
    """
    lo = min_val if x < min_val else x
    return max_val if max_val < lo else lo


@kernel
def mix(x, y, a):
    """GLSL ``mix(x, y, a)`` (§8.3): ``x * (1 - a) + y * a``."""
    return x * (_ONE - a) + y * a


@kernel
def step(edge, x):
    """GLSL ``step(edge, x)`` (§8.3): 0.0 if ``x < edge``, else 1.0."""
    return _ZERO if x < edge else _ONE


@kernel
def smoothstep(edge0, edge1, x):
    """GLSL ``smoothstep(edge0, edge1, x)`` (§8.3): Hermite interpolation.

    ``t = clamp((x - edge0) / (edge1 - edge0), 0, 1); t * t * (3 - 2 * t)``.
    Undefined in GLSL when edge0 >= edge1; the formula is applied as is.
    """
    t = (x - edge0) / (edge1 - edge0)
    t = _ZERO if t < _ZERO else t
    t = _ONE if t > _ONE else t
    return t * t * (_THREE - _TWO * t)
