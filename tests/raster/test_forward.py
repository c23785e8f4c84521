"""The forward path: user fragment functions, depth rules, blending, full-screen passes."""

import numpy as np
import pytest
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import (
    VisibilityBuffer, draw, interpolate, rasterize, shade_fullscreen, triangle_setup, window_depth,
)

from .util import H, W, random_clip_triangles

COLOR_VS = """#version 330
in vec4 in_pos;
in vec4 in_color;
out vec4 v_color;
void main() { gl_Position = in_pos; v_color = in_color; }
"""
COLOR_FS = """#version 330
in vec4 v_color;
out vec4 frag;
void main() { frag = v_color; }
"""
COORD_FS = """#version 330
uniform float scale;
out vec4 frag;
void main() { frag = vec4(gl_FragCoord.xy * scale, 0.25, 0.5); }
"""


@njit
def varying_color(v, x, y, uniforms):
    return (v[0], v[1], v[2], v[3])


@njit
def frag_coord(x, y, uniforms):
    s = uniforms[0]
    return (x * s, y * s, np.float32(0.25), np.float32(0.5))


def _scene(seed, n=30):
    rng = np.random.default_rng(seed)
    pos, idx = random_clip_triangles(rng, n, spread=1.2, w_range=(0.5, 2.0))
    color = rng.uniform(0, 1, (pos.shape[0], 4)).astype(np.float32)
    color[:, 3] = np.repeat(rng.uniform(0.2, 0.9, n), 3)   # flat alpha per triangle
    return pos, idx, color


def test_draw_interpolates_like_the_visibility_buffer_path():
    pos, idx, color = _scene(1)
    fb = Framebuffer(W, H)
    draw(fb, pos, color, idx, varying_color, ())
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, idx)
    ref = interpolate(vis, triangle_setup(pos, idx, W, H), idx, color)
    np.testing.assert_array_equal(fb.depth, vis.depth)
    np.testing.assert_array_equal(fb.color[..., 3] > 0, vis.tri_id >= 0)
    np.testing.assert_allclose(fb.color, ref, atol=1e-6)


def test_depth_write_off_and_depth_test_off():
    pos, idx, color = _scene(2)
    fb = Framebuffer(W, H)
    draw(fb, pos, color, idx, varying_color, (), depth_write=False)
    assert (fb.depth == 1.0).all() and (fb.color[..., 3] > 0).any()
    fb.clear()
    draw(fb, pos, color, idx, varying_color, (), depth_test=False)
    assert (fb.depth == 1.0).all()          # GL writes no depth with the test off
    nodepth = Framebuffer(W, H, depth=False)
    draw(nodepth, pos, color, idx, varying_color, ())
    np.testing.assert_array_equal(nodepth.color, fb.color)


def test_draw_validation():
    pos, idx, color = _scene(3)
    fb = Framebuffer(W, H)
    with pytest.raises(ValueError, match="varyings"):
        draw(fb, pos, color[:-1], idx, varying_color, ())
    with pytest.raises(ValueError, match="float32"):
        draw(fb, pos, color.astype(np.float64), idx, varying_color, ())
    with pytest.raises(ValueError, match="blend"):
        draw(fb, pos, color, idx, varying_color, (), blend="multiply")
    with pytest.raises(ValueError, match="target"):
        shade_fullscreen(np.zeros((4, 4, 3), np.float32), frag_coord, (np.float32(1),))


@pytest.mark.gl
@pytest.mark.parametrize("blend", ["alpha", "additive"])
def test_blending_matches_llvmpipe(gl, blend):
    pos, idx, color = _scene(4)
    fb = Framebuffer(W, H)
    fb.clear((0.1, 0.2, 0.3, 0.4))
    draw(fb, pos, color, idx, varying_color, (), blend=blend, depth_test=False)
    img = gl.render_mesh_blended(COLOR_VS, COLOR_FS, (W, H), {"in_pos": pos, "in_color": color}, idx,
                                 blend=blend, clear=(0.1, 0.2, 0.3, 0.4))
    err = np.abs(fb.color - img)
    print(f"{blend} blending vs llvmpipe: max abs err {err.max():.2e}")
    assert err.max() < 1e-5


@pytest.mark.gl
def test_opaque_draw_with_depth_matches_llvmpipe(gl):
    pos, idx, color = _scene(5)
    fb = Framebuffer(W, H)
    draw(fb, pos, color, idx, varying_color, ())
    img = gl.render_mesh(COLOR_VS, COLOR_FS, (W, H), {"in_pos": pos, "in_color": color}, idx)
    err = np.abs(fb.color - img).max(axis=2)
    bad = err > 1e-5
    print(f"opaque draw vs llvmpipe: {bad.sum()} pixels differ by more than 1e-5")
    # Those may only be where two triangles are nearly equally near (llvmpipe
    # keeps 24-bit depth): llvmpipe's winner there is within 1e-5 of ours.
    from .util import ID_FS, ID_VS
    ids = np.repeat(np.arange(idx.shape[0], dtype=np.float32), 3)[:, None]
    gl_id = np.rint(gl.render_mesh(ID_VS, ID_FS, (W, H), {"in_pos": pos, "in_id": ids}, idx)[..., 1])
    setup = triangle_setup(pos, idx, W, H)
    for r, c in zip(*np.nonzero(bad)):
        t = int(gl_id[r, c])
        z = window_depth(setup, t, c + 0.5, H - r - 0.5, *(float(pos[i, 2]) for i in idx[t]))
        assert abs(z - fb.depth[r, c]) < 1e-5


@pytest.mark.gl
def test_fullscreen_pass_matches_llvmpipe(gl):
    fb = Framebuffer(W, H)
    shade_fullscreen(fb, frag_coord, (np.float32(1 / 64),))
    img = gl.render_fullscreen(COORD_FS, (W, H), uniforms={"scale": 1 / 64})
    np.testing.assert_array_equal(fb.color, img)


def test_fullscreen_blend_and_array_target():
    target = np.full((H, W, 4), 0.5, np.float32)
    shade_fullscreen(target, frag_coord, (np.float32(0.0),), blend="additive")
    np.testing.assert_allclose(target[..., 2], 0.75)
    np.testing.assert_allclose(target[..., 3], 1.0)
    # frag coords: row 0 is the top (y = H - 0.5), column 0 has x = 0.5
    fb = Framebuffer(W, H)
    shade_fullscreen(fb, frag_coord, (np.float32(1.0),))
    assert fb.color[0, 0, 0] == 0.5 and fb.color[0, 0, 1] == H - 0.5
    assert fb.color[H - 1, W - 1, 0] == W - 0.5 and fb.color[H - 1, W - 1, 1] == 0.5


def test_draw_with_early_depth_rejection_equals_the_visibility_path():
    # full-screen layers in random depth order (whole tiles covered, so later,
    # farther pieces are skipped before any fragment is shaded)
    rng = np.random.default_rng(8)
    w, h = 200, 150
    verts = []
    for z in rng.permutation(np.linspace(-0.8, 0.8, 7)):
        for tri in (((-1, -1), (1, -1), (1, 1)), ((-1, -1), (1, 1), (-1, 1))):
            verts += [(x * 1.1, y * 1.1, z + 0.05 * x - 0.03 * y, 1.0) for x, y in tri]
    small, small_idx = random_clip_triangles(rng, 30, spread=1.0)
    pos = np.concatenate([np.array(verts, np.float32), small])
    idx = np.concatenate([np.arange(len(verts), dtype=np.int32).reshape(-1, 3),
                          small_idx + len(verts)]).astype(np.int32)
    color = rng.uniform(0, 1, (pos.shape[0], 4)).astype(np.float32)
    for depth_func in ("less", "lequal"):
        fb = Framebuffer(w, h)
        draw(fb, pos, color, idx, varying_color, (), depth_func=depth_func)
        vis = VisibilityBuffer(w, h)
        rasterize(vis, pos, idx, depth_func=depth_func)
        np.testing.assert_array_equal(fb.depth, vis.depth)
        ref = interpolate(vis, triangle_setup(pos, idx, w, h), idx, color)
        np.testing.assert_allclose(fb.color, ref, atol=1e-6)
