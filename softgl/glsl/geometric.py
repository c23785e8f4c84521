"""GLSL 4.60 §8.5 geometric functions on tuple vectors.

Width suffixes as in :mod:`softgl.glsl.vector`: ``dot3(x, y)`` is GLSL
``dot(vec3 x, vec3 y)``.  ``I`` is the incident vector (pointing *towards*
the surface), ``N`` the surface normal, as in the specification.
"""

import numpy as np

from .._jit import kernel

_ZERO = np.float32(0.0)
_ONE = np.float32(1.0)
_TWO = np.float32(2.0)


@kernel
def dot2(x, y):
    """GLSL ``dot(vec2 x, vec2 y)`` (§8.5)."""
    return x[0] * y[0] + x[1] * y[1]


@kernel
def dot3(x, y):
    """GLSL ``dot(vec3 x, vec3 y)`` (§8.5)."""
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


@kernel
def dot4(x, y):
    """GLSL ``dot(vec4 x, vec4 y)`` (§8.5)."""
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3]


@kernel
def length2(x):
    """GLSL ``length(vec2 x)`` (§8.5): ``sqrt(dot(x, x))``."""
    return np.sqrt(dot2(x, x))


@kernel
def length3(x):
    """GLSL ``length(vec3 x)`` (§8.5): ``sqrt(dot(x, x))``."""
    return np.sqrt(dot3(x, x))


@kernel
def length4(x):
    """GLSL ``length(vec4 x)`` (§8.5): ``sqrt(dot(x, x))``."""
    return np.sqrt(dot4(x, x))


@kernel
def distance2(p0, p1):
    """GLSL ``distance(vec2 p0, vec2 p1)`` (§8.5): ``length(p0 - p1)``."""
    return length2((p0[0] - p1[0], p0[1] - p1[1]))


@kernel
def distance3(p0, p1):
    """GLSL ``distance(vec3 p0, vec3 p1)`` (§8.5): ``length(p0 - p1)``."""
    return length3((p0[0] - p1[0], p0[1] - p1[1], p0[2] - p1[2]))


@kernel
def distance4(p0, p1):
    """GLSL ``distance(vec4 p0, vec4 p1)`` (§8.5): ``length(p0 - p1)``."""
    return length4((p0[0] - p1[0], p0[1] - p1[1], p0[2] - p1[2], p0[3] - p1[3]))


@kernel
def cross3(x, y):
    """GLSL ``cross(vec3 x, vec3 y)`` (§8.5): the right-handed cross product."""
    return (x[1] * y[2] - y[1] * x[2],
            x[2] * y[0] - y[2] * x[0],
            x[0] * y[1] - y[0] * x[1])


cross = cross3


@kernel
def normalize2(x):
    """GLSL ``normalize(vec2 x)`` (§8.5): ``x / length(x)``; NaN for a zero vector."""
    s = _ONE / length2(x)
    return (x[0] * s, x[1] * s)


@kernel
def normalize3(x):
    """GLSL ``normalize(vec3 x)`` (§8.5): ``x / length(x)``; NaN for a zero vector."""
    s = _ONE / length3(x)
    return (x[0] * s, x[1] * s, x[2] * s)


@kernel
def normalize4(x):
    """GLSL ``normalize(vec4 x)`` (§8.5): ``x / length(x)``; NaN for a zero vector."""
    s = _ONE / length4(x)
    return (x[0] * s, x[1] * s, x[2] * s, x[3] * s)


@kernel
def faceforward2(N, I, Nref):
    """GLSL ``faceforward(N, I, Nref)`` (§8.5): N if ``dot(Nref, I) < 0``, else -N."""
    if dot2(Nref, I) < _ZERO:
        return N
    return (-N[0], -N[1])


@kernel
def faceforward3(N, I, Nref):
    """GLSL ``faceforward(N, I, Nref)`` (§8.5): N if ``dot(Nref, I) < 0``, else -N."""
    if dot3(Nref, I) < _ZERO:
        return N
    return (-N[0], -N[1], -N[2])


@kernel
def faceforward4(N, I, Nref):
    """GLSL ``faceforward(N, I, Nref)`` (§8.5): N if ``dot(Nref, I) < 0``, else -N."""
    if dot4(Nref, I) < _ZERO:
        return N
    return (-N[0], -N[1], -N[2], -N[3])


@kernel
def reflect2(I, N):
    """GLSL ``reflect(I, N)`` (§8.5): ``I - 2 * dot(N, I) * N``; N should be unit length."""
    d = _TWO * dot2(N, I)
    return (I[0] - d * N[0], I[1] - d * N[1])


@kernel
def reflect3(I, N):
    """GLSL ``reflect(I, N)`` (§8.5): ``I - 2 * dot(N, I) * N``; N should be unit length.

    This is the paper's equation (1), ``R = I - 2(N.I)N``.
    """
    d = _TWO * dot3(N, I)
    return (I[0] - d * N[0], I[1] - d * N[1], I[2] - d * N[2])


@kernel
def reflect4(I, N):
    """GLSL ``reflect(I, N)`` (§8.5): ``I - 2 * dot(N, I) * N``; N should be unit length."""
    d = _TWO * dot4(N, I)
    return (I[0] - d * N[0], I[1] - d * N[1], I[2] - d * N[2], I[3] - d * N[3])


@kernel
def _refract_k(d, eta):
    # Compute the squared cosine of the transmitted angle:
    # k = 1 - eta^2 (1 - cos^2 theta_i); k < 0 means total internal reflection.
    return _ONE - eta * eta * (_ONE - d * d)


@kernel
def refract2(I, N, eta):
    """GLSL ``refract(I, N, eta)`` (§8.5); see :func:`refract3`."""
    d = dot2(N, I)
    k = _refract_k(d, eta)
    if k < _ZERO:
        z = _ZERO * eta
        return (z, z)
    s = eta * d + np.sqrt(k)
    return (eta * I[0] - s * N[0], eta * I[1] - s * N[1])


@kernel
def refract3(I, N, eta):
    """GLSL ``refract(I, N, eta)`` (§8.5): the refraction direction.

    ``k = 1 - eta^2 (1 - dot(N, I)^2)``; the zero vector if ``k < 0`` (total
    internal reflection), else ``eta * I - (eta * dot(N, I) + sqrt(k)) * N``.
    I and N should be unit length; eta is the ratio eta1 / eta2.
    """
    d = dot3(N, I)
    k = _refract_k(d, eta)
    if k < _ZERO:
        z = _ZERO * eta
        return (z, z, z)
    s = eta * d + np.sqrt(k)
    return (eta * I[0] - s * N[0], eta * I[1] - s * N[1], eta * I[2] - s * N[2])


@kernel
def refract4(I, N, eta):
    """GLSL ``refract(I, N, eta)`` (§8.5); see :func:`refract3`."""
    d = dot4(N, I)
    k = _refract_k(d, eta)
    if k < _ZERO:
        z = _ZERO * eta
        return (z, z, z, z)
    s = eta * d + np.sqrt(k)
    return (eta * I[0] - s * N[0], eta * I[1] - s * N[1],
            eta * I[2] - s * N[2], eta * I[3] - s * N[3])
