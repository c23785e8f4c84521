"""Accuracy of softgl.glsl.fastmath against NumPy's float64 functions.

Table-driven: random inputs over each function's stated range plus edge
values, the error measured in float32 ulps of the true result (or as an
absolute error where the docstring states one), and the bound asserted is
the one fastmath's docstring promises.  A last test checks that a loop
calling the polynomials really compiles to SIMD code, since that is their
whole point.
"""

import re

import numba
import numpy as np
import pytest
from hypothesis import given, strategies as st

from softgl._jit import kernel
from softgl.glsl import fastmath as fm


@kernel
def _apply1(which, x, out):
    for i in range(x.shape[0]):
        if which == 0:
            out[i] = fm.exp2(x[i])
        elif which == 1:
            out[i] = fm.log2(x[i])
        elif which == 2:
            out[i] = fm.sin(x[i])
        elif which == 3:
            out[i] = fm.cos(x[i])
        else:
            out[i] = fm.exp(x[i])


@kernel
def _apply_pow(x, y, out):
    for i in range(x.shape[0]):
        out[i] = fm.pow(x[i], y[i])


_WHICH = {"exp2": 0, "log2": 1, "sin": 2, "cos": 3, "exp": 4}


def fast(name, x):
    x = np.ascontiguousarray(x, np.float32)
    out = np.empty_like(x)
    _apply1(_WHICH[name], x, out)
    return out


def fast_pow(x, y):
    x = np.ascontiguousarray(x, np.float32)
    y = np.ascontiguousarray(y, np.float32)
    out = np.empty_like(x)
    _apply_pow(x, y, out)
    return out


def ulp_error(got, exact):
    """|got - exact| in units of the float32 spacing at the exact value."""
    spacing = np.spacing(np.abs(exact).astype(np.float32)).astype(np.float64)
    return np.abs(got.astype(np.float64) - exact) / spacing


RNG = np.random.default_rng(7)


def _uniform(lo, hi, n=100_000):
    return RNG.uniform(lo, hi, n).astype(np.float32)


def _log_uniform(lo, hi, n=100_000):
    return np.exp(RNG.uniform(np.log(lo), np.log(hi), n)).astype(np.float32)


# ---------------------------------------------------------------- accuracy
# (function, inputs, float64 reference, measure, bound)
CASES = [
    ("exp2", _uniform(-126.0, 127.99), np.exp2, "ulp", 2.0),
    ("exp2", _uniform(-1.0, 1.0), np.exp2, "ulp", 2.0),
    # exp(x) = exp2(x log2 e): exp2's 2 ulp plus the rounding of the product,
    # which grows with |x|; GLSL's own bound is 3 + 2|x| ulp.
    ("exp", _uniform(-1.0, 1.0), np.exp, "ulp", 3.0 + 2.0),
    ("exp", _uniform(-20.0, 0.0), np.exp, "ulp", 3.0 + 2.0 * 20.0),
    ("log2", _log_uniform(0.5, 2.0), np.log2, "abs", 2.0 ** -22),
    ("log2", _log_uniform(1.2e-38, 0.5), np.log2, "ulp", 2.0),
    ("log2", _log_uniform(2.0, 3.0e38), np.log2, "ulp", 2.0),
    ("sin", _uniform(-np.pi, np.pi), np.sin, "abs", 2.0 ** -23),
    ("cos", _uniform(-np.pi, np.pi), np.cos, "abs", 2.0 ** -23),
    ("sin", _uniform(-8192.0, 8192.0), np.sin, "abs", 2.0 ** -23),
    ("cos", _uniform(-8192.0, 8192.0), np.cos, "abs", 2.0 ** -23),
]


@pytest.mark.parametrize("name, x, ref, measure, bound", CASES,
                         ids=[f"{c[0]}[{c[1].min():.3g},{c[1].max():.3g}]" for c in CASES])
def test_accuracy_within_documented_bound(name, x, ref, measure, bound):
    got = fast(name, x)
    exact = ref(x.astype(np.float64))
    err = ulp_error(got, exact) if measure == "ulp" else np.abs(got - exact)
    worst = int(np.argmax(err))
    print(f"{name}: max {measure} error {err.max():.3g} at x = {x[worst]!r} (bound {bound:.3g})")
    assert err.max() <= bound


def test_pow_is_exp2_of_y_log2_x():
    x = _log_uniform(1e-3, 1e3)
    y = _uniform(-4.0, 4.0)
    got = fast_pow(x, y)
    x64, y64 = x.astype(np.float64), y.astype(np.float64)
    exact = x64 ** y64
    # GLSL's bound: pow inherits exp2's error (2 ulp) plus the error d of
    # the exponent z = y * log2(x): |y| times log2's error (2^-22 absolute,
    # or 2 ulp of |log2 x|) plus z's own rounding.  An absolute error d in
    # the exponent is a relative error ln(2) * d in the result.
    log2x = np.log2(x64)
    d = np.abs(y64) * np.maximum(2.0 ** -22, np.abs(log2x) * 2.0 ** -22) \
        + np.abs(y64 * log2x) * 2.0 ** -24
    allowed = 2.0 + np.log(2.0) * d / 2.0 ** -23 + 1.0
    err = ulp_error(got, exact)
    print(f"pow: max ulp error {err.max():.3g}, worst ratio to bound {np.max(err / allowed):.3g}")
    assert np.all(err <= allowed)


# ---------------------------------------------------------------- edge values
def test_exp2_edges():
    x = np.array([0.0, -0.0, 1.0, -1.0, 10.0, -126.0, -126.5, -1000.0, 127.0, 127.9,
                  128.0, 1000.0, np.inf, -np.inf, np.nan], np.float32)
    got = fast("exp2", x)
    assert got[0] == 1.0 and got[1] == 1.0 and got[2] == 2.0 and got[3] == 0.5
    assert got[4] == 1024.0
    assert got[5] == np.float32(2.0 ** -126)
    assert got[6] == 0.0 and got[7] == 0.0              # flushed, not denormal
    assert got[8] == np.float32(2.0 ** 127)
    assert np.isfinite(got[9]) and ulp_error(got[9:10], np.exp2(np.float64(x[9])))[0] <= 2
    assert got[10] == np.inf and got[11] == np.inf and got[12] == np.inf
    assert got[13] == 0.0
    assert np.isnan(got[14])


def test_log2_edges():
    x = np.array([1.0, 2.0, 0.5, 1024.0, 0.0, -0.0, 1e-40, -1.0, -np.inf, np.inf, np.nan,
                  np.float32(2.0 ** -126), np.float32(3.4e38)], np.float32)
    got = fast("log2", x)
    assert list(got[:4]) == [0.0, 1.0, -1.0, 10.0]      # exact at powers of two
    assert got[4] == -np.inf and got[5] == -np.inf and got[6] == -np.inf
    assert np.isnan(got[7]) and np.isnan(got[8])
    assert got[9] == np.inf
    assert np.isnan(got[10])
    assert got[11] == -126.0
    assert abs(got[12] - np.log2(3.4e38)) < 1e-5


def test_pow_edges():
    x = np.array([0.0, 0.0, 1.0, 2.0, 4.0, -1.0, 9.0], np.float32)
    y = np.array([1.3, 2.0, 7.0, 10.0, 0.5, 2.0, 1.5], np.float32)
    got = fast_pow(x, y)
    assert got[0] == 0.0 and got[1] == 0.0
    assert got[2] == 1.0
    assert abs(got[3] - 1024.0) <= 1024.0 * 2.0 ** -21
    assert abs(got[4] - 2.0) <= 2.0 ** -21
    assert np.isnan(got[5])                            # x < 0: NaN (GLSL undefined)
    assert abs(got[6] - 27.0) <= 27.0 * 2.0 ** -21


def test_sin_cos_edges():
    x = np.array([0.0, -0.0, np.pi / 2, np.pi, -np.pi / 2, 1e-30, np.inf, -np.inf, np.nan],
                 np.float32)
    s, c = fast("sin", x), fast("cos", x)
    assert s[0] == 0.0 and c[0] == 1.0 and c[1] == 1.0
    assert abs(s[2] - 1.0) < 1e-7 and abs(c[3] + 1.0) < 1e-7 and abs(s[4] + 1.0) < 1e-7
    assert s[5] == np.float32(1e-30)
    assert np.all(np.isnan(s[6:])) and np.all(np.isnan(c[6:]))


def test_sin_cos_stay_bounded_far_out_of_range():
    x = _log_uniform(1e4, 1e30, 10_000) * np.sign(RNG.standard_normal(10_000)).astype(np.float32)
    for name in ("sin", "cos"):
        got = fast(name, x)
        assert np.all(np.abs(got) <= 1.0 + 1e-6)


# ---------------------------------------------------------------- laws
@given(st.floats(-8000.0, 8000.0, width=32))
def test_sin_squared_plus_cos_squared_is_one(x):
    xs = np.array([x], np.float32)
    s, c = fast("sin", xs)[0], fast("cos", xs)[0]
    assert abs(float(s) ** 2 + float(c) ** 2 - 1.0) < 5e-7


@given(st.floats(float(np.float32(1.2e-38)), float(np.float32(3e38)), width=32))
def test_exp2_inverts_log2(x):
    xs = np.array([x], np.float32)
    back = fast("exp2", fast("log2", xs))[0]
    # log2's absolute error (relative ~2^-23 of |log2 x| <= 128) becomes a
    # relative error of ln 2 times that in exp2's result
    assert abs(float(back) / float(x) - 1.0) < 2e-5


@given(st.floats(-120.0, 120.0, width=32), st.integers(-5, 5))
def test_exp2_of_x_plus_integer_scales_by_power_of_two(x, n):
    a = fast("exp2", np.array([x], np.float32))[0]
    b = fast("exp2", np.array([x + n], np.float32))[0]
    if float(np.float32(x + n)) == x + n and -126 < x + n < 127:   # x + n exact
        # the same fraction f goes through the same polynomial: only the
        # power-of-two scale differs (up to a rounding of x + 0.5)
        assert abs(float(b) / (float(a) * 2.0 ** n) - 1.0) <= 2 * 2.0 ** -23


# ---------------------------------------------------------------- SIMD
def _fresh_asm(fn, *args):
    """Assembly of ``fn`` compiled now (not loaded from the disk cache)."""
    opts = {k: v for k, v in fn.targetoptions.items() if k not in ("cache", "nopython")}
    fresh = numba.njit(**opts)(fn.py_func)
    fresh(*args)
    return fresh.inspect_asm(fresh.signatures[0])


@pytest.mark.skipif(numba.config.DISABLE_JIT or numba.config.BOUNDSCHECK,
                    reason="needs the JIT without bounds checks")
def test_a_loop_over_the_polynomials_is_vectorised():
    x = np.linspace(0.1, 4.0, 64, dtype=np.float32)
    asm = _fresh_asm(_apply_pow, x, x, np.empty_like(x))
    # packed float32 arithmetic on 256- or 512-bit registers; the same loop
    # over softgl.glsl.pow (a libm call) has none
    packed = re.findall(r"\bv(?:fmadd\d+|mul|add|sub)ps\s+%[yz]mm", asm)
    assert len(packed) >= 10, "pow loop did not vectorise"


@kernel
def _apply_fma(a, b, c, out):
    for i in range(a.shape[0]):
        out[i] = fm.fma(a[i], b[i], c[i])


_finite32 = st.floats(-2.0 ** 60, 2.0 ** 60, width=32, allow_subnormal=False)


@given(st.lists(st.tuples(_finite32, _finite32, _finite32), min_size=1, max_size=64))
def test_fma_rounds_once(triples):
    # GLSL fma: a * b + c with one rounding.  The exact value (fractions)
    # must be at least as close to the result as to either neighbour, both
    # in the SIMD loop body and in its scalar remainder.
    from fractions import Fraction

    a, b, c = (np.array(col, np.float32) for col in zip(*triples))
    out = np.empty_like(a)
    _apply_fma(a, b, c, out)
    for ai, bi, ci, r in zip(a, b, c, out):
        exact = Fraction(float(ai)) * Fraction(float(bi)) + Fraction(float(ci))
        err = abs(Fraction(float(r)) - exact)
        for nb in (np.nextafter(r, np.float32(-np.inf)), np.nextafter(r, np.float32(np.inf))):
            if np.isfinite(nb):
                assert err <= abs(Fraction(float(nb)) - exact)


def test_fma_is_not_the_twice_rounded_sum():
    # 1 + 2^-12 squared minus (1 + 2^-11): the product's last bit 2^-24 is
    # lost by a separate multiply, kept by fma.
    x = np.float32(1 + 2 ** -12)
    out = np.empty(1, np.float32)
    _apply_fma(np.array([x]), np.array([x]), np.array([-(1 + 2 ** -11)], np.float32), out)
    assert out[0] == np.float32(2 ** -24)
    assert x * x - np.float32(1 + 2 ** -11) == 0.0
