"""Laws of GLSL matrices (§5.4 construction, §5.10 products) on flat column-major tuples."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from softgl import glsl
from softgl.glsl import arrays as A
from tests.strategies import F32, floats32, matrices

CONSTRUCT = {2: glsl.mat2, 3: glsl.mat3, 4: glsl.mat4}
MUL_VEC = {2: glsl.mat2_mul_vec2, 3: glsl.mat3_mul_vec3, 4: glsl.mat4_mul_vec4}
VEC_MUL = {2: glsl.vec2_mul_mat2, 3: glsl.vec3_mul_mat3, 4: glsl.vec4_mul_mat4}
MUL_MAT = {2: glsl.mat2_mul_mat2, 3: glsl.mat3_mul_mat3, 4: glsl.mat4_mul_mat4}
TRANSPOSE = {2: glsl.transpose2, 3: glsl.transpose3, 4: glsl.transpose4}

widths = st.sampled_from([2, 3, 4])
elements = floats32(-1e3, 1e3)


def _f32(t):
    # kernels return float32 components boxed as Python floats; passing those
    # back into a kernel would compile its float64 specialisation
    return tuple(F32(x) for x in t)


def _vec(data, n):
    return tuple(data.draw(st.lists(elements, min_size=n, max_size=n)))


def _mat(data, n):
    # a flat column-major tuple, as GLSL's matN(...) takes its arguments
    return tuple(data.draw(st.lists(elements, min_size=n * n, max_size=n * n)))


def _rows_cols(m, n):
    """The maths matrix M[r, c] of a flat column-major tuple: element m[c * n + r]."""
    return np.array(m, dtype=np.float64).reshape(n, n).T


def _tol(M, v):
    # float32 products and sums of n terms: n ulps of the sum of |terms|
    n = len(v)
    return n * 2.0 ** -23 * (np.abs(M) @ np.abs(np.asarray(v, np.float64))) + 1e-38


@given(widths, st.data())
def test_matrix_constructor_is_column_major(n, data):
    args = _mat(data, n)
    m = CONSTRUCT[n](*args)
    assert m == args
    # matN(...) fills column 0 first: m * e_c is column c, the arguments c*n .. c*n+n-1
    for c in range(n):
        e = tuple(F32(1.0 if k == c else 0.0) for k in range(n))
        assert MUL_VEC[n](m, e) == args[c * n:(c + 1) * n]


def test_mat2_layout_spelled_out():
    # mat2(a, b, c, d) = | a c |
    #                    | b d |
    m = glsl.mat2(F32(1), F32(2), F32(3), F32(4))
    assert glsl.mat2_mul_vec2(m, (F32(1), F32(0))) == (1.0, 2.0)     # first column
    assert glsl.mat2_mul_vec2(m, (F32(0), F32(1))) == (3.0, 4.0)     # second column
    assert glsl.vec2_mul_mat2((F32(1), F32(0)), m) == (1.0, 3.0)     # first row
    assert glsl.vec2_mul_mat2((F32(0), F32(1)), m) == (2.0, 4.0)     # second row


@given(widths, st.data())
def test_mat_mul_vec_matches_float64(n, data):
    m, v = _mat(data, n), _vec(data, n)
    M = _rows_cols(m, n)
    got = np.array(MUL_VEC[n](m, v))
    assert np.all(np.abs(got - M @ np.array(v, np.float64)) <= _tol(M, v))


@given(widths, st.data())
def test_vec_mul_mat_is_transpose_mul_vec(n, data):
    m, v = _mat(data, n), _vec(data, n)
    left = VEC_MUL[n](v, m)
    right = MUL_VEC[n](_f32(TRANSPOSE[n](m)), v)
    # the same products summed in the same order: equal to the last bit
    assert left == right
    M = _rows_cols(m, n)
    assert np.all(np.abs(np.array(left) - M.T @ np.array(v, np.float64)) <= _tol(M.T, v))


@given(widths, st.data())
def test_mat_mul_mat_columns_are_mat_mul_vec(n, data):
    a, b = _mat(data, n), _mat(data, n)
    ab = MUL_MAT[n](a, b)
    for c in range(n):
        assert ab[c * n:(c + 1) * n] == MUL_VEC[n](a, b[c * n:(c + 1) * n])


@given(widths, st.data())
def test_transpose_is_an_involution_and_reverses_products(n, data):
    a, b = _mat(data, n), _mat(data, n)
    t = TRANSPOSE[n]
    assert t(_f32(t(a))) == a
    lhs = _rows_cols(t(_f32(MUL_MAT[n](a, b))), n)
    rhs = _rows_cols(MUL_MAT[n](_f32(t(b)), _f32(t(a))), n)
    A_, B_ = _rows_cols(a, n), _rows_cols(b, n)
    tol = 2 * n * 2.0 ** -23 * (np.abs(A_) @ np.abs(B_)).T + 1e-38
    assert np.all(np.abs(lhs - rhs) <= tol)


@given(widths, st.data())
def test_array_forms_index_matrices_column_first(n, data):
    m = data.draw(matrices(n, elements))            # m[c, r] like GLSL's m[c][r]
    v = np.array(_vec(data, n), dtype=F32)
    flat = tuple(m.reshape(-1))                     # column-major flat tuple
    mv = A.mat_mul_vec(m, v)
    vm = A.vec_mul_mat(v, m)
    assert mv.dtype == vm.dtype == np.float32
    np.testing.assert_array_equal(mv, np.array(MUL_VEC[n](flat, tuple(v)), F32))
    np.testing.assert_array_equal(vm, np.array(VEC_MUL[n](tuple(v), flat), F32))
    b = data.draw(matrices(n, elements))
    mm = A.mat_mul_mat(m, b)
    np.testing.assert_array_equal(mm.reshape(-1),
                                  np.array(MUL_MAT[n](flat, tuple(b.reshape(-1))), F32))
    # m * v = sum over columns c of v[c] * m[c]
    M = m.astype(np.float64).T
    np.testing.assert_allclose(mv, M @ v.astype(np.float64), rtol=0,
                               atol=float(np.max(_tol(M, v))))


def test_array_forms_broadcast_over_leading_axes():
    rng = np.random.default_rng(7)
    m = rng.standard_normal((5, 1, 3, 3)).astype(F32)
    v = rng.standard_normal((4, 3)).astype(F32)
    out = A.mat_mul_vec(m, v)
    assert out.shape == (5, 4, 3)
    want = np.einsum("abcr,bc->abr", m.astype(np.float64), v.astype(np.float64))
    np.testing.assert_allclose(out, want, rtol=1e-5, atol=1e-5)
