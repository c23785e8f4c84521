"""The undefined-behaviour sanitizer (``Program.check``, ``softgl check``).

One shader holds a case per rule, chosen by a uniform, each on a line
marked ``// rule: NAME``; every case fires exactly its rule, on the pixels
worked out here by hand from its inputs, at that line.  The inputs come
from gl_FragCoord and uniforms so glslang cannot fold them away.
"""

import re
import subprocess
import sys

import numpy as np
import pytest

from softgl import compile_glsl

W, H = 8, 2

RULES = """#version 330
uniform int u_rule;
uniform float u_one;
out vec4 color;
void main() {
    float x = gl_FragCoord.x - 0.5;
    float y = gl_FragCoord.y - 0.5;
    int ix = int(x);
    float r = 0.0;
    switch (u_rule) {
    case 0: r = pow(x - 2.0, 1.5); break;                 // rule: pow
    case 1: r = pow(x * 0.0, -u_one); break;              // rule: pow0
    case 2: r = sqrt(x - 3.0); break;                     // rule: sqrt
    case 3: r = inversesqrt(x - 1.0); break;              // rule: inversesqrt
    case 4: r = log(x - 1.0); break;                      // rule: log
    case 5: r = log2(x); break;                           // rule: log2
    case 6: r = asin(x - 5.0); break;                     // rule: asin
    case 7: r = acos(x * 0.5); break;                     // rule: acos
    case 8: r = acosh(x); break;                          // rule: acosh
    case 9: r = atanh(x - 1.0); break;                    // rule: atanh
    case 10: r = atan(y * 0.0, x); break;                 // rule: atan
    case 11: r = u_one / (x - 4.0); break;                // rule: division
    case 12: r = mod(u_one, x - 4.0); break;              // rule: mod
    case 13: r = float(u_rule / (ix - 4)); break;         // rule: int-division
    case 14: r = float((ix - 2) % 3); break;              // rule: int-remainder
    case 15: r = float(1 << (ix * 5)); break;             // rule: shift
    case 16: r = float(int(x * 1e9)); break;              // rule: float-to-int
    case 17: r = float(uint(x - 1.0)); break;             // rule: float-to-uint
    case 18: r = normalize(vec2(x - 3.0, 0.0)).x; break;  // rule: normalize
    case 19: r = clamp(u_one, x, 3.0); break;             // rule: clamp
    case 20: r = smoothstep(x, 2.0, u_one); break;        // rule: smoothstep
    case 21: {
        float a[4] = float[4](1.0, 2.0, 3.0, u_one);
        r = a[ix - 2];                                    // rule: index
        break; }
    case 22: {
        float s;
        if (x > 2.0) s = 1.0;
        r = s;                                            // rule: uninitialised
        break; }
    case 23: {
        float big = 1e30 * float(ix == 0);
        r = dot(vec2(big, -big), vec2(1e30 * u_one));     // rule: nan
        break; }
    case 24: r = exp(x * 20.0); break;                    // rule: inf
    }
    color = vec4(r, 0.0, 0.0, 1.0);
}
"""

LINES = {m.group(1): RULES[:m.start()].count("\n") + 1
         for m in re.finditer(r"// rule: ([\w-]+)", RULES)}

# case -> (marker, rule id, message start, columns it fires in, example inputs)
CASES = [
    (0, "pow", "pow", "pow(x, y) with x < 0", [0, 1], {"x": -2.0, "y": 1.5}),
    (1, "pow0", "pow", "pow(x, y) with x = 0 and y <= 0", range(W), {"x": 0.0, "y": -1.0}),
    (2, "sqrt", "sqrt", "sqrt(x) with x < 0", [0, 1, 2], {"x": -3.0}),
    (3, "inversesqrt", "inversesqrt", "inversesqrt(x) with x <= 0", [0, 1], {"x": -1.0}),
    (4, "log", "log", "log(x) with x <= 0", [0, 1], {"x": -1.0}),
    (5, "log2", "log2", "log2(x) with x <= 0", [0], {"x": 0.0}),
    (6, "asin", "asin", "asin(x) with |x| > 1", [0, 1, 2, 3, 7], {"x": -5.0}),
    (7, "acos", "acos", "acos(x) with |x| > 1", [3, 4, 5, 6, 7], {"x": 1.5}),
    (8, "acosh", "acosh", "acosh(x) with x < 1", [0], {"x": 0.0}),
    (9, "atanh", "atanh", "atanh(x) with |x| >= 1", [0, 2, 3, 4, 5, 6, 7], {"x": -1.0}),
    (10, "atan", "atan", "atan(y, x) with x = 0 and y = 0", [0], {"y": 0.0, "x": 0.0}),
    (11, "division", "division", "a / b with b = 0", [4], {"a": 1.0, "b": 0.0}),
    (12, "mod", "division", "mod(a, b) with b = 0", [4], {"a": 1.0, "b": 0.0}),
    (13, "int-division", "int-division", "a / b with b = 0 (integers)", [4], {"a": 13, "b": 0}),
    (14, "int-remainder", "int-remainder", "a % b with a < 0 or b < 0", [0, 1], {"a": -2, "b": 3}),
    (15, "shift", "shift", "a << b with b < 0 or b >= 32", [7], {"a": 1, "b": 35}),
    (16, "float-to-int", "float-to-int", "int(x) with x outside", [3, 4, 5, 6, 7], {"x": 3e9}),
    (17, "float-to-uint", "float-to-int", "uint(x) with x outside", [0], {"x": -1.0}),
    (18, "normalize", "normalize", "normalize(v) with v = 0", [3], {}),
    (19, "clamp", "clamp", "clamp(x, minVal, maxVal) with minVal > maxVal", [4, 5, 6, 7],
     {"x": 1.0, "minVal": 4.0, "maxVal": 3.0}),
    (20, "smoothstep", "smoothstep", "smoothstep(edge0, edge1, x) with edge0 >= edge1",
     [2, 3, 4, 5, 6, 7], {"edge0": 2.0, "edge1": 2.0, "x": 1.0}),
    (21, "index", "index", "index i outside [0, 3] of a float[4]", [0, 1, 6, 7], {"i": -2}),
    (22, "uninitialised", "uninitialised", "read of s before", [0, 1, 2], {}),
    (23, "nan", "nan", "dot gave NaN from finite inputs", [0], {}),
    (24, "inf", "inf", "exp(x) overflowed to infinity", [5, 6, 7], {"x": 100.0}),
]


@pytest.fixture(scope="module")
def rules():
    return compile_glsl(RULES, filename="rules.frag")


@pytest.mark.parametrize("case", CASES, ids=[c[1] for c in CASES])
def test_each_rule_fires_alone_at_its_line(rules, case):
    k, marker, rule, message, cols, inputs = case
    report = rules.check((W, H), uniforms={"u_rule": k, "u_one": 1.0})
    assert [(f.line, f.rule) for f in report.findings] == [(LINES[marker], rule)], str(report)
    f = report.findings[0]
    assert f.message.startswith(message)
    assert f.pixels == len(list(cols)) * H
    # the example: the first pixel in row-major order from the top, in window coordinates
    assert f.example == (min(cols), H - 1)
    for name, want in inputs.items():
        assert f.inputs[name] == pytest.approx(want, rel=1e-6), (name, f.inputs)
    assert not report.clean and f"line {f.line}:" in str(report)


def test_no_rule_no_findings_and_the_image_is_the_normal_builds(rules):
    u = {"u_rule": -1, "u_one": 1.0}
    report = rules.check((W, H), uniforms=u)
    assert report.clean and report.findings == []
    assert "no undefined behaviour found" in str(report)
    # a case that fires: the checked build renders what the normal build renders
    u = {"u_rule": 24, "u_one": 1.0}
    assert np.array_equal(rules.check((W, H), uniforms=u).image, rules.render((W, H), uniforms=u))


def test_findings_do_not_depend_on_threads(rules):
    u = {"u_rule": 9, "u_one": 1.0}
    one = rules.check((W, 16), uniforms=u, threads=1).findings
    three = rules.check((W, 16), uniforms=u, threads=3).findings
    assert one == three and one[0].pixels == 7 * 16


def test_the_normal_build_has_no_checks(rules):
    # render() runs the program's own module: the checks live in a separate one
    assert "R.hit" not in rules.path.read_text()
    assert "R.hit" in rules._checked.path.read_text()


MESH_VERT = """#version 330
in vec2 in_pos;
out float v_t;
void main() {
    v_t = in_pos.x;
    gl_Position = vec4(in_pos, 0.0, 1.0);
}
"""

MESH_FRAG = """#version 330
in float v_t;
out vec4 color;
void main() {
    color = vec4(sqrt(v_t), 0.0, 0.0, 1.0);
}
"""


def test_a_mesh_program_checks_its_fragment_stage():
    prog = compile_glsl(MESH_FRAG, MESH_VERT, filename="mesh.frag")
    quad = np.array([[-1, -1], [1, -1], [1, 1], [-1, -1], [1, 1], [-1, 1]], np.float32)
    report = prog.check((8, 4), {"in_pos": quad})
    [f] = report.findings
    assert (f.line, f.rule) == (5, "sqrt")
    # v_t = NDC x at the pixel centre: negative in the left half
    assert f.pixels == 4 * 4 and f.example == (0, 3)
    assert f.inputs["x"] == pytest.approx(-0.875)


def test_the_command_line_reports_and_exits_1(tmp_path):
    src = tmp_path / "bad.frag"
    src.write_text("#version 330\nuniform float u_k;\nout vec4 c;\nvoid main() {\n"
                   "    c = vec4(log(gl_FragCoord.x - u_k));\n}\n")
    run = [sys.executable, "-m", "softgl", "check", str(src), "--size", "4x2"]
    res = subprocess.run(run + ["--set", "u_k=1.5"], capture_output=True, text=True)
    assert res.returncode == 1, res.stderr
    assert "line 5: log(x) with x <= 0: 4 pixels (50%), e.g. (0, 1): x = -1" in res.stdout
    assert "5 | c = vec4(log(gl_FragCoord.x - u_k));" in res.stdout
    res = subprocess.run(run + ["--set", "u_k=0"], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "no undefined behaviour found in 4x2 pixels" in res.stdout
    res = subprocess.run([sys.executable, "-m", "softgl", "check", str(tmp_path / "none.frag")],
                         capture_output=True, text=True)
    assert res.returncode == 2 and "none.frag" in res.stderr


class _Checking:
    """A program whose render(), draw() and shade_visible() run check() too, keeping the reports."""

    def __init__(self, prog, reports):
        self._prog, self._reports = prog, reports
        self._mesh = None

    def __getattr__(self, name):
        return getattr(self._prog, name)

    def render(self, size, mask=None, **kw):
        report = self._prog.check(size, **kw)
        self._reports.append(report)
        return report.image

    def draw(self, size, attributes, indices=None, **kw):
        report = self._prog.check(size, attributes, indices, **kw)
        self._reports.append(report)
        return kw.get("target")

    def vertices(self, attributes, indices=None, *, uniforms=None, textures=None):
        self._mesh = (attributes, indices, dict(uniforms or {}), dict(textures or {}))
        return self._prog.vertices(attributes, indices, uniforms=uniforms, textures=textures)

    def shade_visible(self, fragments, vertices, *, target, uniforms=None, textures=None):
        # the whole mesh checked with both stages' uniforms and textures, then shaded as asked
        attributes, indices, vu, vt = self._mesh
        h, w = fragments.tri_id.shape
        self._reports.append(self._prog.check((w, h), attributes, indices,
                                              uniforms={**vu, **(uniforms or {})},
                                              textures={**vt, **(textures or {})}))
        return self._prog.shade_visible(fragments, vertices, target=target, uniforms=uniforms,
                                        textures=textures)


def test_the_papers_shaders_check_clean():
    """No false reports on the project's own GLSL: the whole frame from the originals,
    every program and pass through check(), with the frame's own uniforms and textures."""
    from softgl.scenes import ColdPlace
    from softgl.scenes.pipeline import Renderer

    renderer = Renderer(ColdPlace(shaders="glsl", width=48, height=27, terrain_resolution=24,
                                  water_resolution=8))
    reports = []
    stages = renderer.stages
    stages.progs = {k: _Checking(p, reports) for k, p in stages.progs.items()}
    frame = renderer.render(2.0)
    names = sorted({r.filename for r in reports})
    assert names == ["aurora.frag", "snow.frag", "terrain.frag", "water.frag"]
    assert [str(r) for r in reports if not r.clean] == []
    # the checks ran on a real frame: sky, terrain and water, not one colour
    assert frame.std(axis=(0, 1))[:3].min() > 0.02
