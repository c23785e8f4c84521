"""precision="mediump": mediump values in IEEE half precision, checked against NumPy's
float16 and against llvmpipe, which lowers mediump arithmetic to 16-bit floats."""

import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import softgl.glsl as G
from softgl import compile_glsl
from softgl.compiler import runtime as R
from softgl.compiler.reference import render_on_llvmpipe

f32 = np.float32


def h(x):
    """NumPy's float32 -> float16 -> float32: the rounding mediump means."""
    with np.errstate(over="ignore"):             # past 65504: infinity, as it should
        return f32(np.float16(f32(x)))


@settings(max_examples=400, deadline=None)
@given(st.floats(width=32, allow_nan=True, allow_infinity=True))
def test_f16_rounds_as_numpy_float16(x):
    ours, ref = R.f16(f32(x)), h(x)
    assert (np.isnan(ours) and np.isnan(ref)) or (ours == ref and
                                                  np.signbit(ours) == np.signbit(ref))


def test_f16_at_the_edges_of_half():
    for x in [65504.0, 65519.996, 65520.0, -65520.0, 1e9, 6.1035156e-05, 6.1e-05, 5.96e-08,
              2.9802322e-08, 2.98e-08, 1e-10, -0.0, 0.0, 1.0 + 2.0 ** -11, 1.0 + 3 * 2.0 ** -11]:
        assert R.f16(f32(x)) == h(x), x


BUILTINS = """#version 300 es
precision mediump float;
out vec4 color;
float b_sin(float x) { return sin(x); }
float b_exp(float x) { return exp(x * 0.25); }
float b_sqrt(float x) { return sqrt(abs(x)); }
float b_pow(float x) { return pow(abs(x), 1.7); }
float b_fract(float x) { return fract(x * 43758.5453); }
float b_mix(float x) { return mix(x, 1.0, 0.3); }
float b_smooth(float x) { return smoothstep(-2.0, 2.0, x); }
float b_poly(float x) { return sin(x) * x + 0.1; }
highp float b_high(highp float x) { return x * 1.0001; }
void main() { color = vec4(b_sin(1.0)); }
"""

# each function's result with every operand and result rounded to half, the float32
# built-ins of softgl.glsl in between (a constant operand is rounded where it is used)
REFERENCE = {
    "b_sin": lambda x: h(G.sin(h(x))),
    "b_exp": lambda x: h(G.exp(h(h(x) * h(0.25)))),
    "b_sqrt": lambda x: h(G.sqrt(h(G.abs(h(x))))),
    "b_pow": lambda x: h(G.pow(h(G.abs(h(x))), h(1.7))),
    "b_fract": lambda x: h(G.fract(h(h(x) * h(43758.5453)))),
    "b_mix": lambda x: h(G.mix(h(x), h(1.0), h(0.3))),
    "b_smooth": lambda x: h(G.smoothstep(h(-2.0), h(2.0), h(x))),
    "b_poly": lambda x: h(h(h(G.sin(h(x))) * h(x)) + h(0.1)),
    "b_high": lambda x: f32(f32(x) * f32(1.0001)),
}


@pytest.fixture(scope="module")
def builtins():
    return compile_glsl(BUILTINS, filename="builtins.frag", precision="mediump")


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_mediump_builtins_round_each_operation_to_half(builtins, name):
    xs = np.array([0.3, -1.7, 3.14159, 12.345, 100.123, -3000.7, 1e-3, 0.0], np.float32)
    ours = getattr(builtins.functions, name)(xs)
    ref = np.array([REFERENCE[name](x) for x in xs], np.float32)
    assert np.array_equal(ours, ref, equal_nan=True), (name, ours, ref)


def test_desktop_glsl_ignores_precision_qualifiers():
    src = """#version 330
precision mediump float;
uniform float u_t;
out vec4 color;
void main() { color = vec4(fract(sin(gl_FragCoord.x * u_t) * 43758.5453)); }
"""
    u = {"u_t": 12.9898}
    a = compile_glsl(src, filename="d.frag", precision="mediump").render((16, 4), uniforms=u)
    b = compile_glsl(src, filename="d.frag").render((16, 4), uniforms=u)
    assert np.array_equal(a, b)


def test_mediump_is_for_the_scalar_backend_and_highp_is_exact():
    with pytest.raises(ValueError, match="mediump"):
        compile_glsl(BUILTINS, backend="soa", precision="mediump")
    assert compile_glsl(BUILTINS, precision="highp").precision == "exact"


@pytest.mark.gl
def test_mediump_agrees_with_llvmpipe_which_lowers_mediump(gl):
    """examples/mediump.py's sketch: softgl's mediump build gives llvmpipe's pixels, its
    float32 build does not (the fp16 hash is a different pattern)."""
    src = open(os.path.join(os.path.dirname(__file__), "..", "..", "examples", "mediump.py"),
               encoding="utf-8").read()
    sketch = src.split('SKETCH = """', 1)[1].split('"""', 1)[0]
    size = (64, 36)
    u = {"u_resolution": size, "u_time": 1.7}
    full = compile_glsl(sketch, filename="fbm.frag")
    half = compile_glsl(sketch, filename="fbm.frag", precision="mediump")
    ref = render_on_llvmpipe(gl, full, size, uniforms=u)[..., :3]
    d_half = np.abs(half.render(size, uniforms=u)[..., :3] - ref).max(axis=2)
    d_full = np.abs(full.render(size, uniforms=u)[..., :3] - ref).max(axis=2)
    assert (d_half == 0).mean() >= 0.95 and (d_half <= 1 / 255).mean() >= 0.99
    assert (d_full <= 1 / 255).mean() < 0.5


def test_mediump_example_runs(tmp_path):
    root = os.path.join(os.path.dirname(__file__), "..", "..")
    r = subprocess.run([sys.executable, os.path.join(root, "examples", "mediump.py"),
                        str(tmp_path / "m.png")], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "float32 vs mediump: largest difference" in r.stdout
    assert (tmp_path / "m.png").exists()


def test_softgl_shader_precision_mediump(tmp_path):
    src = tmp_path / "hash.frag"
    src.write_text(BUILTINS.replace("void main() { color = vec4(b_sin(1.0)); }",
                                    "void main() { color = vec4(b_fract(gl_FragCoord.x * 0.01)); }"))
    out = tmp_path / "m.npy"
    r = subprocess.run([sys.executable, "-m", "softgl", "shader", str(src), "--size", "8x2",
                        "--precision", "mediump", "--out", str(out)], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    img = np.load(out)
    want = compile_glsl(src.read_text(), filename="hash.frag",
                        precision="mediump").render((8, 2))
    assert np.isfinite(img).all() and np.array_equal(img, want)
    assert not np.array_equal(img, compile_glsl(src.read_text()).render((8, 2)))


def test_a_mediump_program_is_checked_and_traced_at_mediump():
    """check() and trace() build their variants with the program's own precision: the
    hash's product overflows half (65504) where float32 has room, and the trace shows the
    rounded values the render uses."""
    src = BUILTINS.replace("void main() { color = vec4(b_sin(1.0)); }",
                           "void main() { float v = b_fract(gl_FragCoord.x);\n"
                           "              color = vec4(v); }")
    line = next(k for k, ln in enumerate(src.splitlines(), 1) if "43758.5453" in ln)
    half = compile_glsl(src, filename="hash.frag", precision="mediump")
    full = compile_glsl(src, filename="hash.frag")
    assert full.check((8, 1)).clean
    [f] = half.check((8, 1)).findings
    # x * 43758.5453 passes 65520 from x = 1.5 on: every pixel but the first
    assert (f.line, f.rule, f.pixels) == (line, "inf", 7)
    x = f32(0.5)                                        # 21879: in half's range
    assert half.trace((0, 0), (8, 1)).assignments("v") == [float(REFERENCE["b_fract"](x))]
    assert full.trace((0, 0), (8, 1)).assignments("v") == [float(G.fract(x * f32(43758.5453)))]
    assert REFERENCE["b_fract"](x) != G.fract(x * f32(43758.5453))
    assert np.isnan(half.trace((2, 0), (8, 1)).assignments("v")[0])    # fract(inf)
