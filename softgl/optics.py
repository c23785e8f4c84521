"""Reflection, refraction and Fresnel reflectance: the paper's section 2 (Water).

The equations of "Shader Programming: A Really Cold Place" (Thomson, Rahal,
Yates, Zhang), section 2, as named kernels:

=====  =======================================================  ==============================
eq.    formula                                                   kernel
=====  =======================================================  ==============================
(1)    ``R = I - 2 (N.I) N``                                     :func:`reflection3`
(2)    ``T = eta1/eta2 (I + cos_theta_i N)``                     :func:`refraction3`
       ``    - N sqrt(1 - (eta1/eta2)^2 sin^2 theta_i)``
(3)    ``FR = 1/2 (FR_par + FR_perp)``                           :func:`fresnel_reflectance`
(4)    ``FR_par = ((eta2 cos_i - eta1 cos_t) /``                 :func:`fresnel_parallel`
       ``          (eta2 cos_i + eta1 cos_t))^2``
(5)    ``FR_perp = ((eta1 cos_i - eta2 cos_t) /``                :func:`fresnel_perpendicular`
       ``           (eta1 cos_i + eta2 cos_t))^2``
n/a    ``1 - FR`` (all light is reflected or transmitted)        :func:`transmittance`
n/a    Schlick's approximation of FR                              :func:`schlick`
=====  =======================================================  ==============================

Conventions (the same as GLSL's ``reflect`` and ``refract``):

* ``I`` is the unit incident direction, pointing **towards** the surface;
  ``N`` is the unit surface normal on the side the light comes from, so
  ``N.I <= 0`` and ``cos_theta_i = -N.I`` lies in [0, 1].  (GLSL's
  ``faceforward`` gives such an N.)  Scalar functions clamp
  ``cos_theta_i`` to [0, 1], which absorbs the rounding of ``-N.I``.
* ``eta1`` is the index of refraction of the medium the light travels in,
  ``eta2`` that of the medium it enters (air to water: 1.000293 -> 1.333).
* ``theta_i`` (the paper's theta_1) is the angle of incidence and
  ``theta_t`` (theta_2) the angle of transmission, related by Snell's law
  ``eta1 sin theta_i = eta2 sin theta_t``.
* Total internal reflection: when ``(eta1/eta2)^2 sin^2 theta_i > 1``
  there is no transmitted ray.  :func:`refraction3` then returns the zero
  vector (as GLSL's ``refract`` does), :func:`cos_theta_t` returns 0, and
  every reflectance (FR_par, FR_perp, FR, Schlick) is exactly 1, which is
  also their limit at the critical angle, so FR is continuous there.

A note on equation (5).  The paper prints it as
``((eta1 cos theta_2 - eta2 cos theta_1) / (eta1 cos theta_2 + eta2 cos theta_1))^2``,
which pairs the indices with the same cosines as (4) and, once squared,
*is* (4): printed that way FR would equal FR_par and vanish at Brewster's
angle.  Fresnel's perpendicular (s-polarised) reflectance pairs ``eta1``
with ``cos theta_1`` and ``eta2`` with ``cos theta_2``, as written in the
table above; that is what :func:`fresnel_perpendicular` computes.
Both terms agree with the printed (4) at normal incidence, where they equal
``((eta1 - eta2) / (eta1 + eta2))^2``.

Precision: called with ``np.float32`` arguments the kernels compute in
float32 (GLSL highp); with Python floats they compute in float64.  Results
come back to Python as Python floats: wrap them in ``np.float32`` before
passing them to another kernel from Python, or that call runs in float64.  The
NumPy array forms (ufuncs over the same compiled kernels) are in the
namespace :data:`arrays`, e.g. ``optics.arrays.fresnel_reflectance(c, 1.0, 1.333)``.
"""

from types import SimpleNamespace

import numba
import numpy as np

from ._jit import kernel
from .glsl.arrays import array_form, both_precisions
from .glsl.geometric import dot3

_ZERO = np.float32(0.0)
_HALF = np.float32(0.5)
_ONE = np.float32(1.0)
_TWO = np.float32(2.0)


# ------------------------------------------------------------ geometry

@kernel
def incident_cosine3(I, N):
    """``cos_theta_i = -N.I`` for a unit incident direction I (towards the surface) and unit N.

    Not clamped: a negative value means I arrives from behind N.
    """
    return -dot3(N, I)


@kernel
def reflection3(I, N):
    """Equation (1): the mirror direction ``R = I - 2 (N.I) N`` (GLSL ``reflect(I, N)``).

    N must be unit length; I may have any length (R has the same length).
    """
    d = _TWO * dot3(N, I)
    return (I[0] - d * N[0], I[1] - d * N[1], I[2] - d * N[2])


reflection = reflection3


@kernel
def sin2_theta_t(cos_theta_i, eta1, eta2):
    """Snell's law squared: ``sin^2 theta_t = (eta1/eta2)^2 (1 - cos^2 theta_i)``.

    Greater than 1 past the critical angle (total internal reflection).
    """
    eta = eta1 / eta2
    return eta * eta * (_ONE - cos_theta_i * cos_theta_i)


@kernel
def total_internal_reflection(cos_theta_i, eta1, eta2):
    """True when no light is transmitted: ``(eta1/eta2)^2 sin^2 theta_i > 1``.

    The same test as GLSL ``refract``'s ``k < 0``.
    """
    return sin2_theta_t(cos_theta_i, eta1, eta2) > _ONE


@kernel
def cos_critical_angle(eta1, eta2):
    """The cosine of the critical angle, ``sqrt(1 - (eta2/eta1)^2)`` when ``eta1 > eta2``.

    Incidence at a cosine below it is totally reflected.  0 when
    ``eta1 <= eta2`` (no critical angle: every incidence transmits).
    """
    if eta1 <= eta2:
        return _ZERO * eta1
    r = eta2 / eta1
    return np.sqrt(_ONE - r * r)


@kernel
def _clamp01(c):
    if c < _ZERO:
        return _ZERO * c
    if c > _ONE:
        return _ONE + _ZERO * c
    return c


@kernel
def cos_theta_t(cos_theta_i, eta1, eta2):
    """The cosine of the transmission angle, ``sqrt(1 - sin^2 theta_t)`` (Snell's law).

    ``cos_theta_i`` is clamped to [0, 1].  Returns 0 past the critical
    angle (the limit at the critical angle, where the transmitted ray is
    grazing).
    """
    s2 = sin2_theta_t(_clamp01(cos_theta_i), eta1, eta2)
    if s2 >= _ONE:
        return _ZERO * s2
    return np.sqrt(_ONE - s2)


@kernel
def refraction3(I, N, eta1, eta2):
    """Equation (2): the transmitted direction, in the paper's form.

    ``T = eta (I + cos_theta_i N) - N sqrt(1 - eta^2 sin^2 theta_i)`` with
    ``eta = eta1 / eta2``, ``cos_theta_i = -N.I`` and
    ``sin^2 theta_i = 1 - cos^2 theta_i``.  I and N are unit length, N on the
    incident side (``N.I <= 0``).  Algebraically the same as GLSL
    ``refract(I, N, eta1 / eta2)``: ``eta I - (eta N.I + sqrt(k)) N``.
    Returns the zero vector past the critical angle.
    """
    eta = eta1 / eta2
    ci = -dot3(N, I)
    s2 = eta * eta * (_ONE - ci * ci)
    if s2 > _ONE:
        z = _ZERO * eta
        return (z, z, z)
    ct = np.sqrt(_ONE - s2)
    return (eta * (I[0] + ci * N[0]) - ct * N[0],
            eta * (I[1] + ci * N[1]) - ct * N[1],
            eta * (I[2] + ci * N[2]) - ct * N[2])


refraction = refraction3


# ------------------------------------------------------------- Fresnel

@kernel
def fresnel_parallel_from_cosines(cos_theta_i, cos_theta_t, eta1, eta2):
    """Equation (4) as printed, from both cosines:
    ``((eta2 cos_theta_i - eta1 cos_theta_t) / (eta2 cos_theta_i + eta1 cos_theta_t))^2``.

    The reflectance for light polarised parallel to the plane of incidence
    (p-polarised).  NaN when both cosines are 0.
    """
    a = eta2 * cos_theta_i
    b = eta1 * cos_theta_t
    r = (a - b) / (a + b)
    return r * r


@kernel
def fresnel_perpendicular_from_cosines(cos_theta_i, cos_theta_t, eta1, eta2):
    """Equation (5) from both cosines, with Fresnel's pairing of indices and cosines:
    ``((eta1 cos_theta_i - eta2 cos_theta_t) / (eta1 cos_theta_i + eta2 cos_theta_t))^2``.

    The reflectance for light polarised perpendicular to the plane of
    incidence (s-polarised).  (The paper's printed (5) pairs eta1 with
    cos_theta_t, which makes it identical to (4); see the module notes.)
    NaN when both cosines are 0.
    """
    a = eta1 * cos_theta_i
    b = eta2 * cos_theta_t
    r = (a - b) / (a + b)
    return r * r


@kernel
def fresnel_parallel(cos_theta_i, eta1, eta2):
    """Equation (4), ``FR_par``, with ``cos_theta_t`` from Snell's law; 1 past the critical angle.

    ``cos_theta_i`` is clamped to [0, 1].
    """
    c = _clamp01(cos_theta_i)
    s2 = sin2_theta_t(c, eta1, eta2)
    if s2 >= _ONE:
        return _ONE + _ZERO * s2
    return fresnel_parallel_from_cosines(c, np.sqrt(_ONE - s2), eta1, eta2)


@kernel
def fresnel_perpendicular(cos_theta_i, eta1, eta2):
    """Equation (5), ``FR_perp``, with ``cos_theta_t`` from Snell's law; 1 past the critical angle.

    ``cos_theta_i`` is clamped to [0, 1].
    """
    c = _clamp01(cos_theta_i)
    s2 = sin2_theta_t(c, eta1, eta2)
    if s2 >= _ONE:
        return _ONE + _ZERO * s2
    return fresnel_perpendicular_from_cosines(c, np.sqrt(_ONE - s2), eta1, eta2)


@kernel
def fresnel_reflectance(cos_theta_i, eta1, eta2):
    """Equation (3): ``FR = 1/2 (FR_par + FR_perp)``, the reflected fraction of unpolarised light.

    In [0, 1]; ``((eta1 - eta2) / (eta1 + eta2))^2`` at normal incidence
    (``cos_theta_i = 1``), 1 at grazing incidence (``cos_theta_i = 0``) and
    past the critical angle.  ``cos_theta_i`` is clamped to [0, 1].
    """
    c = _clamp01(cos_theta_i)
    s2 = sin2_theta_t(c, eta1, eta2)
    if s2 >= _ONE:
        return _ONE + _ZERO * s2
    ct = np.sqrt(_ONE - s2)
    return _HALF * (fresnel_parallel_from_cosines(c, ct, eta1, eta2)
                    + fresnel_perpendicular_from_cosines(c, ct, eta1, eta2))


@kernel
def transmittance(cos_theta_i, eta1, eta2):
    """``1 - FR``: the transmitted (refracted) fraction of the light; 0 past the critical angle."""
    return _ONE - fresnel_reflectance(cos_theta_i, eta1, eta2)


@kernel
def schlick(cos_theta_i, eta1, eta2):
    """Schlick's approximation of FR: ``R0 + (1 - R0) (1 - cos)^5``.

    ``R0 = ((eta1 - eta2) / (eta1 + eta2))^2`` is the exact reflectance at
    normal incidence.  ``cos`` is ``cos_theta_i`` when light enters the
    denser medium (``eta1 <= eta2``) and ``cos_theta_t`` when it leaves it
    (the larger of the two angles, which keeps the approximation close to
    FR up to the critical angle); past the critical angle the result is 1.
    ``cos_theta_i`` is clamped to [0, 1].
    """
    c = _clamp01(cos_theta_i)
    r = (eta1 - eta2) / (eta1 + eta2)
    r0 = r * r
    if eta1 > eta2:
        s2 = sin2_theta_t(c, eta1, eta2)
        if s2 >= _ONE:
            return _ONE + _ZERO * s2
        c = np.sqrt(_ONE - s2)
    m = _ONE - c
    m2 = m * m
    f = r0 + (_ONE - r0) * (m2 * m2 * m)
    # r0 + (1 - r0) can round to just above 1 at grazing incidence
    return _ONE + _ZERO * f if f > _ONE else f


@kernel
def fresnel_reflectance3(I, N, eta1, eta2):
    """:func:`fresnel_reflectance` for a unit incident direction I and unit normal N."""
    return fresnel_reflectance(-dot3(N, I), eta1, eta2)


@kernel
def transmittance3(I, N, eta1, eta2):
    """:func:`transmittance` for a unit incident direction I and unit normal N."""
    return transmittance(-dot3(N, I), eta1, eta2)


@kernel
def schlick3(I, N, eta1, eta2):
    """:func:`schlick` for a unit incident direction I and unit normal N."""
    return schlick(-dot3(N, I), eta1, eta2)


# ------------------------------------------------------- NumPy array forms

def _ufunc(fn, nargs, returns=None):
    # The same construction as softgl.glsl.arrays: float32 and float64 loops
    # that call the kernel itself.
    return array_form(fn, nargs, module="softgl.optics", returns=returns)


def _weak_floats(args):
    """The arguments as arrays of one float dtype, Python numbers taking the arrays' dtype.

    float32 when every array (or NumPy scalar) argument is float32, so
    ``refraction(I32, N32, 1.0, 1.333)`` computes in float32; float64
    otherwise.
    """
    strong = [a for a in args if isinstance(a, (np.ndarray, np.generic))]
    dtype = np.float32 if strong and all(a.dtype == np.float32 for a in strong) else np.float64
    return [np.asarray(a, dtype=dtype, order="C") for a in args]


@numba.guvectorize("(n),(n)->(n)", nopython=True)
def _reflection(i, nn, out):
    out[0], out[1], out[2] = reflection3((i[0], i[1], i[2]), (nn[0], nn[1], nn[2]))


@numba.guvectorize("(n),(n),(),()->(n)", nopython=True)
def _refraction(i, nn, eta1, eta2, out):
    e1 = eta1
    e2 = eta2
    out[0], out[1], out[2] = refraction3((i[0], i[1], i[2]), (nn[0], nn[1], nn[2]), e1, e2)


@numba.guvectorize("(n),(n)->()", nopython=True)
def _incident_cosine(i, nn, out):
    out[0] = incident_cosine3((i[0], i[1], i[2]), (nn[0], nn[1], nn[2]))


def _vectors(name, *arrays):
    arrays = _weak_floats(arrays)
    for a in arrays[:2]:
        if a.shape[-1:] != (3,):
            raise ValueError(f"{name}: expected (..., 3) vectors, got shape {a.shape}")
    return arrays


def _array_reflection(I, N):
    """Equation (1) on ``(..., 3)`` arrays of incident directions and unit normals."""
    I, N = _vectors("reflection", I, N)
    out = np.empty(np.broadcast_shapes(I.shape[:-1], N.shape[:-1]) + (3,), I.dtype)
    both_precisions(_reflection, (1, 1, 1))(I, N, out)
    return out


def _array_refraction(I, N, eta1, eta2):
    """Equation (2) on ``(..., 3)`` arrays; eta1, eta2 scalars or ``(...)`` arrays."""
    I, N, eta1, eta2 = _vectors("refraction", I, N, eta1, eta2)
    loop = np.broadcast_shapes(I.shape[:-1], N.shape[:-1], eta1.shape, eta2.shape)
    out = np.empty(loop + (3,), I.dtype)
    both_precisions(_refraction, (1, 1, 0, 0, 1))(I, N, eta1, eta2, out)
    return out


def _array_incident_cosine(I, N):
    """``-N.I`` on ``(..., 3)`` arrays."""
    I, N = _vectors("incident_cosine", I, N)
    out = np.empty(np.broadcast_shapes(I.shape[:-1], N.shape[:-1]), I.dtype)
    both_precisions(_incident_cosine, (1, 1, 1))(I, N, out)
    return out


#: NumPy array forms of the kernels above.  Scalar functions are ufuncs
#: (see :func:`softgl.glsl.arrays.array_form`) and broadcast; vectors are the
#: last axis, of length 3.  Pass float32 arrays for GLSL highp results
#: (Python numbers then count as float32); each form compiles on its first
#: call.
arrays = SimpleNamespace(
    sin2_theta_t=_ufunc(sin2_theta_t, 3),
    total_internal_reflection=_ufunc(total_internal_reflection, 3, returns="boolean"),
    cos_critical_angle=_ufunc(cos_critical_angle, 2),
    cos_theta_t=_ufunc(cos_theta_t, 3),
    fresnel_parallel_from_cosines=_ufunc(fresnel_parallel_from_cosines, 4),
    fresnel_perpendicular_from_cosines=_ufunc(fresnel_perpendicular_from_cosines, 4),
    fresnel_parallel=_ufunc(fresnel_parallel, 3),
    fresnel_perpendicular=_ufunc(fresnel_perpendicular, 3),
    fresnel_reflectance=_ufunc(fresnel_reflectance, 3),
    transmittance=_ufunc(transmittance, 3),
    schlick=_ufunc(schlick, 3),
    reflection=_array_reflection,
    refraction=_array_refraction,
    incident_cosine=_array_incident_cosine,
)
