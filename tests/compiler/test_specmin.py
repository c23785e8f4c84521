"""precision="spec-minimum": every bounded operation at the least accuracy GLSL ES 3.00 allows.

The worst-case functions are checked against float64 truth with the ULP
of the spec's own definition, computed here with NumPy's nextafter (not
with softgl's step functions); compiled shaders are checked to call them
where the table says, and llvmpipe, a conformant implementation, is
checked to stay inside the envelope spec-minimum renders at its edge.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import softgl.glsl as G
from softgl import compile_glsl
from softgl.compiler import worstcase as W
from softgl.compiler.reference import render_on_llvmpipe

f32 = np.float32


# ------------------------------------------------ the formats, computed with NumPy

def fmt(half):
    return np.float16 if half else np.float32


def cr(t, half):
    """float64 t correctly rounded to the format."""
    with np.errstate(over="ignore"):
        return fmt(half)(t)


def ulp(t, half):
    """Vulkan's ulp(x): the smallest gap between representable values a <= x <= b."""
    F = fmt(half)
    c = cr(t, half)
    up, down = np.nextafter(c, F(np.inf)), np.nextafter(c, F(-np.inf))
    if float(c) == t:
        return min(float(up) - float(c), float(c) - float(down))
    return float(up) - float(c) if float(c) < t else float(c) - float(down)


def check_ulps(r, t, n, half):
    """r is the representable value farthest from t within n ULP of it (0 stays 0)."""
    if t == 0:
        assert r == 0
        return
    check_absolute(r, t, n * ulp(t, half), half)


def check_absolute(r, t, e, half):
    """r is within e of t, and the next representable value out is not."""
    F = fmt(half)
    assert F(r) == r
    assert abs(float(r) - t) <= e
    out = np.nextafter(F(r), F(np.inf) if float(r) > t else F(-np.inf))
    assert abs(float(out) - t) > e * (1 - 2.0 ** -19)


def inp(x, half):
    """An input as the operation sees it: a value of its format."""
    return f32(np.float16(x)) if half else f32(x)


halves = st.sampled_from([0, 1])


# ------------------------------------------------ the operations with their own bounds

@settings(max_examples=200, deadline=None)
@given(st.floats(-110, 110), halves)
def test_exp2_is_3_plus_2x_ulp_away(x, half):
    if half:
        x = x / 8.0                                           # results in half's range
    x = inp(x, half)
    check_ulps(W.exp2(x, half), 2.0 ** float(x), (1 if half else 3) + 2 * abs(float(x)), half)


@settings(max_examples=200, deadline=None)
@given(st.floats(-80, 80), halves)
def test_exp_is_3_plus_2x_ulp_away(x, half):
    if half:
        x = x / 8.0
    x = inp(x, half)
    check_ulps(W.exp(x, half), math.exp(float(x)), (1 if half else 3) + 2 * abs(float(x)), half)


@settings(max_examples=300, deadline=None)
@given(st.floats(-30, 30), halves, st.sampled_from(["log", "log2"]))
def test_log_is_3_ulp_outside_half_to_two_and_absolute_inside(e, half, name):
    x = inp(2.0 ** (e / 2.0 if half else e), half)
    t = (math.log if name == "log" else math.log2)(float(x))
    r = getattr(W, name)(x, half)
    if 0.5 <= x <= 2.0:
        check_absolute(r, t, 2.0 ** -7 if half else 2.0 ** -21, half)
    else:
        check_ulps(r, t, 3, half)


def test_log_at_the_edges_of_the_absolute_range():
    for x in (0.5, 2.0, 1.0):
        check_absolute(W.log2(f32(x), 0), math.log2(x), 2.0 ** -21, 0)
    check_ulps(W.log2(f32(2.0000002), 0), math.log2(float(f32(2.0000002))), 3, 0)


@settings(max_examples=200, deadline=None)
@given(st.floats(-60, 60), halves)
def test_inversesqrt_is_2_ulp_away(e, half):
    x = inp(2.0 ** (e / 5.0 if half else e), half)
    check_ulps(W.inversesqrt(x, half), 1.0 / math.sqrt(float(x)), 2, half)


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e4, 1e4), st.floats(-20, 20), st.booleans(), halves)
def test_division_is_2_5_ulp_away_in_range(a, e, neg, half):
    b = (-1 if neg else 1) * 2.0 ** (e / 2.0 if half else e)
    a = a / 1000.0 if half else a
    a, b = inp(a, half), inp(b, half)
    check_ulps(W.div(a, b, half), float(a) / float(b), 2.5, half)


def test_division_outside_the_range_is_left_correctly_rounded():
    assert W.div(f32(1.0), f32(2.0 ** 127), 0) == f32(2.0 ** -127)
    assert W.div(f32(3.0), f32(2.0 ** -127), 0) == f32(np.inf)
    assert W.div(f32(1.0), f32(0.0), 0) == f32(np.inf)
    assert W.div(f32(1.0), f32(1e5), 1) == np.float16(1e-5)
    # a zero quotient stays zero (an ULP at 0 is a subnormal; 0 * (1 / b) is 0 on a GPU)
    assert W.div(f32(0.0), f32(16.0), 0) == 0 and W.mod(f32(0.0), f32(16.0), 0) == 0


@settings(max_examples=300, deadline=None)
@given(st.floats(-20, 20), halves, st.sampled_from(["sin", "cos"]))
def test_sin_and_cos_are_2_to_the_minus_11_away(x, half, name):
    x = inp(x, half)
    t = getattr(math, name)(float(x))
    check_absolute(getattr(W, name)(x, half), t, 2.0 ** -7 if half else 2.0 ** -11, half)


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), halves)
def test_atan_is_4096_ulp_away(y, x, half):
    y, x = inp(y, half), inp(x, half)
    n = 5 if half else 4096
    if abs(float(y)) > 1e-3:
        check_ulps(W.atan(y, half), math.atan(float(y)), n, half)
    if abs(float(y)) + abs(float(x)) > 1e-3:
        check_ulps(W.atan2(y, x, half), math.atan2(float(y), float(x)), n, half)


def test_directions_are_a_fair_pure_function_of_the_inputs():
    xs = np.linspace(-3, 3, 2001).astype(np.float32)
    up = [W.exp2(x, 0) > f32(2.0 ** float(x)) for x in xs]
    assert 0.45 < np.mean(up) < 0.55
    assert [W.exp2(x, 0) for x in xs[:50]] == [W.exp2(x, 0) for x in xs[:50]]
    # one input, two operations: independent directions (the salt)
    same = [(W.exp(x, 0) > f32(math.exp(x))) == (W.exp2(x, 0) > f32(2.0 ** float(x)))
            for x in xs]
    assert 0.4 < np.mean(same) < 0.6


def test_non_finite_values_pass_through():
    for fn in (W.exp2, W.log2, W.inversesqrt, W.sin, W.atan):
        assert np.isnan(fn(f32(np.nan), 0)) and np.isnan(fn(f32(np.nan), 1))
    assert W.exp2(f32(np.inf), 0) == np.inf and W.exp2(f32(200.0), 0) == np.inf
    assert W.exp2(f32(20.0), 1) == np.inf                  # past half's 65504
    assert W.log2(f32(0.0), 0) == -np.inf and np.isnan(W.log2(f32(-1.0), 0))
    assert W.inversesqrt(f32(0.0), 0) == np.inf


# ------------------------------------------------ the operations defined by a formula

@settings(max_examples=200, deadline=None)
@given(st.floats(0.01, 100), st.floats(-4, 4), halves)
def test_formulas_are_evaluated_with_the_bounded_operations(x, y, half):
    x, y = inp(x, half), inp(y, half)
    r = (lambda v: f32(np.float16(v))) if half else f32
    assert W.pow(x, y, half) == W.exp2(r(y * W.log2(x, half)), half)
    assert W.sqrt(x, half) == W.div(f32(1.0), W.inversesqrt(x, half), half)
    assert W.tan(y, half) == W.div(W.sin(y, half), W.cos(y, half), half)
    m = W.mod(x, y, half) if y != 0 else None
    if m is not None:
        assert m == r(x - r(y * np.floor(W.div(x, y, half))))


@settings(max_examples=200, deadline=None)
@given(st.floats(0.01, 50), st.floats(-3, 3))
def test_pow_stays_inside_the_error_its_formula_allows(x, y):
    """exp2(y * log2(x)): log2's error times |y|, then exp2's 3 + 2|u| ULP."""
    x, y = f32(x), f32(y)
    lg = math.log2(float(x))
    e_log = 2.0 ** -21 if 0.5 <= x <= 2.0 else 3 * ulp(lg, 0)
    u = float(y) * lg
    e_u = abs(float(y)) * e_log + ulp(u, 0)                   # and the product's rounding
    worst = max(abs(2.0 ** (u + s * e_u) - 2.0 ** u) for s in (-1, 1))
    bound = worst + (3 + 2 * (abs(u) + e_u) + 1) * ulp(2.0 ** u, 0)
    assert abs(float(W.pow(x, y, 0)) - float(x) ** float(y)) <= bound


def test_inherited_functions_stay_close_and_differ_from_exact():
    xs = np.linspace(-0.9, 0.9, 37).astype(np.float32)
    for name in ("asin", "acos", "sinh", "cosh", "tanh", "asinh", "atanh"):
        ours = np.array([getattr(W, name)(x, 0) for x in xs])
        ref = getattr(np, {"asin": "arcsin", "acos": "arccos", "asinh": "arcsinh",
                           "atanh": "arctanh"}.get(name, name))(xs.astype(np.float64))
        err = np.abs(ours - ref)
        assert err.max() < 2e-3, name                         # atan2's 4096 ULP dominate asin/acos
        assert (ours != ref.astype(np.float32)).mean() > 0.5, name
    assert np.isnan(W.tanh(f32(100.0), 0))                     # sinh / cosh: inf / inf
    assert W.smoothstep(f32(0), f32(1), f32(-1), 0) == 0 and W.smoothstep(f32(0), f32(1), f32(2), 0) == 1


# ------------------------------------------------ compiled shaders call them where the table says

SHADER = """#version 300 es
precision highp float;
out vec4 color;
float f_div(float a, float b) { return a / b; }
float f_exp2(float x) { return exp2(x); }
float f_log(float x) { return log(x); }
float f_pow(float x, float y) { return pow(x, y); }
float f_sqrt(float x) { return sqrt(x); }
float f_sin(float x) { return sin(x); }
float f_atan(float y, float x) { return atan(y, x); }
float f_mod(float x, float y) { return mod(x, y); }
float f_smooth(float x) { return smoothstep(0.1, 0.9, x); }
float f_mul(float a, float b) { return a * b + 1.0; }
float f_len(vec2 v) { return length(v); }
vec2 f_norm(vec2 v) { return normalize(v); }
void main() { color = vec4(f_div(gl_FragCoord.x, 3.0)); }
"""

XS = np.array([0.3, 1.7, 2.5, 7.25, 0.01, 19.5], np.float32)
YS = np.array([1.1, -0.6, 3.0, 0.45, 2.2, -7.0], np.float32)


def _cases(half):
    r = (lambda v: f32(np.float16(v))) if half else f32
    xs, ys = [r(x) for x in XS], [r(y) for y in YS]
    c = lambda v: r(v)                                      # a constant as the operation sees it
    return [
        ("f_div", (XS, YS), [W.div(x, y, half) for x, y in zip(xs, ys)]),
        ("f_exp2", (XS,), [W.exp2(x, half) for x in xs]),
        ("f_log", (XS,), [W.log(x, half) for x in xs]),
        ("f_pow", (XS, YS), [W.pow(x, y, half) for x, y in zip(xs, ys)]),
        ("f_sqrt", (XS,), [W.sqrt(x, half) for x in xs]),
        ("f_sin", (XS,), [W.sin(x, half) for x in xs]),
        ("f_atan", (YS, XS), [W.atan2(y, x, half) for x, y in zip(xs, ys)]),
        ("f_mod", (XS, YS), [W.mod(x, y, half) for x, y in zip(xs, ys)]),
        ("f_smooth", (XS,), [W.smoothstep(c(0.1), c(0.9), x, half) for x in xs]),
        ("f_mul", (XS, YS), [r(r(x * y) + f32(1.0)) for x, y in zip(xs, ys)]),
    ]


@pytest.mark.parametrize("half", [0, 1], ids=["highp", "mediump"])
def test_compiled_operations_call_the_worst_case_functions(half):
    src = SHADER.replace("precision highp", "precision mediump") if half else SHADER
    prog = compile_glsl(src, filename="sm.frag", precision="spec-minimum")
    for name, args, want in _cases(half):
        got = getattr(prog.functions, name)(*args)
        assert np.array_equal(got, np.array(want, np.float32)), name


def test_geometric_functions_use_the_bounded_square_roots():
    prog = compile_glsl(SHADER, filename="sm.frag", precision="spec-minimum")
    v = np.stack([XS, YS], axis=-1)
    d = np.array([G.dot2((x, y), (x, y)) for x, y in zip(XS, YS)], np.float32)
    assert np.array_equal(prog.functions.f_len(v), [W.sqrt(e, 0) for e in d])
    s = np.array([W.inversesqrt(e, 0) for e in d], np.float32)
    assert np.array_equal(prog.functions.f_norm(v), v * s[:, None])


def test_spec_minimum_is_for_the_scalar_backend():
    with pytest.raises(ValueError, match="spec-minimum"):
        compile_glsl(SHADER, backend="soa", precision="spec-minimum")
    assert compile_glsl(SHADER, precision="spec-minimum").precision == "spec-minimum"


def test_a_render_changes_within_the_bounds_and_is_deterministic():
    size = (24, 8)
    src = SHADER.replace("color = vec4(f_div(gl_FragCoord.x, 3.0));",
                         "vec2 p = gl_FragCoord.xy / vec2(24.0, 8.0);\n"
                         "  color = vec4(f_exp2(p.x), f_sin(p.y * 3.0), f_div(p.x, p.y), 1.0);")
    exact = compile_glsl(src, filename="r.frag").render(size)
    worst = compile_glsl(src, filename="r.frag", precision="spec-minimum")
    a = worst.render(size)
    assert np.array_equal(a, worst.render(size))
    assert (a[..., :3] != exact[..., :3]).mean() > 0.9 and np.array_equal(a[..., 3], exact[..., 3])
    # sin's 2^-11, and its argument's own error: p comes out of a division (2.5 ULP)
    assert np.abs(a[..., 1] - exact[..., 1]).max() <= 2.0 ** -11 + 1e-6


# ------------------------------------------------ llvmpipe inside the envelope

ENVELOPE = """#version 300 es
precision highp float;
layout(location = 0) out vec4 o_in;
layout(location = 1) out vec4 o_a;
layout(location = 2) out vec4 o_b;
void main() {
    float x = gl_FragCoord.x * 0.0731 + gl_FragCoord.y * 0.00117 - 4.0;
    float p = x * x * 0.7 + 0.02;            // not exp2(..): NIR would fold 1 / exp2(a) into exp2(-a)
    o_in = vec4(x, p, 0.0, 0.0);
    o_a = vec4(exp2(x), log2(p), inversesqrt(p), 1.0 / p);
    o_b = vec4(sin(x), cos(x), atan(x), exp(x));
}
"""


def _errors(outs):
    """Per output channel: the error of each pixel in units of its bound."""
    x = outs[0][..., 0].astype(np.float64).ravel()
    p = outs[0][..., 1].astype(np.float64).ravel()
    got = [outs[1][..., k].ravel() for k in range(4)] + [outs[2][..., k].ravel() for k in range(4)]
    truth = [np.exp2(x), np.log2(p), 1 / np.sqrt(p), 1 / p, np.sin(x), np.cos(x),
             np.arctan(x), np.exp(x)]

    def bound(k, i):
        if k == 0:
            return (3 + 2 * abs(x[i])) * ulp(truth[0][i], 0)
        if k == 1:
            return 2.0 ** -21 if 0.5 <= p[i] <= 2 else 3 * ulp(truth[1][i], 0)
        if k == 2:
            return 2 * ulp(truth[2][i], 0)
        if k == 3:
            return 2.5 * ulp(truth[3][i], 0)
        if k in (4, 5):
            return 2.0 ** -11
        if k == 6:
            return 4096 * ulp(truth[6][i], 0)
        return (3 + 2 * abs(x[i])) * ulp(truth[7][i], 0)

    return [np.array([abs(float(g[i]) - t[i]) / bound(k, i) for i in range(len(t))])
            for k, (g, t) in enumerate(zip(got, truth))]


@pytest.mark.gl
def test_llvmpipe_stays_inside_the_envelope_spec_minimum_reaches(gl):
    size = (110, 2)                                           # x from -4 to 4
    exact = compile_glsl(ENVELOPE, filename="env.frag")
    worst = compile_glsl(ENVELOPE, filename="env.frag", precision="spec-minimum")
    ref = _errors(render_on_llvmpipe(gl, exact, size, outputs=True))
    ours = _errors(worst.render_outputs(size))
    exact_err = _errors(exact.render_outputs(size))
    for k in range(8):
        assert ref[k].max() <= 1.0, k                         # llvmpipe is conformant here
        assert exact_err[k].max() <= 1.0, k
        assert ours[k].max() <= 1.0, k                        # spec-minimum too, at the edge:
        assert np.median(ours[k]) >= 0.5, k                   # most pixels past half the bound
        assert np.median(ours[k]) > 2 * np.median(ref[k]), k


def test_check_and_trace_build_at_spec_minimum():
    """tanh = sinh / cosh overflows to inf / inf past |x| = 89 at spec-minimum: the sanitizer of
    a spec-minimum program sees the NaN its render has, the exact program's sees nothing."""
    src = """#version 300 es
precision highp float;
out vec4 color;
void main() {
    float v = tanh(gl_FragCoord.x * 20.0);
    color = vec4(v);
}
"""
    line = next(k for k, ln in enumerate(src.splitlines(), 1) if "tanh" in ln)
    worst = compile_glsl(src, filename="t.frag", precision="spec-minimum")
    assert compile_glsl(src, filename="t.frag").check((8, 1)).clean
    [f] = worst.check((8, 1)).findings
    # x = 20 (c + 0.5): past 89 from column 4 on
    assert (f.line, f.rule, f.pixels) == (line, "nan", 4)
    assert worst.trace((1, 0), (8, 1)).assignments("v") == [float(W.tanh(f32(30.0), 0))]
    assert np.isnan(worst.trace((5, 0), (8, 1)).assignments("v")[0])


def test_softgl_shader_precision_spec_minimum(tmp_path):
    import subprocess
    import sys

    src = tmp_path / "s.frag"
    src.write_text(SHADER.replace("color = vec4(f_div(gl_FragCoord.x, 3.0));",
                                  "color = vec4(f_exp2(gl_FragCoord.x * 0.1), f_sin(gl_FragCoord.x), "
                                  "0.0, 1.0);"))
    out = tmp_path / "s.npy"
    r = subprocess.run([sys.executable, "-m", "softgl", "shader", str(src), "--size", "8x2",
                        "--precision", "spec-minimum", "--out", str(out)], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    want = compile_glsl(src.read_text(), filename="s.frag", precision="spec-minimum").render((8, 2))
    img = np.load(out)
    assert np.array_equal(img, want)
    assert not np.array_equal(img, compile_glsl(src.read_text()).render((8, 2)))


def _example():
    import os

    return os.path.join(os.path.dirname(__file__), "..", "..", "examples", "spec_minimum.py")


def test_spec_minimum_example_loses_grid_lines_and_the_fix_keeps_them(tmp_path):
    import re
    import subprocess
    import sys

    r = subprocess.run([sys.executable, _example(), str(tmp_path / "g.png")],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    m = re.search(r"mod\(\): exact \((\d+), (\d+)\), spec-minimum \((\d+), (\d+)\)", r.stdout)
    full, worst = (int(m[1]), int(m[2])), (int(m[3]), int(m[4]))
    assert full == (16, 8) and worst[0] < 16 and worst[1] < 8       # 256x128, a 16-pixel grid
    assert "integer %: exact (16, 8), spec-minimum (16, 8)" in r.stdout
    assert "mod(x, 16.0) is 0 exact, 16 at spec-minimum" in r.stdout
    assert (tmp_path / "g.png").exists()


@pytest.mark.gl
def test_llvmpipe_draws_every_line_of_the_example_grid(gl):
    src = open(_example(), encoding="utf-8").read().split('GRID = """', 1)[1].split('"""', 1)[0]
    size = (64, 32)
    prog = compile_glsl(src, filename="grid.frag")
    img = render_on_llvmpipe(gl, prog, size, uniforms={"u_resolution": size})
    white = (img[..., :3] == 1.0).all(axis=2)
    assert white.all(axis=0).sum() == 4 and white.all(axis=1).sum() == 2
    # the colour ramp's mix to the last bit or so (llvmpipe may fuse it)
    assert np.abs(img - prog.render(size, uniforms={"u_resolution": size})).max() < 1e-6


def test_softgl_check_and_debug_take_the_precision(tmp_path):
    import subprocess
    import sys

    src = tmp_path / "t.frag"
    src.write_text("#version 300 es\nprecision highp float;\nout vec4 color;\n"
                   "void main() {\n    float v = tanh(gl_FragCoord.x * 20.0);\n"
                   "    color = vec4(v);\n}\n")
    run = lambda *a: subprocess.run([sys.executable, "-m", "softgl", *a], capture_output=True,  # noqa: E731
                                    text=True)
    assert run("check", str(src), "--size", "8x1").returncode == 0
    r = run("check", str(src), "--size", "8x1", "--precision", "spec-minimum")
    assert r.returncode == 1 and "line 5" in r.stdout and "4 pixels" in r.stdout, r.stdout
    r = run("debug", str(src), "--size", "8x1", "--pixel", "5,0", "--precision", "spec-minimum")
    assert r.returncode == 0 and "nan" in r.stdout.lower(), r.stdout
    folder = tmp_path / "passes"
    folder.mkdir()
    (folder / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }\n")
    r = run("shader", str(folder), "--size", "4x4", "--precision", "mediump",
            "--out", str(tmp_path / "x.png"))
    assert r.returncode == 2 and "multi-pass" in r.stderr and not (tmp_path / "x.png").exists()
