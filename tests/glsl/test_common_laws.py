"""Laws of the GLSL common functions (§8.3) on float32, scalar kernels and array forms."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from softgl import glsl
from softgl.glsl import arrays as A
from tests.strategies import F32, FLT_MAX, floats32, near_integers32, ulp32

finite32 = floats32()                       # every finite float32, edges often
moderate32 = floats32(-1e6, 1e6)


def f32_array(elements=finite32, max_side=64):
    return hnp.arrays(np.float32, st.integers(1, max_side), elements=elements)


# --------------------------------------------------------------- fract / floor

@given(finite32)
def test_fract_lies_in_unit_interval(x):
    f = glsl.fract(x)
    assert 0.0 <= f <= 1.0
    # fract(x) = x - floor(x) rounds to exactly 1.0 only for tiny negative x,
    # |x| <= 2^-25 (half an ulp of 1 below 1); GLSL's formula does the same
    if f == 1.0:
        assert -(2.0 ** -25) <= x < 0.0
    assert f == F32(x - np.floor(x))         # the spec's formula, one float32 rounding


@given(f32_array())
def test_fract_array_form_lies_in_unit_interval(x):
    f = A.fract(x)
    assert f.dtype == np.float32
    assert np.all((f >= 0) & (f <= 1))
    assert np.all((f < 1) | ((x < 0) & (x >= -(2.0 ** -25))))


@given(floats32(-2.0 ** 23, 2.0 ** 23))
def test_floor_brackets_x(x):
    fl = glsl.floor(x)
    assert fl <= x < fl + 1.0
    assert fl == math.floor(x)
    assert glsl.ceil(x) == -glsl.floor(-x)


@given(floats32(2.0 ** 23, FLT_MAX))
def test_large_floats_are_integers(x):
    # from 2^23 up every float32 is an integer: floor, ceil are the identity, fract 0
    for s in (x, -x):
        assert glsl.floor(s) == s and glsl.ceil(s) == s and glsl.fract(s) == 0.0


# ---------------------------------------------------------------------- mod

@given(moderate32, floats32(-1e4, 1e4, allow_subnormal=False, exclude_zero=True))
def test_mod_takes_the_sign_of_y(x, y):
    assume(abs(float(x) / float(y)) < 2.0 ** 20)      # floor(x/y) still has fraction bits
    m = glsl.mod(x, y)
    # the result is x - y*floor(x/y), in [0, y) for y > 0 and (y, 0] for y < 0;
    # float32 rounding may land it on y itself or ulps outside, so allow an ulp of x
    tol = 2.0 * float(ulp32(x)) + 2.0 * float(ulp32(y))
    if y > 0:
        assert -tol <= m <= y + tol
    else:
        assert y - tol <= m <= tol
    # and x - m is a multiple of y (to the rounding of the product)
    q = (float(x) - m) / float(y)
    assert abs(q - round(q)) * abs(float(y)) <= 4.0 * float(ulp32(x)) + 4.0 * float(ulp32(y))


def test_mod_of_negatives_follows_floor_not_truncation():
    # mod(x, y) = x - y floor(x / y), unlike C's fmod (which truncates)
    cases = [(-1.0, 3.0, 2.0), (1.0, -3.0, -2.0), (-1.0, -3.0, -1.0), (-0.5, 1.0, 0.5),
             (-7.5, 2.0, 0.5), (7.5, -2.0, -0.5), (-3.0, 3.0, 0.0), (5.25, 1.0, 0.25)]
    for x, y, want in cases:
        assert glsl.mod(F32(x), F32(y)) == want, (x, y)
    assert math.fmod(-1.0, 3.0) == -1.0   # the C convention, for contrast


@given(f32_array(moderate32), floats32(0.25, 100.0))
def test_mod_array_form_matches_formula(x, y):
    # against the formula in float64 on the float32 inputs: the float32 results
    # differ by the rounding of the final subtraction (an ulp or two of x), and
    # by y where x / y is within rounding of an integer (floor may go either way)
    m = A.mod(x, y)
    assert m.dtype == np.float32
    xd, yd = x.astype(np.float64), float(y)
    q = xd / yd
    want = xd - yd * np.floor(q)
    d = np.abs(m - want)
    tol = 4 * ulp32(x) + 4 * ulp32(y)
    near_integer = np.abs(q - np.round(q)) <= 4 * ulp32(q)
    ok = (d <= tol) | (near_integer & (np.abs(d - yd) <= tol))
    assert np.all(ok)


# -------------------------------------------------------------- mix / clamp

@given(floats32(-1e30, 1e30), floats32(-1e30, 1e30))
def test_mix_hits_the_end_points(x, y):
    assert glsl.mix(x, y, F32(0.0)) == x
    assert glsl.mix(x, y, F32(1.0)) == y


@given(floats32(-1e30, 1e30), floats32(0.0, 1.0))
def test_mix_of_equal_values_is_that_value(x, a):
    # x (1 - a) + x a: two products and a sum, each rounded: within 2 ulps of x
    assert abs(glsl.mix(x, x, a) - float(x)) <= 2.0 * float(ulp32(x))


@given(floats32(-1e6, 1e6), floats32(-1e6, 1e6), floats32(0.0, 1.0))
def test_mix_stays_between_its_end_points(x, y, a):
    lo, hi = min(x, y), max(x, y)
    m = glsl.mix(x, y, a)
    tol = 2.0 * float(ulp32(max(abs(x), abs(y))))   # roundings of the two products
    assert lo - tol <= m <= hi + tol


@given(finite32, moderate32, moderate32)
def test_clamp_identities(x, a, b):
    lo, hi = min(a, b), max(a, b)
    c = glsl.clamp(x, lo, hi)
    assert lo <= c <= hi
    if lo <= x <= hi:
        assert c == x
    assert c == glsl.min(F32(glsl.max(x, lo)), hi)      # the spec's definition
    assert glsl.clamp(F32(c), lo, hi) == c               # idempotent


@given(finite32, finite32)
def test_min_max_pick_their_arguments(x, y):
    lo, hi = glsl.min(x, y), glsl.max(x, y)
    assert lo <= hi
    assert {float(lo), float(hi)} == {float(x), float(y)}


# --------------------------------------------------------- step / smoothstep

@given(finite32, finite32)
def test_step_is_the_indicator_of_x_at_least_edge(edge, x):
    assert glsl.step(edge, x) == (0.0 if x < edge else 1.0)


@st.composite
def _edges(draw):
    e0 = draw(floats32(-1e4, 1e4))
    width = draw(st.one_of(st.sampled_from([1e-3, 1.0, 2.0, 1e3]), st.floats(1e-3, 1e4)))
    e1 = F32(float(e0) + width)
    assume(e1 > e0)
    return e0, e1


@given(_edges(), floats32(-1e5, 1e5))
def test_smoothstep_end_values(edges, x):
    e0, e1 = edges
    s = glsl.smoothstep(e0, e1, x)
    assert 0.0 <= s <= 1.0
    if x <= e0:
        assert s == 0.0
    if x >= e1:
        assert s == 1.0
    assert glsl.smoothstep(e0, e1, e0) == 0.0 and glsl.smoothstep(e0, e1, e1) == 1.0


@given(_edges(), floats32(-1e5, 1e5), floats32(-1e5, 1e5))
def test_smoothstep_is_monotone(edges, x1, x2):
    e0, e1 = edges
    lo, hi = min(x1, x2), max(x1, x2)
    # t^2 (3 - 2t) is increasing, but its float32 evaluation may step back by
    # a rounding: allow 4 ulps of 1
    assert glsl.smoothstep(e0, e1, lo) <= glsl.smoothstep(e0, e1, hi) + 4 * 2.0 ** -24


@given(_edges(), st.floats(0.0, 1.0))
def test_smoothstep_is_the_hermite_cubic(edges, t):
    e0, e1 = edges
    x = F32(float(e0) + t * (float(e1) - float(e0)))
    tt = (float(x) - float(e0)) / (float(e1) - float(e0))
    tt = min(max(tt, 0.0), 1.0)
    # float32 rounding of t (subtraction and division, relative to t) and of
    # the cubic: a few ulps of 1
    assert glsl.smoothstep(e0, e1, x) == pytest.approx(tt * tt * (3 - 2 * tt), abs=1e-6)


# ----------------------------------------------------------------- abs / sign

@given(finite32)
def test_abs_and_sign_recompose_x(x):
    assert glsl.abs(x) >= 0.0
    assert glsl.sign(x) * glsl.abs(x) == x
    assert glsl.sign(x) in (-1.0, 0.0, 1.0)


@given(near_integers32())
def test_near_integers_floor_to_the_integer_below(x):
    assert glsl.floor(x) == math.floor(float(x))
    assert glsl.fract(x) == F32(float(x) - math.floor(float(x)))


# ----------------------------------------------------- array forms' precision

def test_array_forms_stay_float32_after_a_float64_call():
    # A lazily compiled ufunc or gufunc serves float32 inputs from a float64 loop
    # compiled earlier (casting in and out), which would silently leave highp.
    # The array forms compile float32 first: results equal the float32 kernels.
    rng = np.random.default_rng(3)
    x64 = rng.uniform(-4, 4, 16)
    v64 = rng.standard_normal((16, 3))
    n64 = v64 / np.linalg.norm(v64, axis=1, keepdims=True)
    x, v, n = x64.astype(F32), v64.astype(F32), n64.astype(F32)
    A.sin(x64), A.mix(x64, x64, 0.25), A.normalize(v64), A.reflect(v64, n64)
    A.refract(n64, n64, 0.75), A.mat_mul_vec(np.eye(3), v64)

    assert A.sin(x).dtype == np.float32
    np.testing.assert_array_equal(A.sin(x), [glsl.sin(a) for a in x])
    mixed = A.mix(x, x[::-1], 0.25)                      # a Python float counts as float32
    assert mixed.dtype == np.float32
    np.testing.assert_array_equal(mixed, [glsl.mix(a, b, F32(0.25)) for a, b in zip(x, x[::-1])])
    np.testing.assert_array_equal(A.normalize(v), [glsl.normalize3(tuple(a)) for a in v])
    np.testing.assert_array_equal(A.reflect(v, n), [glsl.reflect3(tuple(a), tuple(b))
                                                    for a, b in zip(v, n)])
    np.testing.assert_array_equal(A.refract(v, n, F32(0.75)),
                                  [glsl.refract3(tuple(a), tuple(b), F32(0.75))
                                   for a, b in zip(v, n)])
    m = rng.standard_normal((16, 3, 3)).astype(F32)
    np.testing.assert_array_equal(A.mat_mul_vec(m, v), [glsl.mat3_mul_vec3(tuple(a.ravel()), tuple(b))
                                                        for a, b in zip(m, v)])
