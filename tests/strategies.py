"""Shared hypothesis strategies for the GLSL and optics property tests.

Scalars are ``np.float32`` (GLSL highp) and reach the edges on purpose:
signed zeros, subnormals, the smallest and largest normals, values a few
ulps either side of integers and of 1, and huge magnitudes.  Unit vectors
are built constructively (from spherical angles, or by normalising a
Gaussian sample), never by rejecting draws, so every example is used.
"""

import math

import numpy as np
from hypothesis import strategies as st

F32 = np.float32
FLT_TRUE_MIN = float(np.finfo(np.float32).smallest_subnormal)   # 2^-149
FLT_MIN = float(np.finfo(np.float32).tiny)                      # 2^-126, smallest normal
FLT_MAX = float(np.finfo(np.float32).max)
EPS32 = float(np.finfo(np.float32).eps)                         # 2^-23

_POSITIVE_EDGES = [
    0.0, FLT_TRUE_MIN, 1e-40, float(np.nextafter(F32(FLT_MIN), F32(0))), FLT_MIN,
    1e-30, 1e-10, 2.0 ** -25, 2.0 ** -24, 1e-6,
    0.5, float(np.nextafter(F32(0.5), F32(0))), float(np.nextafter(F32(0.5), F32(1))),
    1.0, 1.0 - 2.0 ** -24, 1.0 + EPS32, 1.5, 2.0, 2.5, 3.0,
    float(np.nextafter(F32(3.0), F32(0))), float(np.nextafter(F32(3.0), F32(4))),
    math.pi, 10.0, 1e6, 2.0 ** 23 - 0.5, 2.0 ** 23, 2.0 ** 24, 1e10, 1e30, FLT_MAX,
]
#: Finite float32 edge values, both signs (``-0.0`` and ``0.0`` both present).
EDGE_FLOATS32 = sorted({F32(s * v).tobytes(): F32(s * v)
                        for v in _POSITIVE_EDGES for s in (1.0, -1.0)}.values(), key=float)


def _in(lo, hi, v):
    return (lo is None or v >= lo) and (hi is None or v <= hi)


def floats32(min_value=None, max_value=None, *, allow_subnormal=True, allow_infinity=False,
             exclude_zero=False):
    """``np.float32`` values in [min_value, max_value], edge values drawn often.

    About a third of the draws come from :data:`EDGE_FLOATS32` (those in
    range), a third are a few ulps from an integer in range, the rest are
    hypothesis' own float32 draws (which also favour boundaries).  NaN is
    never drawn; infinities only with ``allow_infinity``.
    """
    lo = None if min_value is None else float(F32(min_value))
    hi = None if max_value is None else float(F32(max_value))

    def keep(v):
        v = float(v)
        if exclude_zero and v == 0:
            return False
        if not allow_subnormal and v != 0 and abs(v) < FLT_MIN:
            return False
        return _in(lo, hi, v)

    parts = []
    edges = [e for e in EDGE_FLOATS32 if keep(e)]
    if edges:
        parts.append(st.sampled_from(edges))
    k_lo = -1000 if lo is None else max(-1000, math.ceil(lo))
    k_hi = 1000 if hi is None else min(1000, math.floor(hi))
    if k_lo <= k_hi:
        # the few draws that step outside [lo, hi] (or onto an excluded 0) are dropped
        parts.append(near_integers32(k_lo, k_hi).filter(keep))
    reaches_subnormals = (lo is None or lo < FLT_MIN) and (hi is None or hi > -FLT_MIN)
    base = st.floats(lo, hi, width=32, allow_nan=False, allow_infinity=allow_infinity,
                     allow_subnormal=allow_subnormal and reaches_subnormals).map(F32)
    parts.append(base.filter(keep) if exclude_zero else base)
    return st.one_of(*parts)


def near_integers32(lo=-1000, hi=1000, max_ulps=3):
    """float32 values within ``max_ulps`` ulps of an integer in [lo, hi]."""
    def build(args):
        k, steps = args
        v = F32(k)
        direction = F32(np.inf) if steps > 0 else F32(-np.inf)
        for _ in range(abs(steps)):
            v = np.nextafter(v, direction)
        return F32(v)
    return st.tuples(st.integers(lo, hi), st.integers(-max_ulps, max_ulps)).map(build)


def unit_interval32():
    """float32 values in [0, 1], with 0, 1 and their neighbours drawn often."""
    edges = [F32(0.0), F32(FLT_TRUE_MIN), F32(1e-6), F32(0.5), F32(1.0 - 2.0 ** -24), F32(1.0)]
    return st.one_of(st.sampled_from(edges),
                     st.floats(0.0, 1.0, width=32, allow_subnormal=True).map(F32))


def _spherical(cos_polar, azimuth):
    s = math.sqrt(max(0.0, 1.0 - cos_polar * cos_polar))
    return (s * math.cos(azimuth), s * math.sin(azimuth), cos_polar)


def unit_vectors3():
    """Unit vec3 tuples of ``np.float32``, uniform on the sphere (cos polar angle uniform).

    Built in float64 from two angles, normalised, then rounded to float32,
    so the length is 1 to within float32 rounding.  The six axis directions
    are drawn often.
    """
    axes = [tuple(F32(c) for c in a) for a in
            ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))]

    def build(args):
        v = np.array(_spherical(*args))
        v /= np.linalg.norm(v)
        return tuple(F32(c) for c in v)
    angles = st.tuples(st.floats(-1.0, 1.0), st.floats(0.0, 2.0 * math.pi))
    return st.one_of(st.sampled_from(axes), angles.map(build))


def gaussian_unit_vectors(n):
    """Unit vectors of width n as (n,) float32 arrays: a normalised Gaussian sample.

    The Gaussian comes from a seeded generator, so the direction is
    uniform on the sphere in any dimension (a zero sample has probability 0).
    """
    def build(seed):
        g = np.random.default_rng(seed).standard_normal(n)
        return (g / np.linalg.norm(g)).astype(F32)
    return st.integers(0, 2 ** 63 - 1).map(build)


def vectors3(elements=None):
    """vec3 tuples of ``np.float32`` with independent components."""
    e = elements if elements is not None else floats32(-1e6, 1e6)
    return st.tuples(e, e, e)


def indices_of_refraction():
    """Indices of refraction in [1, 2.5]: vacuum, air, water, ice, glass, diamond and between."""
    named = [1.0, 1.000293, 1.31, 1.333, 1.5, 2.42]
    return st.one_of(st.sampled_from(named), st.floats(1.0, 2.5))


def _orthonormal_tangents(n):
    # Two unit vectors perpendicular to n and to each other (float64).
    a = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    return t1, t2


def incidences(cos_theta_i=None):
    """``(I, N, cos_theta_i)``: a unit normal N and a unit incident direction I at a chosen angle.

    N is uniform on the sphere; I points towards the surface
    (``-N.I = cos_theta_i``), at an azimuth uniform about N.  I and N are
    float32 tuples; ``cos_theta_i`` is the float64 value they were built
    from.
    """
    cos_s = cos_theta_i if cos_theta_i is not None else st.floats(0.0, 1.0)

    def build(args):
        nc, naz, c, psi = args
        n = np.array(_spherical(nc, naz))
        n /= np.linalg.norm(n)
        t1, t2 = _orthonormal_tangents(n)
        t = math.cos(psi) * t1 + math.sin(psi) * t2
        s = math.sqrt(max(0.0, 1.0 - c * c))
        i = -c * n + s * t
        i /= np.linalg.norm(i)
        return (tuple(F32(x) for x in i), tuple(F32(x) for x in n), c)
    return st.tuples(st.floats(-1.0, 1.0), st.floats(0.0, 2.0 * math.pi), cos_s,
                     st.floats(0.0, 2.0 * math.pi)).map(build)


def matrices(n, elements=None):
    """``(n, n)`` float32 arrays indexed ``[column, row]`` (GLSL's ``m[c][r]``)."""
    e = elements if elements is not None else floats32(-1e3, 1e3)
    return st.lists(e, min_size=n * n, max_size=n * n).map(
        lambda xs: np.array(xs, dtype=F32).reshape(n, n))


def ulp32(x):
    """The spacing of float32 numbers at |x| (2^-149 at 0), as float64."""
    return np.spacing(np.abs(np.asarray(x, dtype=F32))).astype(np.float64)
