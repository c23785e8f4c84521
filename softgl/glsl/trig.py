"""GLSL 4.60 §8.1 angle and trigonometry functions on scalars (radians)."""

import numpy as np

from .._jit import kernel

_DEG_PER_RAD = np.float32(57.29577951308232)
_RAD_PER_DEG = np.float32(0.017453292519943295)


@kernel
def radians(degrees):
    """GLSL ``radians(degrees)`` (§8.1): ``pi / 180 * degrees``."""
    return degrees * _RAD_PER_DEG


@kernel
def degrees(radians):
    """GLSL ``degrees(radians)`` (§8.1): ``180 / pi * radians``."""
    return radians * _DEG_PER_RAD


@kernel
def sin(angle):
    """GLSL ``sin(angle)`` (§8.1)."""
    return np.sin(angle)


@kernel
def cos(angle):
    """GLSL ``cos(angle)`` (§8.1)."""
    return np.cos(angle)


@kernel
def tan(angle):
    """GLSL ``tan(angle)`` (§8.1)."""
    return np.tan(angle)


@kernel
def asin(x):
    """GLSL ``asin(x)`` (§8.1): in [-pi/2, pi/2]; NaN for |x| > 1."""
    return np.arcsin(x)


@kernel
def acos(x):
    """GLSL ``acos(x)`` (§8.1): in [0, pi]; NaN for |x| > 1."""
    return np.arccos(x)


@kernel
def atan(y, x=None):
    """GLSL ``atan(y_over_x)`` and ``atan(y, x)`` (§8.1).

    With one argument: the arc tangent of ``y_over_x``, in [-pi/2, pi/2].
    With two: the angle of the point (x, y), in [-pi, pi], y first as in
    GLSL and C.  GLSL leaves x == y == 0 undefined; here it follows C
    (``atan(0.0, 0.0) == 0.0``).
    """
    if x is None:
        return np.arctan(y)
    return np.arctan2(y, x)


@kernel
def atan2(y, x):
    """GLSL two-argument ``atan(y, x)`` (§8.1) under C's name; same as ``atan(y, x)``."""
    return np.arctan2(y, x)
