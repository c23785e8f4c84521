"""Laws of the water optics (paper section 2, eqs. 1-5) checked on softgl.optics.

Most laws are checked in float64 (the kernels called with Python floats)
where they are exact up to a few ulps of 1; the float32 checks say how
much highp rounding is allowed.
"""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from softgl import glsl, optics
from tests.strategies import (
    F32, floats32, gaussian_unit_vectors, incidences, indices_of_refraction, unit_interval32,
    unit_vectors3, vectors3,
)

AIR, WATER = 1.000293, 1.333


def _np(v):
    return np.array(v, dtype=np.float64)


def _r0(eta1, eta2):
    return ((eta1 - eta2) / (eta1 + eta2)) ** 2


def _sin(c):
    return math.sqrt(max(0.0, 1.0 - c * c))


# ------------------------------------------------------------ reflection

@given(vectors3(floats32(-1e3, 1e3)), unit_vectors3())
def test_reflection_is_glsl_reflect(I, N):
    # eq. (1) and GLSL reflect are the same formula: identical float32 results
    assert optics.reflection3(I, N) == glsl.reflect3(I, N)


@given(incidences())
def test_reflection_angle_of_incidence_equals_angle_of_reflection(inc):
    I, N, _ = inc
    R = _np(optics.reflection3(I, N))
    I, N = _np(I), _np(N)
    # float32 rounding of three-term dots and of I, N themselves: a few 1e-7
    assert np.dot(N, R) == pytest.approx(-np.dot(N, I), abs=1e-6)
    assert np.linalg.norm(R) == pytest.approx(1.0, abs=1e-6)
    # R lies in the plane of incidence
    assert abs(np.dot(np.cross(I, N), R)) <= 1e-6


# ------------------------------------------------------------ refraction

@given(incidences(), indices_of_refraction(), indices_of_refraction())
def test_refraction_obeys_snells_law(inc, eta1, eta2):
    I, N, c = inc
    s1 = _sin(c)
    # keep clear of the critical angle, where sin(theta_t) ~ 1 is ill-conditioned
    assume(eta1 / eta2 * s1 < 0.999)
    T = _np(optics.refraction3(I, N, F32(eta1), F32(eta2)))
    n = _np(N)
    assert np.linalg.norm(T) == pytest.approx(1.0, abs=2e-6)     # float32 unit inputs
    s2 = np.linalg.norm(np.cross(T, n)) / np.linalg.norm(T)
    assert eta1 * s1 == pytest.approx(eta2 * s2, abs=5e-6)     # ~ 20 ulps of 1 times eta
    assert np.dot(T, n) < 0.0                                  # it crossed the surface
    assert abs(np.dot(np.cross(_np(I), n), T)) <= 2e-6         # in the plane of incidence


@given(incidences(), indices_of_refraction(), indices_of_refraction())
def test_refraction_agrees_with_glsl_refract(inc, eta1, eta2):
    # eq. (2) is GLSL's refract(I, N, eta1/eta2) rearranged
    I, N, c = inc
    assume(abs(eta1 / eta2 * _sin(c) - 1.0) > 1e-3)             # TIR decision not borderline
    e1, e2 = F32(eta1), F32(eta2)
    ours = _np(optics.refraction3(I, N, e1, e2))
    gl = _np(glsl.refract3(I, N, e1 / e2))
    # both are float32: the two groupings of the same terms differ by a few ulps
    # of the larger term, amplified near grazing transmission by sqrt(k)
    np.testing.assert_allclose(ours, gl, atol=2e-5)


@given(incidences(), indices_of_refraction(), indices_of_refraction())
def test_refraction_float32_matches_float64(inc, eta1, eta2):
    I, N, c = inc
    assume(abs(eta1 / eta2 * _sin(c) - 1.0) > 1e-3)
    t32 = _np(optics.refraction3(I, N, F32(eta1), F32(eta2)))
    t64 = _np(optics.refraction3(tuple(map(float, I)), tuple(map(float, N)),
                                 float(F32(eta1)), float(F32(eta2))))
    np.testing.assert_allclose(t32, t64, atol=2e-5)


@given(st.data(), indices_of_refraction(), indices_of_refraction())
def test_refraction_is_zero_past_critical_angle(data, a, b):
    eta1, eta2 = max(a, b), min(a, b)
    assume(eta1 / eta2 > 1.01)
    c_crit = math.sqrt(1.0 - (eta2 / eta1) ** 2)
    I, N, c = data.draw(incidences(st.floats(0.0, c_crit * 0.99)))
    T = optics.refraction3(I, N, F32(eta1), F32(eta2))
    assert T == (0.0, 0.0, 0.0)
    assert glsl.refract3(I, N, F32(eta1) / F32(eta2)) == (0.0, 0.0, 0.0)
    assert optics.total_internal_reflection(F32(c), F32(eta1), F32(eta2))
    assert optics.cos_theta_t(c, eta1, eta2) == 0.0


@given(unit_vectors3(), indices_of_refraction(), indices_of_refraction())
def test_refraction_at_normal_incidence_goes_straight_through(N, eta1, eta2):
    I = tuple(-x for x in N)
    T = _np(optics.refraction3(I, N, F32(eta1), F32(eta2)))
    np.testing.assert_allclose(T, _np(I), atol=1e-6)


@given(incidences(), indices_of_refraction())
def test_refraction_between_equal_indices_leaves_direction_unchanged(inc, eta):
    I, N, c = inc
    T = _np(optics.refraction3(I, N, F32(eta), F32(eta)))
    # cos_theta_t = sqrt(1 - sin^2) carries the float32 rounding of 1 - c^2
    # (~1e-7) divided by 2 cos_theta_t: large near grazing incidence
    np.testing.assert_allclose(T, _np(I), atol=1e-6 + 2e-7 / max(c, 1e-3))


# --------------------------------------------------------------- Fresnel

@given(unit_interval32(), indices_of_refraction(), indices_of_refraction())
def test_fresnel_reflectance_lies_in_unit_interval(c, eta1, eta2):
    e1, e2 = F32(eta1), F32(eta2)
    for f in (optics.fresnel_reflectance, optics.fresnel_parallel,
              optics.fresnel_perpendicular, optics.schlick, optics.transmittance):
        v = f(c, e1, e2)
        assert 0.0 <= v <= 1.0, (f.__name__, v)


@given(floats32(-1e30, 1e30), indices_of_refraction(), indices_of_refraction())
def test_fresnel_clamps_cosines_outside_unit_interval(c, eta1, eta2):
    # rounding of -N.I can leave [0, 1]; the result is that of the clamped cosine
    cc = min(max(float(c), 0.0), 1.0)
    fr = optics.fresnel_reflectance
    assert fr(float(c), eta1, eta2) == fr(cc, eta1, eta2)


@given(indices_of_refraction(), indices_of_refraction())
def test_fresnel_at_normal_incidence_is_r0(eta1, eta2):
    r0 = _r0(eta1, eta2)
    assert optics.fresnel_reflectance(1.0, eta1, eta2) == pytest.approx(r0, rel=1e-12, abs=1e-15)
    assert optics.fresnel_parallel(1.0, eta1, eta2) == pytest.approx(r0, rel=1e-12, abs=1e-15)
    assert optics.fresnel_perpendicular(1.0, eta1, eta2) == pytest.approx(r0, rel=1e-12, abs=1e-15)
    assert optics.schlick(1.0, eta1, eta2) == pytest.approx(r0, rel=1e-12, abs=1e-15)
    # in float32: (eta1 - eta2) cancels, so a few ulps of the indices
    r32 = optics.fresnel_reflectance(F32(1.0), F32(eta1), F32(eta2))
    assert r32 == pytest.approx(_r0(float(F32(eta1)), float(F32(eta2))), rel=1e-5, abs=1e-12)


def test_fresnel_of_air_to_water_at_normal_incidence():
    # the familiar 2% of light reflected by a calm lake seen from straight above
    assert optics.fresnel_reflectance(1.0, AIR, WATER) == pytest.approx(0.02033, abs=1e-5)


@given(indices_of_refraction(), indices_of_refraction(), st.floats(0.0, 1e-3))
def test_fresnel_tends_to_one_at_grazing_incidence(eta1, eta2, c):
    assert optics.fresnel_reflectance(0.0, eta1, eta2) == 1.0
    fr = optics.fresnel_reflectance(c, eta1, eta2)
    ct = optics.cos_theta_t(c, eta1, eta2)
    if ct == 0.0:                     # past the critical angle: exactly 1
        assert fr == 1.0
    else:
        # 1 - FR <= 2 c (eta1/eta2 + eta2/eta1) / cos_theta_t, from eqs. (4) and (5)
        bound = 2.0 * c * (eta1 / eta2 + eta2 / eta1) / ct
        assert 1.0 - bound - 1e-12 <= fr <= 1.0


@given(unit_interval32(), indices_of_refraction(), indices_of_refraction())
def test_reflected_plus_transmitted_is_one(c, eta1, eta2):
    e1, e2 = F32(eta1), F32(eta2)
    fr = optics.fresnel_reflectance(c, e1, e2)
    tr = optics.transmittance(c, e1, e2)
    assert abs((fr + tr) - 1.0) <= 2.0 ** -23       # one float32 rounding of 1 - FR
    assert optics.fresnel_reflectance(float(c), eta1, eta2) + optics.transmittance(
        float(c), eta1, eta2) == pytest.approx(1.0, abs=1e-15)


@given(unit_interval32(), indices_of_refraction(), indices_of_refraction())
def test_fresnel_reflectance_is_mean_of_polarisations(c, eta1, eta2):
    c = float(c)
    fr = optics.fresnel_reflectance(c, eta1, eta2)
    mean = 0.5 * (optics.fresnel_parallel(c, eta1, eta2)
                  + optics.fresnel_perpendicular(c, eta1, eta2))
    assert fr == pytest.approx(mean, abs=1e-15)


@given(st.floats(0.0, 1.0), indices_of_refraction(), indices_of_refraction())
def test_fresnel_matches_the_equations_from_both_cosines(c, eta1, eta2):
    # eqs. (4) and (5) written out, with cos_theta_t from Snell's law
    s2 = (eta1 / eta2) ** 2 * (1.0 - c * c)
    assume(s2 < 1.0 and c > 0.0)
    ct = math.sqrt(1.0 - s2)
    par = ((eta2 * c - eta1 * ct) / (eta2 * c + eta1 * ct)) ** 2
    perp = ((eta1 * c - eta2 * ct) / (eta1 * c + eta2 * ct)) ** 2
    assert optics.cos_theta_t(c, eta1, eta2) == pytest.approx(ct, abs=1e-15)
    assert optics.fresnel_parallel(c, eta1, eta2) == pytest.approx(par, abs=1e-14)
    assert optics.fresnel_perpendicular(c, eta1, eta2) == pytest.approx(perp, abs=1e-14)
    assert optics.fresnel_parallel_from_cosines(c, ct, eta1, eta2) == pytest.approx(par, abs=1e-14)
    assert optics.fresnel_perpendicular_from_cosines(c, ct, eta1, eta2) == pytest.approx(
        perp, abs=1e-14)


@given(st.floats(0.0, 1.0), indices_of_refraction(), indices_of_refraction())
def test_paper_eq5_as_printed_is_eq4(c, eta1, eta2):
    # The paper prints FR_perp = ((eta1 cos2 - eta2 cos1) / (eta1 cos2 + eta2 cos1))^2,
    # which squares to eq. (4); softgl uses Fresnel's s-polarised term instead.
    s2 = (eta1 / eta2) ** 2 * (1.0 - c * c)
    assume(s2 < 1.0 and c > 0.0)
    ct = math.sqrt(1.0 - s2)
    printed5 = ((eta1 * ct - eta2 * c) / (eta1 * ct + eta2 * c)) ** 2
    assert printed5 == pytest.approx(optics.fresnel_parallel(c, eta1, eta2), abs=1e-14)


@given(indices_of_refraction(), indices_of_refraction())
def test_brewster_angle_zeroes_the_parallel_term_only(eta1, eta2):
    assume(abs(eta1 - eta2) > 1e-3)
    c_b = eta1 / math.hypot(eta1, eta2)        # tan(theta_B) = eta2 / eta1
    assert optics.fresnel_parallel(c_b, eta1, eta2) == pytest.approx(0.0, abs=1e-14)
    assert optics.fresnel_perpendicular(c_b, eta1, eta2) > 1e-8


@given(st.floats(0.0, 1.0), indices_of_refraction(), indices_of_refraction())
def test_fresnel_reflectance_is_reciprocal(c, eta1, eta2):
    # Stokes/Helmholtz: the path reversed (eta2 -> eta1 at theta_t) reflects as much
    ct = optics.cos_theta_t(c, eta1, eta2)
    assume(ct > 1e-3 and c > 1e-3)
    assert optics.fresnel_reflectance(ct, eta2, eta1) == pytest.approx(
        optics.fresnel_reflectance(c, eta1, eta2), abs=1e-9)


@given(indices_of_refraction(), indices_of_refraction(), st.floats(0.0, 1.0))
def test_snell_law_from_cosines(eta1, eta2, c):
    ct = optics.cos_theta_t(c, eta1, eta2)
    if optics.total_internal_reflection(c, eta1, eta2):
        assert ct == 0.0 and eta1 * _sin(c) > eta2
    else:
        # squared, (eta1 sin_i)^2 = (eta2 sin_t)^2 with sin^2 = 1 - cos^2: the sines
        # themselves are ill-conditioned near normal incidence (sqrt of 1 - c^2 ~ 0)
        assert eta1 ** 2 * (1.0 - c * c) == pytest.approx(eta2 ** 2 * (1.0 - ct * ct), abs=1e-14)


@given(st.data(), indices_of_refraction(), indices_of_refraction())
def test_total_internal_reflection_reflects_everything(data, a, b):
    eta1, eta2 = max(a, b), min(a, b)
    assume(eta1 / eta2 > 1.001)
    c_crit = optics.cos_critical_angle(eta1, eta2)
    assert c_crit == pytest.approx(math.sqrt(1.0 - (eta2 / eta1) ** 2), abs=1e-15)
    c = data.draw(st.floats(0.0, c_crit * (1.0 - 1e-9)))
    for f in (optics.fresnel_reflectance, optics.fresnel_parallel,
              optics.fresnel_perpendicular, optics.schlick):
        assert f(c, eta1, eta2) == 1.0, f.__name__
    assert optics.transmittance(c, eta1, eta2) == 0.0


@given(indices_of_refraction(), indices_of_refraction())
def test_fresnel_reflectance_is_continuous_at_the_critical_angle(a, b):
    eta1, eta2 = max(a, b), min(a, b)
    assume(eta1 / eta2 > 1.01)
    c_crit = optics.cos_critical_angle(eta1, eta2)
    # just inside the transmitting range, FR is already within 1e-3 of 1
    c = c_crit + 1e-9
    assert 1.0 - optics.fresnel_reflectance(c, eta1, eta2) < 1e-3


def test_schlick_is_close_to_exact_for_air_to_water():
    c = np.linspace(0.0, 1.0, 20001)
    fr = optics.arrays.fresnel_reflectance(c, AIR, WATER)
    sc = optics.arrays.schlick(c, AIR, WATER)
    # Schlick's largest error for water is ~0.059, near 84 degrees; under 0.01 up to 60 degrees
    assert np.max(np.abs(sc - fr)) < 0.06
    assert np.max(np.abs(sc - fr)[c >= 0.5]) < 0.01
    # and from below the surface (water to air, using cos_theta_t)
    fr_up = optics.arrays.fresnel_reflectance(c, WATER, AIR)
    sc_up = optics.arrays.schlick(c, WATER, AIR)
    assert np.max(np.abs(sc_up - fr_up)) < 0.06


# ------------------------------------------------------ vector and array forms

@given(incidences(), indices_of_refraction(), indices_of_refraction())
def test_vector_forms_use_cos_theta_i_of_I_and_N(inc, eta1, eta2):
    I, N, _ = inc
    e1, e2 = F32(eta1), F32(eta2)
    c = F32(optics.incident_cosine3(I, N))     # kernels return float32 values as Python floats
    assert c == -glsl.dot3(N, I)
    assert optics.fresnel_reflectance3(I, N, e1, e2) == optics.fresnel_reflectance(c, e1, e2)
    assert optics.transmittance3(I, N, e1, e2) == optics.transmittance(c, e1, e2)
    assert optics.schlick3(I, N, e1, e2) == optics.schlick(c, e1, e2)


@given(st.lists(unit_interval32(), min_size=1, max_size=40),
       indices_of_refraction(), indices_of_refraction())
def test_array_forms_match_scalar_kernels(cs, eta1, eta2):
    c = np.array(cs, dtype=F32)
    e1, e2 = F32(eta1), F32(eta2)
    for name in ("fresnel_reflectance", "fresnel_parallel", "fresnel_perpendicular",
                 "transmittance", "schlick", "cos_theta_t", "sin2_theta_t"):
        got = getattr(optics.arrays, name)(c, e1, e2)
        assert got.dtype == np.float32, name
        want = np.array([getattr(optics, name)(x, e1, e2) for x in c], dtype=F32)
        np.testing.assert_array_equal(got, want, err_msg=name)


@given(st.lists(st.tuples(gaussian_unit_vectors(3), gaussian_unit_vectors(3)), min_size=1,
                max_size=20), indices_of_refraction(), indices_of_refraction())
def test_array_refraction_and_reflection_match_tuple_kernels(pairs, eta1, eta2):
    I = np.array([p[0] for p in pairs])
    N = np.array([p[1] for p in pairs])
    e1, e2 = F32(eta1), F32(eta2)
    T = optics.arrays.refraction(I, N, e1, e2)
    R = optics.arrays.reflection(I, N)
    assert T.dtype == R.dtype == np.float32
    for k in range(len(pairs)):
        i, n = tuple(I[k]), tuple(N[k])
        np.testing.assert_array_equal(T[k], np.array(optics.refraction3(i, n, e1, e2), F32))
        np.testing.assert_array_equal(R[k], np.array(optics.reflection3(i, n), F32))
    cos = optics.arrays.incident_cosine(I, N)
    np.testing.assert_array_equal(
        cos, np.array([optics.incident_cosine3(tuple(i), tuple(n)) for i, n in zip(I, N)], F32))
