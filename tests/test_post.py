"""ColdPlace(post=[...]): a user's own full-screen passes after the paper's."""

import os
import pickle
import subprocess
import sys

import numpy as np
import pytest
from numba import njit

import softgl
from softgl import ColdPlace, PostPass, Renderer
from softgl.compiler import GLSLError, compile_glsl
from softgl.compiler.reference import render_on_llvmpipe
from softgl.texture import texture

ROOT = os.path.join(os.path.dirname(__file__), "..")
SMALL = dict(width=48, height=27, terrain_resolution=16, water_resolution=8)

INVERT = """#version 330
uniform sampler2D u_frame;
uniform vec2 u_resolution;
out vec4 color;
void main() { color = vec4(1.0 - texture(u_frame, gl_FragCoord.xy / u_resolution).rgb, 1.0); }
"""

# a vignette with a half-texel offset, so the lookups blend neighbours (bilinear)
VIGNETTE = """#version 330
uniform sampler2D u_frame;
uniform vec2 u_resolution;
uniform float u_strength;
out vec4 color;
void main() {
    vec2 uv = (gl_FragCoord.xy + vec2(0.5, 0.0)) / u_resolution;
    vec2 d = uv - 0.5;
    color = vec4(texture(u_frame, uv).rgb * (1.0 - u_strength * dot(d, d)), 1.0);
}
"""


def close(a, b):
    """Equal to a few float32 ulps: a lookup at a texel's centre blends its neighbours by
    the rounding of (c + 0.5) / w * w - 0.5 (weights of about 1e-7)."""
    return np.abs(np.asarray(a) - np.asarray(b)).max() < 1e-6


@pytest.fixture(scope="module")
def plain():
    return Renderer(ColdPlace(**SMALL)).render(1.5)


def test_a_glsl_post_pass_reads_the_frame_so_far(plain):
    frame = Renderer(ColdPlace(**SMALL, post=[INVERT])).render(1.5)
    assert close(frame[..., :3], np.float32(1.0) - plain[..., :3])
    assert (frame[..., 3] == 1.0).all()


def test_post_passes_run_in_order_and_take_uniforms_by_name(plain):
    twice = Renderer(ColdPlace(**SMALL, post=[INVERT, INVERT])).render(1.5)
    assert close(twice[..., :3], plain[..., :3])
    off = PostPass(VIGNETTE, uniforms={"u_strength": 0.0})
    on = PostPass(VIGNETTE, uniforms={"u_strength": 2.0})
    a = Renderer(ColdPlace(**SMALL, post=[off])).render(1.5)
    b = Renderer(ColdPlace(**SMALL, post=[on])).render(1.5)
    assert (b[..., :3] <= a[..., :3]).all() and (b[..., :3] < a[..., :3]).mean() > 0.5


@pytest.mark.gl
def test_a_post_pass_gives_llvmpipes_pixels_on_the_same_frame(gl, plain):
    """The pass through the scene against llvmpipe running it on the frame it read."""
    u = {"u_strength": 1.5}
    ours = Renderer(ColdPlace(**SMALL, post=[PostPass(VIGNETTE, uniforms=u)])).render(1.5)
    prog = compile_glsl(VIGNETTE)
    tex = gl.texture(plain, filter="linear", wrap="clamp_to_edge")
    ref = render_on_llvmpipe(gl, prog, (SMALL["width"], SMALL["height"]),
                             uniforms=dict(u, u_resolution=(48.0, 27.0)), textures={"u_frame": tex})
    # the half-texel offset's bilinear blend to an ulp or so (measured: 6e-8 at most,
    # 99.7% of values equal)
    assert np.abs(ours - ref).max() < 1e-6
    assert (ours == ref).mean() > 0.95


@njit
def _invert(x, y, u):
    frame, t, w, h = u
    r, g, b, a = texture(frame, x / w, y / h)
    return np.float32(1.0) - r, np.float32(1.0) - g, np.float32(1.0) - b, np.float32(1.0)


def test_an_njit_post_pass_is_the_same_pass(plain):
    fn = PostPass(_invert, uniforms=(np.float32(48.0), np.float32(27.0)))
    a = Renderer(ColdPlace(**SMALL, post=[fn])).render(1.5)
    b = Renderer(ColdPlace(**SMALL, post=[INVERT])).render(1.5)
    assert np.array_equal(a, b)


def test_discarded_pixels_keep_the_frame(plain):
    left = INVERT.replace("void main() {", "void main() {\n    if (gl_FragCoord.x < 24.0) discard;")
    frame = Renderer(ColdPlace(**SMALL, post=[left])).render(1.5)
    assert np.array_equal(frame[:, :24], plain[:, :24])
    assert close(frame[:, 24:, :3], np.float32(1.0) - plain[:, 24:, :3])


def test_out_timings_pickling_and_the_glsl_scene(plain, tmp_path):
    scene = ColdPlace(**SMALL, post=[INVERT])
    out = np.empty((27, 48, 4), np.float32)
    timings = {}
    r = Renderer(scene).render(1.5, timings=timings, out=out)
    assert r is out and close(out[..., :3], np.float32(1.0) - plain[..., :3])
    assert timings["post"] > 0 and timings["frame"] >= timings["post"]
    again = pickle.loads(pickle.dumps(scene))
    assert np.array_equal(Renderer(again).render(1.5), out)
    g = ColdPlace(**SMALL, shaders="glsl", post=[INVERT])
    gl_frame = Renderer(g).render(1.5)
    g_plain = Renderer(ColdPlace(**SMALL, shaders="glsl")).render(1.5)
    assert close(gl_frame[..., :3], np.float32(1.0) - g_plain[..., :3])


def test_bad_post_passes_are_clear_errors():
    with pytest.raises(ValueError, match="one sampler2D; this shader has 0"):
        ColdPlace(**SMALL, post=["#version 330\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"])
    two = INVERT.replace("uniform sampler2D u_frame;", "uniform sampler2D u_frame, u_other;")
    with pytest.raises(ValueError, match=r"has 2 \(u_frame, u_other\)"):
        ColdPlace(**SMALL, post=[two])
    with pytest.raises(GLSLError, match="post.frag"):
        ColdPlace(**SMALL, post=["#version 330\nvoid main() { nope }\n"])
    with pytest.raises(ValueError, match="GLSL source .* or an @njit"):
        ColdPlace(**SMALL, post=[3])
    with pytest.raises(ValueError, match="dict by GLSL name"):
        PostPass(INVERT, uniforms=(1.0,))
    with pytest.raises(ValueError, match="a list of post passes"):
        ColdPlace(**SMALL, post=3.5)


def test_animate_records_a_post_pass_by_digest():
    from softgl.animate import scene_description

    d = scene_description(ColdPlace(**SMALL, post=[PostPass(INVERT, filename="inv.frag")]))
    assert d["post"].startswith("(PostPass(inv.frag sha256 ") and "void main" not in d["post"]
    d2 = scene_description(ColdPlace(**SMALL, post=[PostPass(_invert, uniforms=(1.0, 1.0))]))
    assert "_invert code sha256" in d2["post"]
    # a scene without post passes records what it did before they existed (resume works
    # across the change)
    assert "post" not in scene_description(ColdPlace(**SMALL))


def test_softgl_render_post(tmp_path):
    src = tmp_path / "invert.frag"
    src.write_text(INVERT)
    out = tmp_path / "f.npy"
    base = [sys.executable, "-m", "softgl", "render", "--size", "48x27", "--terrain-resolution",
            "16", "--water-resolution", "8", "--time", "1.5", "--quiet"]
    r = subprocess.run(base + ["--post", str(src), "--out", str(out)], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    plain = tmp_path / "p.npy"
    assert subprocess.run(base + ["--out", str(plain)], capture_output=True).returncode == 0
    a, b = np.load(out), np.load(plain)
    assert close(a[..., :3], np.float32(1.0) - b[..., :3])
    bad = tmp_path / "bad.frag"
    bad.write_text("#version 330\nvoid main() { nope }\n")
    r = subprocess.run(base + ["--post", str(bad), "--out", str(tmp_path / "x.png")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "bad.frag" in r.stderr and not (tmp_path / "x.png").exists()


def test_post_pass_example_runs(tmp_path):
    r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "post_pass.py"),
                        str(tmp_path / "p.png")], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "p.png").exists()
    with open(os.path.join(ROOT, "examples", "post_pass.py"), encoding="utf-8") as f:
        assert len(f.read().splitlines()) < 30
