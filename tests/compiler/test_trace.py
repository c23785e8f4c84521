"""Per-pixel traces (``Program.trace``, ``final_values``, ``softgl debug``).

Every traced value is checked against a second computation: the shader's
own functions called through ``program.functions``, float32 arithmetic
done here, and llvmpipe running the same source, which writes the traced
variables out as its colour.
"""

import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from softgl import compile_glsl
from softgl.compiler.reference import render_on_llvmpipe

SRC = """#version 330
uniform float u_k;
uniform int u_n;
out vec4 color;
struct Light { vec3 dir; float power; };
float wave(float x, int n) {
    float s = 0.0;
    for (int i = 1; i <= n; i++) {
        s += sin(x * float(i)) / float(i);
    }
    return s;
}
void bump(inout vec2 p, out float k) {
    p *= 2.0;
    k = p.x + p.y;
}
void main() {
    vec2 uv = gl_FragCoord.xy / vec2(16.0, 8.0);
    float h = wave(uv.x * u_k, u_n);
    Light l = Light(normalize(vec3(uv, 1.0)), 2.0);
    float w[3] = float[3](h, uv.x, uv.y);
    mat2 m = mat2(uv.x, uv.y, -uv.y, uv.x);
    vec2 q = m * uv;
    float k;
    bump(q, k);
    color = vec4(h, l.power * l.dir.z, w[2], k);
}
"""
SIZE = (16, 8)
U = {"u_k": 2.5, "u_n": 6}
f32 = np.float32


@pytest.fixture(scope="module")
def prog():
    return compile_glsl(SRC, filename="wave.frag")


def test_a_trace_lists_assignments_calls_passes_and_returns_in_order(prog):
    t = prog.trace((5, 2), SIZE, uniforms=U)
    kinds = [(e.kind, e.name) for e in t.events if e.kind != "pass"]
    assert kinds[:4] == [("call", "main"), ("assign", "uv"), ("call", "wave"), ("assign", "s")]
    uv = (float(f32(5.5) / f32(16)), float(f32(2.5) / f32(8)))
    assert t.assignments("uv") == [uv]
    call = next(e for e in t.events if e.kind == "call" and e.name == "wave")
    assert call.value == {"x": float(f32(uv[0]) * f32(2.5)), "n": 6} and call.line == 6
    # six passes that run the body, the seventh fails the test; s after each pass
    passes = [e for e in t.events if e.kind == "pass"]
    assert [e.value for e in passes] == [1, 2, 3, 4, 5, 6, 7] and {e.line for e in passes} == {8}
    assert t.assignments("i") == [1, 2, 3, 4, 5, 6, 7]
    x = f32(call.value["x"])
    # the function itself, through program.functions (a separate kernel), gives the return
    ret = next(e for e in t.events if e.kind == "return" and e.function == "wave")
    assert ret.value == float(prog.functions.wave(f32([x]), np.int32([6]))[0])
    assert t.assignments("h") == [ret.value]
    assert len(t.assignments("s")) == 7 and t.assignments("s")[-1] == ret.value
    # depth: wave's body one level below main
    assert {e.depth for e in t.events if e.function == "wave" and e.kind != "call"} == {1}


def test_structs_arrays_matrices_and_out_parameters_in_a_trace(prog):
    t = prog.trace((5, 2), SIZE, uniforms=U)
    uv = t.assignments("uv")[0]
    [light] = t.assignments("l")
    assert light["power"] == 2.0 and len(light["dir"]) == 3
    n = np.array([uv[0], uv[1], 1.0], np.float64)
    assert np.allclose(light["dir"], n / np.linalg.norm(n), atol=1e-6)
    h = t.assignments("h")[0]
    assert t.assignments("w") == [[h, uv[0], uv[1]]]
    assert t.assignments("m") == [((uv[0], uv[1]), (-uv[1], uv[0]))]
    q0 = t.assignments("q")[0]
    bump = next(e for e in t.events if e.kind == "call" and e.name == "bump")
    assert bump.value["p"] == q0
    # inside bump: p doubled, k its sum; back in main: q and k take the written values
    p2 = t.assignments("p")[-1]
    assert p2 == (float(f32(q0[0]) * 2), float(f32(q0[1]) * 2))
    assert t.assignments("k")[-1] == float(f32(p2[0]) + f32(p2[1]))
    assert t.assignments("q")[-1] == p2
    # the trace's outputs are the normal build's pixel, bit for bit
    img = prog.render(SIZE, uniforms=U)
    assert t.outputs["color"] == tuple(float(v) for v in img[SIZE[1] - 1 - 2, 5])


def test_the_table_summarises_long_loops(prog):
    t = prog.trace((3, 1), SIZE, uniforms=dict(U, u_n=40))
    short, full = t.format(), t.format(full=True)
    assert "loop pass 1" in short and "loop pass 2" in short and "loop pass 41" in short
    assert "loop pass 20" not in short and "loop pass 20" in full
    assert "... passes 3 to 39 of the loop at line 8" in short
    assert len(full.splitlines()) > len(short.splitlines()) + 100


def test_a_trace_past_its_limit_is_cut_and_says_so(prog):
    t = prog.trace((0, 0), SIZE, uniforms=dict(U, u_n=400_000))
    assert t.truncated and "cut at the trace limit" in str(t)
    assert [e.value for e in t.events if e.kind == "pass"][:3] == [1, 2, 3]


def test_final_values_match_the_traces_and_do_not_depend_on_threads(prog):
    vals, written = prog.final_values("h", SIZE, uniforms=U, threads=1)
    assert vals.shape == (8, 16, 1) and written.all()
    for x, y in [(0, 0), (5, 2), (15, 7)]:
        assert vals[SIZE[1] - 1 - y, x, 0] == prog.trace((x, y), SIZE, uniforms=U).assignments("h")[-1]
    again, _ = prog.final_values("h", SIZE, uniforms=U, threads=3)
    assert np.array_equal(vals, again)
    q, _ = prog.final_values("q", SIZE, uniforms=U)
    assert q.shape == (8, 16, 2)


@pytest.mark.gl
def test_traced_values_agree_with_llvmpipe_writing_them_as_colour(gl, prog):
    ref = render_on_llvmpipe(gl, prog, SIZE, uniforms=U)
    h, _ = prog.final_values("h", SIZE, uniforms=U)
    k, _ = prog.final_values("k", SIZE, uniforms=U)
    assert np.abs(h[..., 0] - ref[..., 0]).max() < 1e-5      # sin: llvmpipe's own, ulps apart
    assert np.abs(k[..., 0] - ref[..., 3]).max() < 1e-6
    t = prog.trace((5, 2), SIZE, uniforms=U)
    [light] = t.assignments("l")
    assert abs(light["power"] * light["dir"][2] - ref[SIZE[1] - 1 - 2, 5, 1]) < 1e-6


def _softgl(*args, cwd):
    return subprocess.run([sys.executable, "-m", "softgl", *args], capture_output=True,
                          text=True, cwd=cwd)


def test_softgl_debug_prints_a_trace_and_pictures_a_variable(tmp_path):
    src = tmp_path / "wave.frag"
    src.write_text(SRC)
    res = _softgl("debug", str(src), "--pixel", "5,2", "--size", "16x8", "--set", "u_k=2.5",
                  "--set", "u_n=6", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "wave.frag: pixel (5, 2), gl_FragCoord.xy = (5.5, 2.5)" in res.stdout
    assert "call wave(x=" in res.stdout and "loop pass 7" in res.stdout
    assert "output color = (" in res.stdout
    out = tmp_path / "h.png"
    res = _softgl("debug", str(src), "--var", "h", "--size", "16x8", "--set", "u_k=2.5",
                  "--set", "u_n=6", "--out", str(out), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "h: " in res.stdout and "over 128 written pixels" in res.stdout
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape == (8, 16, 3) and img.std() > 10
    res = _softgl("debug", str(src), "--var", "nothing", "--size", "16x8", cwd=tmp_path)
    assert res.returncode == 2 and "no variable named 'nothing'" in res.stderr
    res = _softgl("debug", str(src), "--pixel", "16,0", "--size", "16x8", cwd=tmp_path)
    assert res.returncode == 2 and "outside the 16x8 image" in res.stderr
    for bad, says in [(["--var", "../h"], "expected a GLSL variable name"),
                      ([], "takes --pixel X,Y"), (["--pixel", "1,2", "--var", "h"], "takes --pixel"),
                      (["--pixel", "1"], "expected X,Y")]:
        res = _softgl("debug", str(src), *bad, cwd=tmp_path)
        assert res.returncode == 2 and says in res.stderr, (bad, res.stderr)
    assert not os.path.exists(tmp_path / "renders")


def test_main_shows_the_inputs(prog):
    t = prog.trace((5, 2), SIZE, uniforms=U)
    main = t.events[0]
    assert (main.kind, main.name) == ("call", "main")
    assert main.value["gl_FragCoord"][:2] == (5.5, 2.5)


MESH_VERT = """#version 330
in vec2 in_pos;
in float in_t;
out float v_t;
void main() {
    v_t = in_t;
    gl_Position = vec4(in_pos, 0.5 * in_t, 1.0);
}
"""

MESH_FRAG = """#version 330
in float v_t;
out vec4 color;
void main() {
    float g = v_t * v_t;
    color = vec4(g, v_t, 0.0, 1.0);
}
"""


@pytest.mark.parametrize("forward", [False, True])
def test_a_draw_traces_each_fragment_at_the_pixel(forward, monkeypatch):
    prog = compile_glsl(MESH_FRAG, MESH_VERT, filename="mesh.frag")
    monkeypatch.setattr(type(prog), "_force_forward", forward)
    # two quads over the whole target: the first at z = 0.25, the second (drawn later) at
    # z = -0.25, nearer
    quad = np.array([[-1, -1], [1, -1], [1, 1], [-1, -1], [1, 1], [-1, 1]], np.float32)
    pos = np.concatenate([quad, quad])
    t = np.array([0.5] * 6 + [-0.5] * 6, np.float32)
    tr = prog.trace((3, 1), (8, 4), {"in_pos": pos, "in_t": t})
    mains = [e for e in tr.events if e.kind == "call" and e.name == "main"]
    gs = tr.assignments("g")
    # the visibility buffer shades the winning fragment once; forward shading shades both,
    # in submission order (the nearer one passes the depth test after the first)
    assert [m.value["v_t"] for m in mains] == ([0.5, -0.5] if forward else [-0.5])
    assert gs[-1] == 0.25
    assert tr.outputs["color"] == (0.25, -0.5, 0.0, 1.0)
    miss = prog.trace((3, 1), (8, 4), {"in_pos": quad[:3] * 0.1, "in_t": t[:3]})
    assert miss.events == [] and "no fragment was shaded there" in str(miss)
