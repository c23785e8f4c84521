"""Conformance of softgl's int, uint and bool operations and §8.7 relational functions.

Every operator (``+ - * / % << >> & | ^ ~`` and unary ``-`` on int and
uint), conversion (``int()``, ``uint()``, ``float()``, ``bool()`` from each
scalar type), integer overload of ``abs``, ``sign``, ``min``, ``max``,
``clamp``, and every overload of ``lessThan`` ... ``notEqual``, ``any``,
``all``, ``not`` (each type, each width) runs on llvmpipe over 10,240 lanes
(:mod:`tests.glsl.harness`: RGBA32I / RGBA32UI textures in, integer
attachments out) and through softgl's array forms, and the two must agree
bit for bit.  The lanes hold edge values first (0, +-1, INT_MIN, INT_MAX,
UINT_MAX, powers of two and their neighbours, the +-2^24 boundaries of
exact float conversion, every pair of a smaller edge set for two-argument
operators, every bvec pattern) and random values after them.

Inputs where GLSL leaves the result undefined (division by zero, INT_MIN /
-1, ``%`` with a negative operand, shift counts outside [0, 31], float to
int out of range or NaN, uint of a negative float, clamp with minVal >
maxVal) are kept out of the comparison; :data:`UNDEFINED` evaluates a few of
each on both sides, and the docs table ("Where GLSL leaves integer results
undefined" in docs/conformance.md) lists what each returns.

Usage: ``python -m tests.glsl.test_conformance_integer`` prints a summary.
"""

from __future__ import annotations

import numpy as np
import pytest

from softgl import glsl
from softgl.glsl import arrays as A
from tests.glsl.harness import (DOCS, EXACT, F32, I32, INT_MAX, INT_MIN, LANES, SEED, U32,
                                UINT_MAX, Case, Tol, bool_patterns, bool_pool,
                                check_tolerance_table, check_dtype, compare, edges, grid,
                                int_edges, int_pool, near_integers, prepare, report, select,
                                stack, uint_edges, uint_pool, vectors, wide)

SECTION = "### Integers, booleans and vector relational functions"

_KEYS = ["iadd", "isub", "imul", "snegate", "sdiv", "udiv", "srem", "umod", "shl", "sshr",
         "ushr", "band", "bor", "bxor", "bnot", "f2i", "f2u", "i2f", "u2f", "i2u", "u2i", "b2i",
         "b2u", "b2f", "i2b", "u2b", "f2b", "iabs", "isign", "imin", "imax", "umin", "umax",
         "iclamp", "uclamp", "lessThan", "lessThanEqual", "greaterThan", "greaterThanEqual",
         "equal", "notEqual", "any", "all", "not"]

#: Every integer, bool and relational result is compared bit for bit.
TOLERANCES = {k: Tol(EXACT) for k in _KEYS}

N = 12000                          # random candidates per argument

# a smaller edge set whose every pair goes into the two-argument operators
SMALL_I = np.array([0, 1, -1, 2, -2, 3, -3, 7, -7, 31, 32, 100, -100, 2 ** 16, -2 ** 16, 2 ** 24,
                    2 ** 24 + 1, -2 ** 24 - 1, 2 ** 30, -2 ** 30, INT_MAX, INT_MAX - 1, INT_MIN,
                    INT_MIN + 1], I32)
SMALL_U = np.array([0, 1, 2, 3, 7, 31, 32, 100, 2 ** 16, 2 ** 24, 2 ** 24 + 1, INT_MAX, 2 ** 31,
                    2 ** 31 + 1, UINT_MAX - 1, UINT_MAX], U32)


def _pairs(small, edges_, pool):
    """Every pair of ``small``, each of ``edges_`` against random values both ways, random."""
    def cands(rng):
        g = grid(small, small)
        e = edges_()
        r1, r2 = pool(rng, len(e)), pool(rng, len(e))
        return stack([np.concatenate([g[0], e, r1]), np.concatenate([g[1], r2, e])],
                     [pool(rng, N), pool(rng, N)])
    return cands


def _shift_cands(small, pool, count_type):
    def cands(rng):
        counts = np.arange(32).astype(count_type)
        g = grid(small, counts)
        return [np.concatenate([g[0], pool(rng, N)]),
                np.concatenate([g[1], rng.integers(0, 32, N).astype(count_type)])]
    return cands


def _unary(edges_, pool):
    def cands(rng):
        return [np.concatenate([edges_(), pool(rng, N)])]
    return cands


def _int_cases():
    cases = []
    ipairs = _pairs(SMALL_I, int_edges, int_pool)
    upairs = _pairs(SMALL_U, uint_edges, uint_pool)

    def op(sym, key, form, kind, cands, domain=None):
        cases.append(Case(f"{kind} {sym} {kind}", key, f"{{a0}} {sym} {{a1}}", (kind, kind), kind,
                          form, cands, domain))

    for kind, pairs in (("int", ipairs), ("uint", upairs)):
        op("+", "iadd", A.iadd, kind, pairs)
        op("-", "isub", A.isub, kind, pairs)
        op("*", "imul", A.imul, kind, pairs)
        op("&", "band", A.band, kind, pairs)
        op("|", "bor", A.bor, kind, pairs)
        op("^", "bxor", A.bxor, kind, pairs)
    # a / b: undefined for b == 0 and (the overflow) INT_MIN / -1; truncates toward zero
    op("/", "sdiv", A.idiv, "int", ipairs,
       lambda a, b: (b != 0) & ~((a == INT_MIN) & (b == -1)))
    op("/", "udiv", A.idiv, "uint", upairs, lambda a, b: b != 0)
    # a % b: defined for a >= 0, b > 0 only (GLSL ES 3.00 and 4.60 §5.9)
    op("%", "srem", A.imod, "int",
       _pairs(SMALL_I[SMALL_I >= 0], lambda: int_edges()[int_edges() >= 0],
              lambda rng, n: int_pool(rng, n) & I32(INT_MAX)), lambda a, b: (a >= 0) & (b > 0))
    op("%", "umod", A.imod, "uint", upairs, lambda a, b: b != 0)

    # shifts by 0..31 (others undefined), counts of either signedness
    for kind, small, pool in (("int", SMALL_I, int_pool), ("uint", SMALL_U, uint_pool)):
        for ckind, ctype in (("int", I32), ("uint", U32)):
            for sym, key in (("<<", "shl"), (">>", "sshr" if kind == "int" else "ushr")):
                form = A.shl if sym == "<<" else A.shr
                cases.append(Case(f"{kind} {sym} {ckind}", key, f"{{a0}} {sym} {{a1}}",
                                  (kind, ckind), kind, form, _shift_cands(small, pool, ctype),
                                  lambda a, b: (b >= 0) & (b < 32)))

    for kind, e, pool in (("int", int_edges, int_pool), ("uint", uint_edges, uint_pool)):
        cases.append(Case(f"-{kind}", "snegate", "-{a0}", (kind,), kind, A.snegate,
                          _unary(e, pool)))
        cases.append(Case(f"~{kind}", "bnot", "~{a0}", (kind,), kind, A.bnot, _unary(e, pool)))

    # §8.3 integer overloads
    cases.append(Case("abs(int)", "iabs", "abs({a0})", ("int",), "int", A.abs,
                      _unary(int_edges, int_pool)))
    cases.append(Case("sign(int)", "isign", "sign({a0})", ("int",), "int", A.sign,
                      _unary(int_edges, int_pool)))
    for fn, key, kind, pairs in (("min", "imin", "int", ipairs), ("max", "imax", "int", ipairs),
                                 ("min", "umin", "uint", upairs),
                                 ("max", "umax", "uint", upairs)):
        form = getattr(A, fn)
        cases.append(Case(f"{fn}({kind}, {kind})", key, f"{fn}({{a0}}, {{a1}})", (kind, kind),
                          kind, form, pairs))
        vec = ("i" if kind == "int" else "u") + "vec3"
        pool = int_pool if kind == "int" else uint_pool
        cases.append(Case(f"{fn}({vec}, {kind})", key, f"{fn}({{a0}}, {{a1}})", (vec, kind), vec,
                          lambda x, s, f=form: f(x, s[:, None]),
                          lambda rng, p=pool: [p(rng, 3 * N).reshape(N, 3), p(rng, N)]))

    # clamp(x, lo, hi): undefined for lo > hi
    def clamp_cands(small, pool):
        def cands(rng):
            g = grid(small, small, small)
            lo, hi = np.minimum(g[1], g[2]), np.maximum(g[1], g[2])
            a, b = pool(rng, N), pool(rng, N)
            return [np.concatenate([g[0], pool(rng, N)]),
                    np.concatenate([lo, np.minimum(a, b)]), np.concatenate([hi, np.maximum(a, b)])]
        return cands
    for key, kind, small, pool in (("iclamp", "int", SMALL_I[::2], int_pool),
                                   ("uclamp", "uint", SMALL_U[::2], uint_pool)):
        cases.append(Case(f"clamp({kind}, {kind}, {kind})", key, "clamp({a0}, {a1}, {a2})",
                          (kind,) * 3, kind, A.clamp, clamp_cands(small, pool),
                          lambda x, lo, hi: lo <= hi))
        vec = "ivec4" if kind == "int" else "uvec4"

        def vec_cands(rng, pool=pool):
            a, b = pool(rng, N), pool(rng, N)
            return [pool(rng, 4 * N).reshape(N, 4), np.minimum(a, b), np.maximum(a, b)]
        cases.append(Case(f"clamp({vec}, {kind}, {kind})", key, "clamp({a0}, {a1}, {a2})",
                          (vec, kind, kind), vec,
                          lambda x, lo, hi: A.clamp(x, lo[:, None], hi[:, None]), vec_cands))
    return cases


# ------------------------------------------------------------- conversions

_TWO31 = 2.0 ** 31
_BELOW_2_31 = float(np.nextafter(F32(_TWO31), F32(0)))        # 2147483520
_BELOW_2_32 = float(np.nextafter(F32(2.0 ** 32), F32(0)))     # 4294967040


def _float_to_int_cands(rng):
    e = edges(0.999, -0.999, 1.5, -1.5, 2.5, -2.5, 2 ** 23 + 1, 2 ** 24 + 2, -(2 ** 24 + 2),
              16777215, -16777215, _BELOW_2_31, -_BELOW_2_31, -_TWO31, 1e9, -1e9, _BELOW_2_32,
              _TWO31, 2.0 ** 32, inf=True)
    return [np.concatenate([e, near_integers(rng, 2000, -100000, 100000),
                            wide(rng, 6000, -45, 9.6),
                            rng.uniform(-4.3e9, 4.3e9, 4000).astype(F32),
                            rng.uniform(-20, 20, 2000).astype(F32)])]


def _conversion_cases():
    cases = []

    def conv(glsl_type, arg, key, form, cands, domain=None):
        cases.append(Case(f"{glsl_type}({arg})", key, f"{glsl_type}({{a0}})", (arg,), glsl_type,
                          form, cands, domain))

    # int(float), uint(float): truncation; undefined out of range, for NaN, and uint of x < 0
    conv("int", "float", "f2i", A.to_int, _float_to_int_cands,
         lambda x: (x >= -_TWO31) & (x < _TWO31))
    def nonnegative(rng):     # the same values, signs dropped (-0.0 kept as a zero)
        (x,) = _float_to_int_cands(rng)
        return [np.concatenate([x, np.abs(x)])]
    conv("uint", "float", "f2u", A.to_uint, nonnegative, lambda x: (x >= 0) & (x < 2.0 ** 32))
    conv("float", "int", "i2f", A.to_float, _unary(int_edges, int_pool))
    conv("float", "uint", "u2f", A.to_float, _unary(uint_edges, uint_pool))
    conv("uint", "int", "i2u", A.to_uint, _unary(int_edges, int_pool))
    conv("int", "uint", "u2i", A.to_int, _unary(uint_edges, uint_pool))

    def bools(rng):
        return [np.concatenate([bool_patterns(None), bool_pool(rng, N)])]
    conv("int", "bool", "b2i", A.to_int, bools)
    conv("uint", "bool", "b2u", A.to_uint, bools)
    conv("float", "bool", "b2f", A.to_float, bools)
    conv("bool", "int", "i2b", A.to_bool,
         lambda rng: [np.concatenate([int_edges(), np.where(rng.random(N) < 0.3, 0,
                                                            int_pool(rng, N))])])
    conv("bool", "uint", "u2b", A.to_bool,
         lambda rng: [np.concatenate([uint_edges(), np.where(rng.random(N) < 0.3, 0,
                                                             uint_pool(rng, N))])])

    def float_bools(rng):
        x = wide(rng, N)
        return [np.concatenate([edges(inf=True), np.where(rng.random(N) < 0.3, F32(0), x)])]
    conv("bool", "float", "f2b", A.to_bool, float_bools)
    return cases


# --------------------------------------------------------------- relational

def _partner(rng, x, step):
    """y near x: a third equal, a third one step away (either side), a third independent."""
    pick = rng.random(x.shape)
    y = np.where(pick < 0.35, x, step(x, rng.random(x.shape) < 0.5))
    return y


def _float_vec_pairs(width):
    def cands(rng):
        x = vectors(rng, N, width)
        x[rng.random(x.shape) < 0.02] = np.inf
        x[rng.random(x.shape) < 0.02] = -np.inf
        x[rng.random(x.shape) < 0.03] = 1e-40

        def step(v, up):
            return np.where(up, np.nextafter(v, F32(np.inf)), np.nextafter(v, F32(-np.inf)))
        y = np.where(rng.random(x.shape) < 0.7, _partner(rng, x, step), vectors(rng, N, width))
        zeros = rng.random(x.shape) < 0.05           # +0 against -0
        x[zeros], y[zeros] = F32(0.0), F32(-0.0)
        return [x.astype(F32), y.astype(F32)]
    return cands


def _int_vec_pairs(width, pool, dtype):
    def cands(rng):
        x = pool(rng, N * width).reshape(N, width)
        e = (int_edges() if dtype == I32 else uint_edges())
        x[: len(e), 0] = e

        def step(v, up):   # +-1, wrapping (INT_MAX + 1 is INT_MIN)
            one = dtype(1)
            with np.errstate(over="ignore"):
                return np.where(up, v + one, v - one).astype(dtype)
        y = _partner(rng, x, step)
        return [x, y.astype(dtype)]
    return cands


def _bool_vec_pairs(width):
    def cands(rng):
        p = bool_patterns(width)
        g = grid(np.arange(len(p)), np.arange(len(p)))
        return [np.concatenate([p[g[0]], bool_pool(rng, N, width)]),
                np.concatenate([p[g[1]], bool_pool(rng, N, width)])]
    return cands


_RELATIONAL = [("lessThan", A.lessThan), ("lessThanEqual", A.lessThanEqual),
               ("greaterThan", A.greaterThan), ("greaterThanEqual", A.greaterThanEqual),
               ("equal", A.equal), ("notEqual", A.notEqual)]


def _relational_cases():
    cases = []
    for n in (2, 3, 4):
        pools = {f"vec{n}": _float_vec_pairs(n), f"ivec{n}": _int_vec_pairs(n, int_pool, I32),
                 f"uvec{n}": _int_vec_pairs(n, uint_pool, U32), f"bvec{n}": _bool_vec_pairs(n)}
        for name, form in _RELATIONAL:
            kinds = [f"vec{n}", f"ivec{n}", f"uvec{n}"] + (
                [f"bvec{n}"] if name in ("equal", "notEqual") else [])
            for kind in kinds:
                # NaN never occurs in the pools (GLSL does not require NaN behaviour)
                cases.append(Case(f"{name}({kind})", name, f"{name}({{a0}}, {{a1}})",
                                  (kind, kind), f"bvec{n}", form, pools[kind]))

        def bvecs(rng, n=n):
            return [np.concatenate([bool_patterns(n), bool_pool(rng, N, n)])]
        bvec = f"bvec{n}"
        cases.append(Case(f"any({bvec})", "any", "any({a0})", (bvec,), "bool", A.any, bvecs))
        cases.append(Case(f"all({bvec})", "all", "all({a0})", (bvec,), "bool", A.all, bvecs))
        cases.append(Case(f"not({bvec})", "not", "not({a0})", (bvec,), bvec, A.not_, bvecs))
    return cases


CASES = _int_cases() + _conversion_cases() + _relational_cases()


# ----------------------------------------------------- undefined inputs

def _probe(name, kinds, result, glsl_expr, form, rows):
    """A case evaluating a few spec-undefined inputs (lane k is row k, repeated to LANES).

    ``rows`` are ``(inputs, softgl's value, llvmpipe's value)``, as listed in
    docs/conformance.md.
    """
    cols = list(zip(*[r[0] for r in rows]))
    case = Case(name, "undefined", glsl_expr, kinds, result, form,
                lambda rng: [np.resize(np.array(c).astype(np.dtype(t)), LANES)
                             for c, t in zip(cols, _dtypes(kinds))])
    case.rows = rows
    return case


def _dtypes(kinds):
    return [{"int": I32, "uint": U32, "float": F32}[k] for k in kinds]


_NAN, _INF = float("nan"), float("inf")
#: llvmpipe's out-of-range uint(float) depends on the CPU: AVX-512's unsigned conversion
#: (vcvttps2udq) gives all bits set, the AVX2 path 2^31: (AVX2, AVX-512)
_BY_ISA = (2 ** 31, UINT_MAX)


def _llvmpipe_value(v):
    """A row's llvmpipe value on this machine's CPU."""
    if not isinstance(v, tuple):
        return v
    import llvmlite.binding as llvm

    return v[1] if llvm.get_host_cpu_features().get("avx512f", False) else v[0]


def _llvmpipe_doc(v):
    """A row's llvmpipe column in docs/conformance.md."""
    return str(v) if not isinstance(v, tuple) else f"{v[0]} ({v[1]} with AVX-512)"


#: spec-undefined inputs: (inputs, softgl, llvmpipe (Mesa 22.3.6, LLVM 15.0.6)), docs table too
UNDEFINED = [
    _probe("int / 0, INT_MIN / -1", ("int", "int"), "int", "{a0} / {a1}", A.idiv, [
        ((7, 0), 0, 0), ((-7, 0), 0, 0), ((0, 0), 0, 0), ((INT_MIN, -1), INT_MIN, INT_MIN)]),
    _probe("uint / 0", ("uint", "uint"), "uint", "{a0} / {a1}", A.idiv, [
        ((7, 0), UINT_MAX, UINT_MAX), ((0, 0), UINT_MAX, UINT_MAX)]),
    _probe("int % (negative or 0)", ("int", "int"), "int", "{a0} % {a1}", A.imod, [
        ((7, 0), -1, -1), ((-5, 3), -2, 2), ((5, -3), 2, 5), ((-5, -3), -2, -5),
        ((INT_MIN, -1), 0, INT_MIN)]),
    _probe("uint % 0", ("uint", "uint"), "uint", "{a0} % {a1}", A.imod, [
        ((7, 0), UINT_MAX, UINT_MAX)]),
    _probe("int << out of range", ("int", "int"), "int", "{a0} << {a1}", A.shl, [
        ((1, 32), 1, 1), ((1, 33), 2, 2), ((1, -1), INT_MIN, INT_MIN)]),
    _probe("int >> out of range", ("int", "int"), "int", "{a0} >> {a1}", A.shr, [
        ((-8, 33), -4, -4), ((-1, 32), -1, -1)]),
    _probe("uint >> out of range", ("uint", "int"), "uint", "{a0} >> {a1}", A.shr, [
        ((2 ** 31, 32), 2 ** 31, 2 ** 31), ((2 ** 31, -1), 1, 1)]),
    _probe("int(float) out of range", ("float",), "int", "int({a0})", A.to_int, [
        ((_NAN,), 0, INT_MIN), ((_INF,), INT_MAX, INT_MIN), ((-_INF,), INT_MIN, INT_MIN),
        ((3e9,), INT_MAX, INT_MIN), ((-3e9,), INT_MIN, INT_MIN), ((2.0 ** 31,), INT_MAX, INT_MIN)]),
    _probe("uint(float) negative or out of range", ("float",), "uint", "uint({a0})", A.to_uint, [
        ((-0.5,), 0, 0), ((-1.5,), 0, UINT_MAX), ((-3e9,), 0, _BY_ISA), ((5e9,), UINT_MAX, _BY_ISA),
        ((2.0 ** 32,), UINT_MAX, _BY_ISA), ((_NAN,), 0, _BY_ISA), ((_INF,), UINT_MAX, _BY_ISA)]),
    _probe("clamp(int) with minVal > maxVal", ("int", "int", "int"), "int",
           "clamp({a0}, {a1}, {a2})", A.clamp, [((0, 5, 1), 1, 1), ((9, 5, 1), 1, 1)]),
    _probe("clamp(uint) with minVal > maxVal", ("uint", "uint", "uint"), "uint",
           "clamp({a0}, {a1}, {a2})", A.clamp, [((0, 5, 1), 1, 1), ((9, 5, 1), 1, 1)]),
]


# ---------------------------------------------------------------- tests

@pytest.fixture(scope="module")
def conformance(gl):
    """Every case's inputs and llvmpipe's results, computed once for the module."""
    return prepare(gl, CASES + UNDEFINED)


@pytest.mark.gl
@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_builtin_matches_llvmpipe(conformance, case):
    gl = conformance[case.name]
    ok, ours = compare(case, gl, TOLERANCES)
    check_dtype(case, ours)
    assert ok.all(), report(case, gl, ours, ok, TOLERANCES)


def test_every_operator_conversion_and_function_is_covered():
    assert {c.key for c in CASES} == set(TOLERANCES)
    # every overload of the relational functions: each type and width
    names = {c.name for c in CASES}
    for n in (2, 3, 4):
        for t in ("vec", "ivec", "uvec"):
            for f in ("lessThan", "lessThanEqual", "greaterThan", "greaterThanEqual", "equal",
                      "notEqual"):
                assert f"{f}({t}{n})" in names
        for f in ("equal", "notEqual", "any", "all", "not"):
            assert f"{f}(bvec{n})" in names
    for kind in ("int", "uint"):
        for sym in "+-*/%&|^":
            assert f"{kind} {sym} {kind}" in names
        for sym in ("<<", ">>"):
            assert {f"{kind} {sym} int", f"{kind} {sym} uint"} <= names
        assert {f"-{kind}", f"~{kind}"} <= names
    for target, sources in (("int", "float uint bool"), ("uint", "float int bool"),
                            ("float", "int uint bool"), ("bool", "int uint float")):
        for s in sources.split():
            assert f"{target}({s})" in names


def test_tolerance_table_is_the_one_in_the_docs():
    check_tolerance_table(TOLERANCES, SECTION)


def test_lanes_reach_the_edges():
    rng = np.random.default_rng(SEED)
    picked = {c.name: select(c, rng) for c in CASES}
    a, b = picked["int + int"]
    for v in (0, 1, -1, INT_MIN, INT_MAX, 2 ** 24, -2 ** 24, 2 ** 24 + 1, 2 ** 30):
        assert np.any(a == v) and np.any(b == v), v
    assert np.any((a == INT_MAX) & (b == 1))             # the wrap-around itself
    (u, w) = picked["uint - uint"]
    assert np.any((u == 0) & (w == 1)) and np.any(u == UINT_MAX)
    (x,) = picked["int(float)"]
    for v in (_BELOW_2_31, -_TWO31, 2.0 ** 24 + 2, -0.999, 1.5, -1.5):
        assert np.any(x == F32(v)), v
    assert x.max() < _TWO31 and x.min() >= -_TWO31
    (x,) = picked["float(int)"]
    assert np.any(x == 2 ** 24 + 1) and np.any(np.abs(x.astype(np.int64)) > 2 ** 30)
    (x,) = picked["uint(float)"]
    assert np.any(x == F32(_BELOW_2_32)) and x.min() >= 0
    a, c = picked["int << uint"]
    assert set(np.unique(c)) == set(range(32))
    for case in CASES:
        assert all(len(v) == LANES for v in picked[case.name])
        if case.domain is not None:     # no undefined input slipped in
            assert np.all(case.domain(*picked[case.name]))


def _kernel(case):
    """The scalar kernel (or width-suffixed tuple kernel) of a case, for its argument types."""
    if case.key in ("lessThan", "lessThanEqual", "greaterThan", "greaterThanEqual", "equal",
                    "notEqual", "any", "all", "not"):
        return getattr(glsl, case.key + case.kinds[0][-1])
    return getattr(glsl, case.key)


def _scalar(kind, v):
    t = {"int": I32, "uint": U32, "float": F32, "bool": bool}
    if kind in t:
        return t[kind](v)
    base = {"vec": F32, "ivec": I32, "uvec": U32, "bvec": bool}[kind[:-1]]
    return tuple(base(c) for c in v)


_COMPONENT = {"vec": "float", "ivec": "int", "uvec": "uint", "bvec": "bool"}
_RELATIONAL_KEYS = {"lessThan", "lessThanEqual", "greaterThan", "greaterThanEqual", "equal",
                    "notEqual", "any", "all", "not"}


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_kernel_face_is_the_array_face(case):
    # the nopython kernel called with np.int32 / np.uint32 / np.float32 scalars (tuples for
    # the relational ones) gives the array form's value on the first 64 lanes (edges) and
    # 64 random ones; component-wise vector cases (min(ivec3, int)) call the scalar kernel
    # on each component, as GLSL defines them
    rng = np.random.default_rng(SEED)
    args = select(case, rng)
    lanes = np.concatenate([np.arange(64), rng.integers(64, LANES, 64)])
    ours = np.asarray(case.ours(*args))
    fn = _kernel(case)
    relational = case.key in _RELATIONAL_KEYS
    width = 1 if relational or case.kinds[0] in ("int", "uint", "float", "bool") else int(
        case.kinds[0][-1])
    for lane in lanes:
        for c in range(width):
            if width == 1:
                vals = [_scalar(k, a[lane]) for k, a in zip(case.kinds, args)]
                want = ours[lane]
            else:       # component c of the vector argument, scalars as they are
                vals = [_scalar(_COMPONENT[k[:-1]], a[lane][c]) if a.ndim == 2
                        else _scalar(k, a[lane]) for k, a in zip(case.kinds, args)]
                want = ours[lane][c]
            got = fn(*vals)
            assert np.array_equal(np.asarray(got, dtype=want.dtype), want), (
                case.name, lane, vals, got, want)


def _undefined_table():
    """docs/conformance.md's table of undefined inputs in the section: expression -> cells."""
    lines = DOCS.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("#### Where GLSL leaves "
                                                                       "integer results"))
    rows = {}
    for line in lines[start + 1:]:
        if line.startswith("#"):
            break
        if line.startswith("| `"):
            cells = [c.strip().strip("`") for c in line.strip().strip("|").split("|")]
            rows[cells[0]] = cells[1:3]
    return rows


def _fmt_float(v):
    if v != v:
        return "NaN"
    if v in (_INF, -_INF):
        return "inf" if v > 0 else "-inf"
    m, e = np.frexp(abs(v))
    if m == 0.5 and e > 20:
        return ("-" if v < 0 else "") + f"2^{e - 1}"
    if v == int(v) and abs(v) >= 1e6:
        return f"{v:.0e}".replace("e+0", "e").replace("e+", "e")
    return repr(v)


def _doc_expr(case, inputs):
    """The row's expression as docs/conformance.md writes it: ``int(NaN)``, ``7u / 0u``."""
    names = []
    for k, v in zip(case.kinds, inputs):
        names.append(_fmt_float(v) if k == "float" else str(v) + ("u" if k == "uint" else ""))
    return case.glsl.format(**{f"a{i}": n for i, n in enumerate(names)})


def test_softgl_on_undefined_inputs_is_as_documented():
    table = _undefined_table()
    for case in UNDEFINED:
        args = select(case, np.random.default_rng(SEED))
        ours = np.asarray(case.ours(*args))
        for k, (inputs, softgl, _) in enumerate(case.rows):
            assert int(ours[k]) == softgl, (case.name, inputs, ours[k])
            expr = _doc_expr(case, inputs)
            assert expr in table, f"docs/conformance.md has no row for {expr!r}"
            assert table[expr][0] == str(softgl), (expr, table[expr])


@pytest.mark.gl
def test_llvmpipe_on_undefined_inputs_is_as_documented(conformance):
    # what llvmpipe returns where GLSL leaves the result undefined (docs/conformance.md);
    # a newer Mesa may change these: then update the table
    table = _undefined_table()
    for case in UNDEFINED:
        gl = conformance[case.name]
        for k, (inputs, _, llvmpipe) in enumerate(case.rows):
            expr = _doc_expr(case, inputs)
            assert int(gl[k]) == _llvmpipe_value(llvmpipe), (expr, int(gl[k]))
            assert table[expr][1] == _llvmpipe_doc(llvmpipe), (expr, table[expr])


if __name__ == "__main__":      # a summary: python -m tests.glsl.test_conformance_integer
    from softgl.reference import open_reference

    res = prepare(open_reference(), CASES + UNDEFINED)
    for case in CASES:
        ok, ours = compare(case, res[case.name], TOLERANCES)
        print(report(case, res[case.name], ours, ok, TOLERANCES, limit=3) if not ok.all()
              else f"{case.name}: all {LANES} lanes agree")
    for case in UNDEFINED:
        for k, (inputs, softgl, llvmpipe) in enumerate(case.rows):
            print(f"{_doc_expr(case, inputs)}: llvmpipe {int(res[case.name][k])}")
