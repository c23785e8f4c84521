"""The whole frame from the paper's GLSL originals through softgl's compiler.

``ColdPlace(shaders="glsl")`` compiles terrain.vert/.frag, water.vert/.frag,
aurora.frag and snow.frag and draws them the way the llvmpipe reference
does.  Its frame is compared with the hand ports' frame (a second, separate
implementation of the same formulas) and with llvmpipe running the same
source.
"""

import numpy as np
import pytest

from softgl import compile_glsl
from softgl.camera import Camera
from softgl.compiler import Unsupported
from softgl.raster import MeshFragments, VisibilityBuffer, rasterize
from softgl.reference.scene import GLColdPlace
from softgl.scenes import ColdPlace
from softgl.scenes.glsl_frame import GLSLRenderer
from softgl.scenes.pipeline import Renderer
from tests.conftest import image_report

SMALL = dict(width=80, height=45, terrain_resolution=48, water_resolution=12)


def frames(t, **kw):
    ports = Renderer(ColdPlace(**SMALL, **kw)).render(t)
    glsl = Renderer(ColdPlace(shaders="glsl", **SMALL, **kw))
    assert isinstance(glsl, GLSLRenderer)
    return glsl.render(t), ports


@pytest.mark.parametrize("t", [0.5, 3.0])
def test_the_frame_from_the_glsl_originals_matches_the_hand_ports(t):
    glsl, ports = frames(t)
    mae, _, psnr = image_report(f"compiled GLSL vs hand ports t={t}", glsl, ports)
    assert psnr >= 60.0 and mae <= 1e-5
    # a real frame: sky, terrain and water, not one colour
    assert glsl.std(axis=(0, 1))[:3].min() > 0.02


@pytest.mark.parametrize("kw", [
    dict(passes=("terrain", "sky")),
    dict(passes=("terrain", "water", "reflection", "refraction")),
    dict(camera=Camera(eye=(0.0, -0.3, 1.0), target=(0.0, -0.3, -2.0))),   # below the water
])
def test_passes_and_cameras_agree_with_the_hand_ports(kw):
    glsl, ports = frames(1.25, **kw)
    mae, _, psnr = image_report(f"compiled GLSL vs hand ports {kw}", glsl, ports)
    assert psnr >= 60.0 and mae <= 1e-5


@pytest.mark.gl
def test_the_frame_from_the_glsl_originals_matches_llvmpipe(gl):
    scene = ColdPlace(shaders="glsl", **SMALL)
    ours = Renderer(scene).render(2.0)
    ref = GLColdPlace(gl, scene)
    theirs = ref.render(2.0)
    ref.release()
    mae, _, psnr = image_report("compiled GLSL vs llvmpipe", ours[..., :3], theirs[..., :3])
    assert mae <= 1 / 255 and psnr >= 40.0


def test_a_bad_shader_source_is_rejected():
    with pytest.raises(ValueError, match="shaders must be one of ports, glsl"):
        ColdPlace(width=16, height=9, shaders="hlsl")


TRI_VERT = """#version 330
in vec3 in_pos;
uniform float u_shade;
out float v_shade;
void main() { v_shade = u_shade; gl_Position = vec4(in_pos, 1.0); }
"""
TRI_FRAG = """#version 330
in float v_shade;
out vec4 color;
void main() { color = vec4(v_shade, 0.0, 0.0, 1.0); }
"""


def test_draws_into_one_visibility_buffer_share_its_depth():
    prog = compile_glsl(TRI_FRAG, TRI_VERT, filename="tri.frag")
    # a triangle over the left half at depth 0.5, then one over all at depth 0
    # (nearer) whose right part lies behind a third draw's quad
    left = np.float32([[-1, -1, 0.0], [0, -1, 0.0], [0, 1, 0.0]])
    full = np.float32([[-1, -1, 0.2], [3, -1, 0.2], [-1, 3, 0.2]])
    size = (8, 4)
    target = np.zeros((4, 8, 4), np.float32)
    vis = VisibilityBuffer(*size)
    out = prog.draw(size, {"in_pos": left}, uniforms={"u_shade": 0.25}, target=target, vis=vis)
    assert out is target and vis.next_id == 1
    prog.draw(size, {"in_pos": full}, uniforms={"u_shade": 0.5}, target=target, vis=vis)
    assert vis.next_id == 2                 # the second draw's triangle got id 1
    # the full-screen triangle lies behind the left one (z 0.2 > 0.0): it wins
    # everywhere but there
    red, ids = target[..., 0], vis.tri_id
    assert (ids == 0).sum() >= 4 and (ids == 1).sum() >= 16 and (ids >= 0).all()
    np.testing.assert_array_equal(red[ids == 0], 0.25)
    np.testing.assert_array_equal(red[ids == 1], 0.5)
    assert (ids[:, 4:] == 1).all()
    # the same two draws without the shared buffer: the second one covers all
    alone = prog.draw(size, {"in_pos": full}, uniforms={"u_shade": 0.5})
    np.testing.assert_array_equal(alone[..., 0], 0.5)


def test_draw_into_a_target_checks_its_arguments():
    prog = compile_glsl(TRI_FRAG, TRI_VERT, filename="tri.frag")
    pos = np.float32([[-1, -1, 0], [1, -1, 0], [-1, 1, 0]])
    with pytest.raises(ValueError, match=r"target must be an \(4, 8, 4\) float32 array"):
        prog.draw((8, 4), {"in_pos": pos}, uniforms={"u_shade": 1.0},
                  target=np.zeros((4, 8, 3), np.float32))
    with pytest.raises(ValueError, match="vis is 4x4, the draw 8x4"):
        prog.draw((8, 4), {"in_pos": pos}, uniforms={"u_shade": 1.0}, vis=VisibilityBuffer(4, 4))


IDS_VERT = """#version 330
in float in_z;
flat out float v_id;
// triangle t covers pixel t of a 1-pixel-high image: vertices 3t, 3t + 1, 3t + 2
uniform float u_width;
void main() {
    int t = gl_VertexID / 3;
    int c = gl_VertexID % 3;
    float x0 = float(t) / u_width * 2.0 - 1.0;
    float dx = 2.0 / u_width;
    vec2 p = c == 0 ? vec2(x0, -1.0) : c == 1 ? vec2(x0 + dx, -1.0) : vec2(x0, 3.0);
    v_id = float(gl_VertexID);
    gl_Position = vec4(p, in_z, 1.0);
}
"""
IDS_FRAG = """#version 330
flat in float v_id;
out vec4 color;
void main() { color = vec4(v_id, 0.0, 0.0, 1.0); }
"""


@pytest.mark.parametrize("backend", ["scalar", "soa"])
def test_gl_vertex_id_counts_the_whole_draw_when_its_vertices_run_in_parts(backend):
    # 9000 vertices: the vertex stage runs in one range per thread
    prog = compile_glsl(IDS_FRAG, IDS_VERT, filename="ids.frag", backend=backend)
    n_tri = 3000
    z = np.zeros((3 * n_tri, 1), np.float32)
    for threads in (1, 2, 3):
        img = prog.draw((n_tri, 1), {"in_z": z}, uniforms={"u_width": float(n_tri)},
                        threads=threads)
        # flat: the provoking (last) vertex of triangle t, 3t + 2
        np.testing.assert_array_equal(img[0, :, 0], 3 * np.arange(n_tri, dtype=np.float32) + 2)


def test_bench_scene_times_every_pass_three_ways(gl, capsys):
    from softgl.bench_glsl import run_scene_bench

    res = run_scene_bench(size=(32, 18), repeat=1, gl=gl)
    frame = res["passes"]["frame"]
    assert len(frame) == 3 and all(ms > 0 for ms in frame.values())
    assert set(res["passes"]["snow"]) == set(frame)             # every renderer has each pass
    # the coverage pass: the compiled frame and the hand ports run the same passes; llvmpipe
    # rasterizes inside its draws
    assert set(res["passes"]["raster"]) == {"compiled GLSL", "hand ports"}
    assert float(res["psnr_ports"]) >= 60.0 and float(res["psnr_gl"]) >= 40.0
    text = capsys.readouterr().out
    assert "compiled vs gl" in text and "against the hand ports" in text


def test_bench_scene_from_the_command_line_without_gl(capsys):
    from softgl.cli import main

    assert main(["bench", "--glsl", "scene", "--size", "16x9", "--frames", "1", "--no-gl"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("ColdPlace 16x9")
    assert lines[1].split()[3:5] == ["compiled", "GLSL"] and "llvmpipe" not in lines[1]


GRAD_VERT = """#version 330
in vec3 in_pos;
in vec3 in_col;
uniform float u_gain;
out vec3 v_col;
void main() { v_col = in_col * u_gain; gl_Position = vec4(in_pos, 1.0 + 0.5 * in_pos.x); }
"""
GRAD_FRAG = """#version 330
in vec3 v_col;
uniform float u_bias;
out vec4 color;
void main() { color = vec4(v_col + u_bias, 1.0); }
"""


@pytest.mark.parametrize("backend", ["scalar", "soa"])
def test_vertices_rasterize_shade_visible_is_draw(backend):
    prog = compile_glsl(GRAD_FRAG, GRAD_VERT, filename="grad.frag", backend=backend)
    rng = np.random.default_rng(3)
    pos = rng.uniform(-1.2, 1.2, (30, 3)).astype(np.float32)
    col = rng.uniform(0, 1, (30, 3)).astype(np.float32)
    idx = rng.integers(0, 30, (10, 3)).astype(np.int32)
    size, u = (24, 16), {"u_gain": 0.75, "u_bias": 0.125}
    whole = prog.draw(size, {"in_pos": pos, "in_col": col}, idx, uniforms=u)
    # a first mesh in the same buffer: the second one's ids follow, its pixels are its own
    vis = VisibilityBuffer(*size)
    far = np.concatenate([pos[idx[:3].ravel(), :2], np.full((9, 2), [0.9, 1.0])], 1)
    rasterize(vis, far.astype(np.float32), np.arange(9, dtype=np.int32).reshape(3, 3))
    first = vis.next_id
    target = np.full((16, 24, 4), -1.0, np.float32)
    verts = prog.vertices({"in_pos": pos, "in_col": col}, idx, uniforms=u)
    rasterize(vis, verts.pos_clip, verts.indices, id_base=first)
    frags = MeshFragments.of(vis, verts.pos_clip, verts.indices, first)
    assert prog.shade_visible(frags, verts, target=target, uniforms=u) is target
    mine = (vis.tri_id >= first)
    assert mine.sum() > 40 and (~mine).sum() > 10
    np.testing.assert_array_equal(target[mine], whole[mine])
    np.testing.assert_array_equal(target[~mine], -1.0)      # other pixels left as they were
    # alone in the buffer: the same pixels as draw()
    vis2 = VisibilityBuffer(*size)
    rasterize(vis2, verts.pos_clip, verts.indices)
    out = np.zeros((16, 24, 4), np.float32)
    prog.shade_visible(MeshFragments.of(vis2, verts.pos_clip, verts.indices), verts, target=out,
                       uniforms=u)
    np.testing.assert_array_equal(out, whole)


def test_shade_visible_refuses_a_discarding_program():
    frag = GRAD_FRAG.replace("color = ", "if (v_col.x > 0.5) discard;\n    color = ")
    prog = compile_glsl(frag, GRAD_VERT, filename="cut.frag")
    pos = np.float32([[-1, -1, 0], [1, -1, 0], [-1, 1, 0]])
    verts = prog.vertices({"in_pos": pos, "in_col": pos}, uniforms={"u_gain": 1.0})
    vis = VisibilityBuffer(8, 8)
    rasterize(vis, verts.pos_clip, verts.indices)
    with pytest.raises(Unsupported, match="use draw"):
        prog.shade_visible(MeshFragments.of(vis, verts.pos_clip, verts.indices), verts,
                           target=np.zeros((8, 8, 4), np.float32))
