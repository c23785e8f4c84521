"""``discard`` in a compiled program drawn on a mesh: forward shading in GL's fragment order.

A program that can discard is shaded fragment by fragment in submission
order (``forward_mesh``); what lies behind a discarded fragment shows
through.  Checked against llvmpipe drawing the same source, and against
the visibility-buffer path on programs that discard nothing (the two paths
must agree bit for bit there).
"""

import numpy as np
import pytest

from softgl.compiler import Unsupported, compile_glsl
from softgl.raster import VisibilityBuffer
from softgl.transform import look_at, perspective

from .test_mesh import FRAG as MESH_FRAG, VERT as MESH_VERT, _grid, _mvp

VERT = """#version 330
in vec3 a_pos;
in vec2 a_uv;
uniform mat4 u_mvp;
out vec2 v_uv;
flat out int v_layer;
void main() {
    v_uv = a_uv;
    v_layer = gl_VertexID / 4;
    gl_Position = u_mvp * vec4(a_pos, 1.0);
}
"""

# an alpha-tested sheet with round holes, larger holes on the layers further back
FRAG = """#version 330
in vec2 v_uv;
flat in int v_layer;
uniform float u_holes;
out vec4 color;
void main() {
    vec2 g = fract(v_uv * u_holes) - 0.5;
    if (dot(g, g) < 0.12 + 0.05 * float(v_layer)) discard;
    color = vec4(v_uv, float(v_layer) * 0.3, 1.0);
}
"""


def sheets():
    """Three quads, one behind the other, each larger and shifted: 4 vertices each."""
    pos, uv, idx = [], [], []
    for layer, (z, s) in enumerate([(0.0, 1.0), (-0.5, 1.3), (-1.0, 1.6)]):
        b = len(pos)
        for x, y in [(-1, -1), (1, -1), (1, 1), (-1, 1)]:
            pos.append((x * s + 0.2 * layer, y * s, z))
            uv.append(((x + 1) / 2, (y + 1) / 2))
        idx += [(b, b + 1, b + 2), (b, b + 2, b + 3)]
    return np.array(pos, np.float32), np.array(uv, np.float32), np.array(idx, np.int32)


def mvp():
    m = perspective(50.0, 4 / 3, 0.1, 20.0) @ look_at((0.3, 0.4, 3.5), (0, 0, -0.5), (0, 1, 0))
    return m.astype(np.float32)


@pytest.mark.gl
@pytest.mark.parametrize("backend", ["scalar", "soa"])
@pytest.mark.parametrize("depth_test", [True, False])
def test_discard_on_a_mesh_matches_llvmpipe(gl, backend, depth_test):
    prog = compile_glsl(FRAG, VERT, backend=backend)
    pos, uv, idx = sheets()
    m = mvp()
    attrs = {"a_pos": pos, "a_uv": uv}
    ours = prog.draw((96, 72), attrs, idx, uniforms={"u_mvp": m.T.reshape(-1), "u_holes": 4.0},
                     depth_test=depth_test)
    ref = gl.render_mesh(VERT, FRAG, (96, 72), attrs, idx, depth_test=depth_test,
                         uniforms={"u_mvp": np.ascontiguousarray(m.T), "u_holes": 4.0})
    # the holes show the layers behind: all three layers are visible
    layers = np.unique(np.round(ref[..., 2][ref[..., 3] > 0] / 0.3)).astype(int)
    assert set(layers) == {0, 1, 2}
    # and some pixels inside the sheets show nothing at all (a hole in every layer)
    assert (ref[20:50, 30:70, 3] == 0).sum() > 50
    assert np.abs(ours - ref).max() <= 1e-6


HALF_HOLES = FRAG.replace("if (dot(g, g)", "if (v_uv.x < u_split && dot(g, g)").replace(
    "uniform float u_holes;", "uniform float u_holes;\nuniform float u_split;")


@pytest.mark.gl
@pytest.mark.parametrize("split", [0.5, 1.1])
def test_early_z_behind_a_sheet_with_holes_matches_llvmpipe(gl, split):
    # Sheets larger than the screen, nearest first, so that their triangles cover whole
    # 64x64 tiles: where the near sheet has no holes (its right half with split 0.5) the
    # tiles it covers skip the sheets behind it; where it has holes, they must not.
    prog = compile_glsl(HALF_HOLES, VERT)
    pos, uv, idx = sheets()
    pos = pos * np.float32([2.2, 2.2, 1.0])
    m = mvp()
    size = (200, 150)
    attrs = {"a_pos": pos, "a_uv": uv}
    u = {"u_mvp": m.T.reshape(-1), "u_holes": 6.0, "u_split": split}
    ours = prog.draw(size, attrs, idx, uniforms=u)
    ref = gl.render_mesh(VERT, HALF_HOLES, size, attrs, idx,
                         uniforms={**u, "u_mvp": np.ascontiguousarray(m.T)})
    assert (ref[..., 3] > 0).mean() > 0.8
    behind = np.round(ref[..., 2] / 0.3)
    assert (behind[:, :60] > 0).sum() > 200                  # the holes on the left show layers behind
    right = (behind[:, 140:] > 0).mean()                     # holes on the right only with split 1.1
    assert right < 0.01 if split < 1.0 else right > 0.1
    assert np.abs(ours - ref).max() <= 1e-6


@pytest.mark.parametrize("backend", ["scalar", "soa"])
def test_the_forward_path_equals_the_visibility_buffer_where_nothing_is_discarded(backend):
    # the mesh test's program (smooth, flat and noperspective varyings, gl_FrontFacing,
    # gl_FragCoord.z) through both paths: the same coverage, inputs and bits
    prog = compile_glsl(MESH_FRAG, MESH_VERT, backend=backend)
    pos, uv, idx = _grid(9)
    u = {"u_mvp": _mvp().T.reshape(-1), "u_twist": 0.9, "u_light": (0.5, 1.0, 2.0)}
    attrs = {"a_pos": pos, "a_uv": uv}
    for depth_test in (True, False):
        deferred = prog.draw((61, 47), attrs, idx, uniforms=u, depth_test=depth_test)
        prog._force_forward = True
        try:
            forward = prog.draw((61, 47), attrs, idx, uniforms=u, depth_test=depth_test)
            forward1 = prog.draw((61, 47), attrs, idx, uniforms=u, depth_test=depth_test,
                                 threads=1)
        finally:
            del prog._force_forward
        assert (deferred[..., 3] > 0).mean() > 0.2
        np.testing.assert_array_equal(forward, deferred)
        np.testing.assert_array_equal(forward1, forward)


def test_a_discarding_draw_in_a_shared_depth_buffer():
    # draw 1 (no discard) fills the left half at depth 0.5; draw 2, nearer and full
    # width, discards its left third: there draw 1's pixels stay, depth included
    vert = """#version 330
    in vec2 in_pos;
    uniform float u_z;
    void main() { gl_Position = vec4(in_pos, u_z, 1.0); }
    """
    frag = """#version 330
    uniform float u_shade;
    uniform float u_cut;
    out vec4 color;
    void main() {
        if (gl_FragCoord.x < u_cut) discard;
        color = vec4(u_shade, 0.0, 0.0, 1.0);
    }
    """
    prog = compile_glsl(frag, vert)
    size = (12, 4)
    quad = lambda x0, x1: np.array([(x0, -1), (x1, -1), (x1, 1), (x0, -1), (x1, 1), (x0, 1)],
                                   np.float32)
    vis = VisibilityBuffer(*size)
    target = np.zeros((4, 12, 4), np.float32)
    prog.draw(size, {"in_pos": quad(-1, 0)}, uniforms={"u_shade": 0.25, "u_z": 0.0, "u_cut": -1.0},
              target=target, vis=vis)
    depth_before = vis.depth.copy()
    assert vis.next_id == 2
    prog.draw(size, {"in_pos": quad(-1, 1)}, uniforms={"u_shade": 0.5, "u_z": -0.5, "u_cut": 4.0},
              target=target, vis=vis)              # its ids follow: 2 and 3
    assert vis.next_id == 4
    red = target[..., 0]
    np.testing.assert_array_equal(red[:, :4], 0.25)        # discarded: draw 1 shows
    np.testing.assert_array_equal(red[:, 4:], 0.5)         # nearer and kept
    np.testing.assert_array_equal(vis.depth[:, :4], depth_before[:, :4])
    np.testing.assert_array_equal(vis.depth[:, 4:], np.float32(0.25))
    assert (vis.tri_id[:, :4] < 2).all() and (vis.tri_id[:, 4:] >= 2).all()


def test_discard_with_derivatives_on_a_mesh_is_refused():
    frag = """#version 330
    in vec2 v_uv;
    out vec4 color;
    void main() {
        if (fwidth(v_uv.x) > 0.5) discard;
        color = vec4(v_uv, 0.0, 1.0);
    }
    """
    vert = """#version 330
    in vec2 a_pos;
    out vec2 v_uv;
    void main() { v_uv = a_pos; gl_Position = vec4(a_pos, 0.0, 1.0); }
    """
    prog = compile_glsl(frag, vert, backend="soa")
    pos = np.array([(-1, -1), (1, -1), (1, 1)], np.float32)
    with pytest.raises(Unsupported, match="discards .or writes gl_FragDepth. and takes derivatives"):
        prog.draw((8, 8), {"a_pos": pos})


# sphere impostors: each sphere one camera-facing quad whose fragments write the depth of
# the sphere's surface, so two intersecting spheres cut each other along a circle
IMPOSTOR_VERT = """#version 330
in vec3 a_center;
in vec2 a_corner;
in float a_radius;
uniform mat4 u_proj;
out vec2 v_uv;
flat out vec3 v_center;
flat out float v_radius;
void main() {
    v_uv = a_corner;
    v_center = a_center;
    v_radius = a_radius;
    gl_Position = u_proj * vec4(a_center + vec3(a_corner * a_radius, a_radius), 1.0);
}
"""

IMPOSTOR_FRAG = """#version 330
in vec2 v_uv;
flat in vec3 v_center;
flat in float v_radius;
uniform mat4 u_proj;
out vec4 color;
void main() {
    float r2 = dot(v_uv, v_uv);
    if (r2 > 1.0) discard;
    float h = sqrt(1.0 - r2);
    vec3 p = v_center + vec3(v_uv * v_radius, h * v_radius);
    vec4 clip = u_proj * vec4(p, 1.0);
    gl_FragDepth = clip.z / clip.w * 0.5 + 0.5;
    color = vec4(h, v_center.x > 0.0 ? 1.0 : 0.2, r2, 1.0);
}
"""


def impostors():
    centers = [(-0.35, 0.0, -3.0), (0.35, 0.1, -3.2), (0.0, -0.2, -3.6)]
    radii = [0.7, 0.6, 0.9]
    corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    c, k, r, idx = [], [], [], []
    for j, (cen, rad) in enumerate(zip(centers, radii)):
        for q in corners:
            c.append(cen)
            k.append(q)
            r.append(rad)
        b = 4 * j
        idx += [(b, b + 1, b + 2), (b, b + 2, b + 3)]
    return ({"a_center": np.array(c, np.float32), "a_corner": np.array(k, np.float32),
             "a_radius": np.array(r, np.float32)}, np.array(idx, np.int32))


@pytest.mark.gl
def test_gl_frag_depth_on_a_mesh_matches_llvmpipe(gl):
    prog = compile_glsl(IMPOSTOR_FRAG, IMPOSTOR_VERT)
    attrs, idx = impostors()
    proj = perspective(45.0, 4 / 3, 0.5, 10.0).astype(np.float32)
    ours = prog.draw((96, 72), attrs, idx, uniforms={"u_proj": proj.T.reshape(-1)})
    ref = gl.render_mesh(IMPOSTOR_VERT, IMPOSTOR_FRAG, (96, 72), attrs, idx,
                         uniforms={"u_proj": np.ascontiguousarray(proj.T)})
    covered = ref[..., 3] > 0
    assert covered.mean() > 0.3
    # the spheres cut each other: both colours of the first two meet inside the overlap
    assert (ref[..., 1] == 1.0).any() and (np.abs(ref[..., 1] - 0.2) < 1e-6).any()
    # near a sphere's rim h = sqrt(1 - r2) magnifies the last bits of the interpolated
    # v_uv (1e-5 there); elsewhere the images agree to float32 rounding
    d = np.abs(ours - ref).max(-1)
    assert np.median(d[covered]) < 1e-6
    off = d > 1e-4
    # where two surfaces' depths tie to the last bit either may win
    assert off.mean() < 0.005, off.mean()
    # without gl_FragDepth the quads' own (flat) depths would decide: a different image
    flat = compile_glsl(IMPOSTOR_FRAG.replace("gl_FragDepth = ", "float unused = "),
                        IMPOSTOR_VERT).draw((96, 72), attrs, idx,
                                            uniforms={"u_proj": proj.T.reshape(-1)})
    assert (np.abs(flat - ref).max(-1) > 1e-3).mean() > 0.02


@pytest.mark.parametrize("depth_test", [True, False])
def test_the_soa_forward_lanes_give_the_scalar_forward_bits(depth_test):
    # the SoA backend shades a discarding program's fragments a chunk of lanes at a
    # time (soa_forward_mesh); each lane must be the scalar forward_mesh's fragment
    soa = compile_glsl(FRAG, VERT, backend="soa")
    scalar = compile_glsl(FRAG, VERT, backend="scalar")
    assert hasattr(soa.module, "soa_forward_mesh") and not hasattr(scalar.module,
                                                                   "soa_forward_mesh")
    pos, uv, idx = sheets()
    u = {"u_mvp": mvp().T.reshape(-1), "u_holes": 5.0}
    attrs = {"a_pos": pos, "a_uv": uv}
    for size in ((96, 72), (37, 29)):
        a = soa.draw(size, attrs, idx, uniforms=u, depth_test=depth_test)
        b = scalar.draw(size, attrs, idx, uniforms=u, depth_test=depth_test)
        assert (a[..., 3] > 0).mean() > 0.3
        np.testing.assert_array_equal(a.view(np.uint32), b.view(np.uint32))
        one = soa.draw(size, attrs, idx, uniforms=u, depth_test=depth_test, threads=1)
        np.testing.assert_array_equal(one, a)
