"""GL's fixed-function state in draw and shade_fullscreen (softgl.raster.state), against llvmpipe.

Each case draws the same meshes with the same state on both sides; the
reference sets it through moderngl (GLReference.render_draws).  The
meshes keep every depth comparison far from a tie (each triangle lies at
one depth, the depths 0.01 or more apart), so llvmpipe's 24-bit depth
buffer decides as softgl's float32 one does.
"""

import numpy as np
import pytest
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import RenderState, draw, shade_fullscreen
from softgl.raster.state import EQUATIONS, FACTORS, StencilFace

from .test_forward import COLOR_FS, COLOR_VS
from .util import H, W, soup, window_to_clip

VS, FS = COLOR_VS, COLOR_FS          # a colour per vertex, drawn as it is

CLEAR = (0.3, 0.6, 0.2, 0.7)
BLEND_COLOR = (0.2, 0.7, 0.4, 0.6)


@njit
def varying_color(v, x, y, uniforms):
    return (v[0], v[1], v[2], v[3])


@njit
def const_color(x, y, uniforms):
    return (uniforms[0], uniforms[1], uniforms[2], uniforms[3])


def layer(seed, n=12, depths=None, flat=True):
    """``n`` triangles over the viewport, both windings, each at one depth (z = d w)."""
    rng = np.random.default_rng(seed)
    win = rng.uniform([-4, -4], [W + 4, H + 4], (3 * n, 2))
    w = rng.uniform(0.5, 2.0, 3 * n)
    if depths is None:
        depths = rng.permutation(np.linspace(-0.8, 0.8, n))
    pos = window_to_clip(win, z=np.repeat(depths, 3), w=w)
    color = rng.uniform(0.0, 1.0, (3 * n, 4)).astype(np.float32)
    if flat:                                    # one colour per triangle: no interpolation error
        color = np.repeat(color[::3], 3, axis=0)
    return pos, soup(n), color


def sloped(seed, n=8):
    """Triangles whose depth varies across them (z from each vertex), still far apart."""
    rng = np.random.default_rng(seed)
    win = rng.uniform([0, 0], [W, H], (3 * n, 2))
    base = np.repeat(rng.permutation(np.linspace(-0.7, 0.7, n)), 3)
    z = base + rng.uniform(-0.02, 0.02, 3 * n)
    pos = window_to_clip(win, z=z, w=1.0)
    color = np.repeat(rng.uniform(0.0, 1.0, (n, 4)), 3, axis=0).astype(np.float32)
    return pos, soup(n), color


def both(gl, draws, clear=CLEAR, stencil=False):
    """softgl's and llvmpipe's colour and depth (and stencil) for ``draws`` =
    [(pos, idx, color, state)]."""
    fb = Framebuffer(W, H, stencil=stencil)
    fb.clear(clear)
    for pos, idx, color, state in draws:
        draw(fb, pos, color, idx, varying_color, (), state=state)
    ref, ref_depth, ref_stencil = gl.render_draws(
        VS, FS, (W, H), [({"in_pos": p, "in_color": c}, i, s) for p, i, c, s in draws],
        clear=clear)
    if stencil:
        return fb.color, fb.depth, fb.stencil, ref, ref_depth, ref_stencil
    return fb.color, fb.depth, ref, ref_depth


def assert_same(mine, ref, what, atol=1e-5):
    err = np.abs(mine - ref)
    assert np.isfinite(mine).all() == np.isfinite(ref).all()
    assert err.max() <= atol + 1e-5 * np.abs(ref).max(), \
        f"{what}: {int((err > atol).sum())} values off, max {err.max():.3g}"


@pytest.mark.gl
@pytest.mark.parametrize("factor", sorted(FACTORS))
def test_every_blend_factor_matches_llvmpipe(gl, factor):
    # each factor as the source colour's and the destination alpha's, then
    # as the destination colour's and the source alpha's
    pos, idx, color = layer(1)
    for blend in ((factor, "one_minus_src_alpha", "src_alpha", factor),
                  ("src_alpha", factor, factor, "one_minus_dst_alpha")):
        s = RenderState(blend=blend, blend_color=BLEND_COLOR, depth_test=False)
        mine, _, ref, _ = both(gl, [(pos, idx, color, s)])
        assert_same(mine, ref, f"blend {blend}")


@pytest.mark.gl
def test_every_blend_equation_matches_llvmpipe(gl):
    pos, idx, color = layer(2)
    names = sorted(EQUATIONS)
    for k, rgb in enumerate(names):
        alpha = names[(k + 2) % len(names)]
        s = RenderState(blend=("src_color", "one_minus_dst_alpha", "constant_alpha", "dst_color"),
                        blend_equation=(rgb, alpha), blend_color=BLEND_COLOR, depth_test=False)
        mine, _, ref, _ = both(gl, [(pos, idx, color, s)])
        assert_same(mine, ref, f"blend_equation ({rgb}, {alpha})")


@pytest.mark.gl
def test_color_masks_match_llvmpipe(gl):
    pos, idx, color = layer(3)
    groups = [(pos[9 * k:9 * k + 9], idx[:3], color[9 * k:9 * k + 9]) for k in range(4)]
    for first in range(0, 16, 4):                 # all 16 masks, four draws a target
        draws = []
        for k, (p, i, c) in enumerate(groups):
            bits = first + k
            mask = tuple(bool(bits >> ch & 1) for ch in range(4))
            draws.append((p, i, c, RenderState(color_mask=mask, blend="alpha",
                                               depth_write=bits % 2 == 0)))
        mine, depth, ref, ref_depth = both(gl, draws)
        assert_same(mine, ref, f"color masks {first}..{first + 3}")
        assert_same(depth, ref_depth, "depth", atol=1e-6)


@pytest.mark.gl
@pytest.mark.parametrize("depth_write", [True, False])
@pytest.mark.parametrize("func", ["never", "less", "equal", "lequal", "greater", "notequal",
                                  "gequal", "always"])
def test_every_depth_function_matches_llvmpipe(gl, func, depth_write):
    # layer b repeats half of layer a's triangles exactly (equal depths)
    # and adds triangles at depths between a's
    pos_a, idx, col_a = layer(4)
    pos_b, _, col_b = layer(5, depths=np.linspace(-0.75, 0.85, 12))
    pos_b[:18] = pos_a[:18]
    draws = [(pos_a, idx, col_a, RenderState()),
             (pos_b, idx, col_b, RenderState(depth_func=func, depth_write=depth_write))]
    mine, depth, ref, ref_depth = both(gl, draws)
    assert_same(mine, ref, f"depth_func {func}")
    assert_same(depth, ref_depth, f"depth_func {func}: depth", atol=1e-6)


@pytest.mark.gl
@pytest.mark.parametrize("front_face", ["ccw", "cw"])
@pytest.mark.parametrize("cull", [None, "back", "front", "front_and_back"])
def test_culling_matches_llvmpipe(gl, cull, front_face):
    pos, idx, color = layer(6, n=16)
    mine, _, ref, _ = both(gl, [(pos, idx, color, RenderState(cull=cull, front_face=front_face))])
    assert_same(mine, ref, f"cull {cull}, front face {front_face}")
    drawn = (mine != np.float32(CLEAR)).any(axis=2)
    assert drawn.any() == (cull != "front_and_back")


@pytest.mark.gl
@pytest.mark.parametrize("offset, func, shows", [
    ((0.0, -1.0), "less", True),       # units: one step of depth resolution nearer
    ((-1.0, 0.0), "less", True),       # factor: the plane's slope nearer
    ((1.0, 1.0), "lequal", False),     # farther: the redraw loses everywhere
    ((-4.0, -8.0), "less", True),
])
def test_polygon_offset_matches_llvmpipe(gl, offset, func, shows):
    # the same triangles drawn again, coplanar: without an offset `less` drops them all
    pos, idx, col_a = sloped(7)
    col_b = col_a[::-1].copy()
    draws = [(pos, idx, col_a, RenderState()),
             (pos, idx, col_b, RenderState(depth_func=func, polygon_offset=offset))]
    mine, depth, ref, ref_depth = both(gl, draws)
    assert_same(mine, ref, f"polygon offset {offset}")
    assert_same(depth, ref_depth, f"polygon offset {offset}: depth", atol=1e-6)
    first, _, _, _ = both(gl, draws[:1])
    assert (mine != first).any() == shows


def test_presets_and_gl_enums_are_the_same_state():
    pos, idx, color = layer(8)
    images = []
    for blend in ("alpha", ("src_alpha", "one_minus_src_alpha"), (0x0302, 0x0303),
                  ("GL_SRC_ALPHA", "GL_ONE_MINUS_SRC_ALPHA", "src_alpha", "one_minus_src_alpha")):
        fb = Framebuffer(W, H)
        fb.clear(CLEAR)
        draw(fb, pos, color, idx, varying_color, (), blend=blend, depth_test=False)
        images.append(fb.color)
    for img in images[1:]:
        np.testing.assert_array_equal(img, images[0])
    assert RenderState(depth_func="<=").packed() == RenderState(depth_func="lequal").packed() \
        == RenderState(depth_func=0x0203).packed()
    assert RenderState(blend_equation=0x8008).packed() == RenderState(blend_equation="max").packed()


def test_keywords_override_the_state_record():
    pos, idx, color = layer(9)
    base = RenderState(blend="additive", color_mask=(True, False, True, True), depth_test=False)
    fb1, fb2 = Framebuffer(W, H), Framebuffer(W, H)
    draw(fb1, pos, color, idx, varying_color, (), state=base, color_mask=(False, True, True, True))
    draw(fb2, pos, color, idx, varying_color, (), blend="additive",
         color_mask=(False, True, True, True), depth_test=False)
    np.testing.assert_array_equal(fb1.color, fb2.color)
    assert (fb1.color[..., 0] == 0).all() and (fb1.color[..., 1] > 0).any()
    # cull_back, the older spelling
    fb3, fb4 = Framebuffer(W, H), Framebuffer(W, H)
    draw(fb3, pos, color, idx, varying_color, (), cull_back=True)
    draw(fb4, pos, color, idx, varying_color, (), cull="back")
    np.testing.assert_array_equal(fb3.color, fb4.color)


def test_fullscreen_blend_mask_and_scissor_by_formula():
    target = np.empty((H, W, 4), np.float32)
    target[...] = np.float32([0.5, 0.25, 2.0, 0.75])
    src = np.float32([0.125, 0.5, 0.25, 0.5])
    k = np.float32([0.25, 0.5, 0.75, 0.5])
    shade_fullscreen(target, const_color, tuple(src), blend=("one_minus_constant_color", "dst_alpha"),
                     blend_equation=("reverse_subtract", "max"), blend_color=tuple(k),
                     color_mask=(True, True, False, True), scissor=(3, 5, 20, 10))
    dst = np.float32([0.5, 0.25, 2.0, 0.75])
    want = dst.copy()
    want[:3] = dst[:3] * dst[3] - src[:3] * (np.float32(1) - k[:3])
    want[2] = dst[2]                                   # masked
    want[3] = max(src[3], dst[3])
    inside = np.zeros((H, W), bool)
    inside[H - 15:H - 5, 3:23] = True                  # window rows 5..14, y up
    np.testing.assert_array_equal(target[inside], np.broadcast_to(want, (inside.sum(), 4)))
    np.testing.assert_array_equal(target[~inside], np.broadcast_to(dst, ((~inside).sum(), 4)))


def test_fullscreen_refuses_geometry_options():
    with pytest.raises(ValueError, match="depth_func"):
        shade_fullscreen(np.zeros((H, W, 4), np.float32), const_color, (0.0,) * 4,
                         depth_func="greater")


STENCIL_OPS_CYCLE = ["keep", "zero", "replace", "incr", "decr", "invert", "incr_wrap", "decr_wrap"]


@pytest.mark.gl
@pytest.mark.parametrize("k", range(8))
def test_stencil_matches_llvmpipe(gl, k):
    # Four layers of both windings: the first marks (each op as sfail, dpfail
    # and dppass in turn over the cases), the others test against it with
    # every function, separate front and back state, value and write masks.
    ops = STENCIL_OPS_CYCLE
    funcs = ["never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always"]
    mark = StencilFace(func="always", ref=0x5A + k, sfail="keep", dpfail=ops[(k + 3) % 8],
                       dppass=ops[k], write_mask=0xFF if k % 2 else 0x3C)
    test = StencilFace(func=funcs[k], ref=0x5A + (k % 3), value_mask=0xF0 if k % 3 else 0xFF,
                       sfail=ops[(k + 1) % 8], dpfail=ops[(k + 2) % 8], dppass=ops[(k + 5) % 8])
    back = StencilFace(func=funcs[(k + 3) % 8], ref=k, sfail=ops[(k + 6) % 8],
                       dpfail=ops[(k + 7) % 8], dppass=ops[(k + 4) % 8], write_mask=0x0F)
    draws = []
    for j in range(4):
        pos, idx, color = layer(20 + j, n=10, depths=np.linspace(-0.8, 0.8, 10)[::-1] + 0.04 * j)
        state = RenderState(stencil=mark) if j == 0 else \
            RenderState(stencil=test, stencil_back=back if j % 2 else None,
                        front_face="cw" if j == 3 else "ccw", depth_func="less")
        draws.append((pos, idx, color, state))
    mine, depth, stencil, ref, ref_depth, ref_stencil = both(gl, draws, stencil=True)
    np.testing.assert_array_equal(stencil, ref_stencil)
    assert_same(mine, ref, f"stencil case {k}")
    assert_same(depth, ref_depth, f"stencil case {k}: depth", atol=1e-6)
    assert len(np.unique(stencil)) > 2          # the case did write the buffer


@pytest.mark.gl
def test_stencil_masks_a_fullscreen_pass_like_llvmpipe(gl):
    # the classic use: mark a shape, then a full-screen pass where stencil == 1
    pos, idx, color = layer(30, n=6)
    fb = Framebuffer(W, H, stencil=True)
    fb.clear(CLEAR)
    mark = RenderState(stencil=StencilFace(dppass="replace", ref=1), color_mask=(False,) * 4,
                       depth_test=False)
    draw(fb, pos, color, idx, varying_color, (), state=mark)
    where = RenderState(stencil=StencilFace(func="equal", ref=1, dppass="incr"))
    shade_fullscreen(fb, const_color, (np.float32(0.9), np.float32(0.1), np.float32(0.4),
                                       np.float32(1.0)), state=where)
    fs = """#version 330
out vec4 frag;
void main() { frag = vec4(0.9, 0.1, 0.4, 1.0); }
"""
    ref, _, ref_stencil = gl.render_draws(VS, fs, (W, H), [
        ({"in_pos": pos, "in_color": color}, idx, mark), (None, None, where)], clear=CLEAR)
    np.testing.assert_array_equal(fb.stencil, ref_stencil)
    np.testing.assert_array_equal(fb.color, ref)
    assert {0, 2} <= set(np.unique(fb.stencil))


@pytest.mark.gl
@pytest.mark.parametrize("indexed", [False, True])
@pytest.mark.parametrize("mode", ["triangle_strip", "triangle_fan"])
def test_strips_and_fans_match_llvmpipe(gl, mode, indexed):
    # culled back faces show the winding of every assembled triangle
    rng = np.random.default_rng(40)
    n = 14
    win = rng.uniform([-4, -4], [W + 4, H + 4], (n, 2))
    if mode == "triangle_fan":
        win[0] = (W / 2, H / 2)
    pos = window_to_clip(win, z=np.linspace(-0.5, 0.5, n), w=rng.uniform(0.5, 2.0, n))
    color = rng.uniform(0.0, 1.0, (n, 4)).astype(np.float32)
    idx = rng.permutation(n).astype(np.int32) if indexed else None
    state = RenderState(cull="back", depth_test=False)
    fb = Framebuffer(W, H)
    fb.clear(CLEAR)
    draw(fb, pos, color, idx, varying_color, (), mode=mode, state=state)
    ref, _, _ = gl.render_draws(VS, FS, (W, H), [({"in_pos": pos, "in_color": color},
                                                  idx if indexed else np.arange(n), state, mode)],
                                clear=CLEAR)
    assert_same(fb.color, ref, mode, atol=2e-5)
    assert (fb.color != np.float32(CLEAR)).any()


def test_strip_and_fan_assembly():
    from softgl.raster.primitives import assemble

    v = np.array([7, 3, 5, 9, 2], np.int32)
    np.testing.assert_array_equal(assemble("triangle_strip", v, 10),
                                  [[7, 3, 5], [5, 3, 9], [5, 9, 2]])
    np.testing.assert_array_equal(assemble("triangle_fan", v, 10),
                                  [[7, 3, 5], [7, 5, 9], [7, 9, 2]])
    np.testing.assert_array_equal(assemble("triangle_fan", None, 4), [[0, 1, 2], [0, 2, 3]])
    assert assemble("triangle_strip", v[:2], 10).shape == (0, 3)
    assert assemble("triangle_fan", np.zeros(0, np.int32), 5).shape == (0, 3)


POINT_VS = """#version 330
in vec4 in_pos;
in vec4 in_color;
in float in_size;
out vec4 v_color;
void main() { gl_Position = in_pos; gl_PointSize = in_size; v_color = in_color; }
"""
POINT_FS = """#version 330
in vec4 v_color;
out vec4 frag;
void main() { frag = vec4(v_color.rg, gl_PointCoord); }
"""


@njit
def point_coord_color(v, x, y, uniforms):
    return (v[0], v[1], v[4], v[5])


@pytest.mark.gl
@pytest.mark.parametrize("seed", [50, 51])
def test_points_match_llvmpipe(gl, seed):
    # sizes from below 1 to 9, fractional; centres inside, near and past the
    # edges, some outside the clip volume (dropped whole), distinct depths
    rng = np.random.default_rng(seed)
    n = 40
    win = rng.uniform([-3, -3], [W + 3, H + 3], (n, 2))
    pos = window_to_clip(win, z=rng.permutation(np.linspace(-0.9, 0.9, n)),
                         w=rng.uniform(0.5, 2.0, n))
    pos[:3, 2] = pos[:3, 3] * 1.5                       # beyond the far plane
    color = rng.uniform(0.0, 1.0, (n, 4)).astype(np.float32)
    size = rng.uniform(0.3, 9.0, n).astype(np.float32)
    size[3:8] = rng.integers(1, 6, 5)                   # whole sizes too
    fb = Framebuffer(W, H)
    fb.clear(CLEAR)
    draw(fb, pos, color, None, point_coord_color, (), mode="points", point_size=size)
    ref, ref_depth, _ = gl.render_draws(
        POINT_VS, POINT_FS, (W, H),
        [({"in_pos": pos, "in_color": color, "in_size": size}, None, RenderState(), "points")],
        clear=CLEAR)
    drawn = (fb.color != np.float32(CLEAR)).any(axis=2)
    ref_drawn = (ref != np.float32(CLEAR)).any(axis=2)
    np.testing.assert_array_equal(drawn, ref_drawn)                 # coverage: exactly
    assert_same(fb.color[..., :2], ref[..., :2], "points", atol=1e-5)
    # gl_PointCoord: llvmpipe's comes from its snapped centre (1/256 pixel),
    # so it may differ by up to 1/256 / size
    assert_same(fb.color[..., 2:], ref[..., 2:], "gl_PointCoord", atol=2e-3)
    assert_same(fb.depth, ref_depth, "points: depth", atol=1e-6)
    assert drawn.mean() > 0.05


def test_the_inline_presets_are_the_general_blend_to_the_bit():
    # draw writes "alpha" and "additive" inline; _blend_write is GL's general
    # blend: with the presets' factors it must give the same bits
    from softgl.raster.forward import _blend_write
    from softgl.raster.state import BLEND_PRESETS, FUNC_ADD

    rng = np.random.default_rng(60)
    src = rng.uniform(-2, 3, (200, 4)).astype(np.float32)
    dst = rng.uniform(-2, 3, (1, 200, 4)).astype(np.float32)
    kc = (np.float32(0.0),) * 4
    for name, want in (("alpha", lambda s, d: s * s[:, 3:] + d * (np.float32(1) - s[:, 3:])),
                       ("additive", lambda s, d: s + d)):
        out = dst.copy()
        bs = (1, FUNC_ADD, FUNC_ADD) + BLEND_PRESETS[name] + (15,)
        for c in range(200):
            _blend_write(out, 0, c, tuple(src[c]), bs, kc)
        np.testing.assert_array_equal(out[0], want(src, dst[0]))
        # the inline preset: a full-screen pass giving each column its source colour
        fb = Framebuffer(200, 1, depth=False)
        fb.color[...] = dst
        shade_fullscreen(fb.color, column_color, (src,), blend=name)
        np.testing.assert_array_equal(fb.color[0], out[0])


@njit
def column_color(x, y, uniforms):
    c = int(x)
    s = uniforms[0]
    return (s[c, 0], s[c, 1], s[c, 2], s[c, 3])


@pytest.mark.gl
@pytest.mark.parametrize("clamp", [False, True])
def test_depth_clamp_matches_llvmpipe(gl, clamp):
    # triangles whose vertices lie before the near and beyond the far plane:
    # clipped there without the clamp, drawn with their depth held at 0 and 1 with it
    rng = np.random.default_rng(70)
    n = 10
    win = rng.uniform([-4, -4], [W + 4, H + 4], (3 * n, 2))
    z = rng.uniform(-1.8, 1.8, 3 * n)
    pos = window_to_clip(win, z=z, w=rng.uniform(0.5, 2.0, 3 * n))
    color = np.repeat(rng.uniform(0.0, 1.0, (n, 4)), 3, axis=0).astype(np.float32)
    state = RenderState(depth_clamp=clamp, depth_func="lequal")
    mine, depth, ref, ref_depth = both(gl, [(pos, soup(n), color, state)])
    assert_same(mine, ref, f"depth clamp {clamp}")
    assert_same(depth, ref_depth, f"depth clamp {clamp}: depth", atol=1e-6)
    plain, _, _, _ = both(gl, [(pos, soup(n), color, RenderState(depth_func="lequal"))])
    assert (mine != plain).any() == clamp
    if clamp:
        assert (depth == 0).any() and ((depth == 1) & (mine != np.float32(CLEAR)).any(axis=2)).any()
