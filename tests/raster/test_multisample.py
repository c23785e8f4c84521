"""Multisample framebuffers (softgl.raster.multisample): coverage, shading and resolve.

llvmpipe offers 4 samples; those are compared with it (coverage exactly,
through an additive count resolved by a blit).  2 and 8 samples are
checked against the single-sample reference rasterizer of the geometry
moved by each sample's offset (exact on the fixed-point grid).
"""

import numpy as np
import pytest
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import MultisampleFramebuffer, RenderState, draw, shade_fullscreen
from softgl.raster.multisample import SAMPLE_POSITIONS
from softgl.raster.reference import coverage_count_ref

from .test_forward import COLOR_FS, COLOR_VS
from .util import H, W, soup, window_to_clip

COUNT_VS = """#version 330
in vec4 in_pos;
void main() { gl_Position = in_pos; }
"""
COUNT_FS = """#version 330
out vec4 frag;
void main() { frag = vec4(1.0); }
"""


@njit
def ones(v, x, y, uniforms):
    return (np.float32(1.0), np.float32(1.0), np.float32(1.0), np.float32(1.0))


@njit
def varying_color(v, x, y, uniforms):
    return (v[0], v[1], v[2], v[3])


def random_triangles(seed, n=12, margin=4.0):
    rng = np.random.default_rng(seed)
    win = rng.uniform([-margin, -margin], [W + margin, H + margin], (3 * n, 2))
    w = rng.uniform(0.5, 2.0, 3 * n)
    return win, window_to_clip(win, z=rng.uniform(-0.9, 0.9, 3 * n), w=w)


def msaa_count(pos, idx, samples=4, width=W, height=H, **kw):
    fb = MultisampleFramebuffer(width, height, samples, depth=False)
    draw(fb, pos, None, idx, ones, (), blend="additive", depth_test=False, **kw)
    return fb


@pytest.mark.gl
@pytest.mark.parametrize("seed", range(4))
def test_coverage_per_sample_matches_llvmpipe(gl, seed):
    # triangles inside, across the viewport's edges and slivers between pixel centres
    win, pos = random_triangles(seed, margin=0.0 if seed % 2 else 4.0)
    n = pos.shape[0] // 3
    if seed >= 2:                       # thin slivers: most hold no pixel centre
        win[1::3] = win[0::3] + np.random.default_rng(seed).uniform(-30, 30, (n, 2))
        win[2::3] = win[0::3] + np.random.default_rng(seed + 9).uniform(-0.4, 0.4, (n, 2))
        pos = window_to_clip(win)
    fb = msaa_count(pos, soup(n))
    ref, _, _ = gl.render_draws(COUNT_VS, COUNT_FS, (W, H),
                                [({"in_pos": pos}, None, RenderState(blend="additive",
                                                                     depth_test=False))],
                                samples=4)
    np.testing.assert_array_equal(fb.resolve().color, ref)
    partial = (ref[..., 0] % 1 != 0).sum()
    assert partial > 20                    # edges cover part of a pixel's samples


@pytest.mark.gl
@pytest.mark.parametrize("blend", [None, "alpha"])
def test_shaded_once_at_the_centre_depth_per_sample_like_llvmpipe(gl, blend):
    # colours interpolated at the pixel centre (extrapolated where it is outside),
    # overlapping triangles at different depths, tested per sample
    rng = np.random.default_rng(90)
    n = 10
    win = rng.uniform([-2, -2], [W + 2, H + 2], (3 * n, 2))
    z = np.repeat(rng.permutation(np.linspace(-0.8, 0.8, n)), 3) + rng.uniform(-0.05, 0.05, 3 * n)
    pos = window_to_clip(win, z=z, w=rng.uniform(0.5, 2.0, 3 * n))
    color = rng.uniform(0.0, 1.0, (3 * n, 4)).astype(np.float32)
    state = RenderState(blend=blend)
    fb = MultisampleFramebuffer(W, H, 4)
    fb.clear((0.2, 0.3, 0.4, 0.5))
    draw(fb, pos, color, soup(n), varying_color, (), state=state)
    ref, _, _ = gl.render_draws(COLOR_VS, COLOR_FS, (W, H),
                                [({"in_pos": pos, "in_color": color}, None, state)],
                                clear=(0.2, 0.3, 0.4, 0.5), samples=4)
    mine = fb.resolve().color
    err = np.abs(mine - ref)
    # a centre far outside a sliver extrapolates its barycentrics, and float error with them
    assert err.max() < 5e-4 and (err > 2e-5).sum() <= 10, \
        f"{int((err > 2e-5).sum())} values off, max {err.max():.3g}"
    # the samples of a pixel do differ at edges (it is not one sample per pixel)
    assert (fb.color[0] != fb.color[1]).any(axis=2).sum() > 50


@pytest.mark.gl
@pytest.mark.parametrize("mode, size", [("lines", 1.0), ("lines", 2.5), ("points", 3.0)])
def test_multisample_lines_and_points_match_llvmpipe(gl, mode, size):
    # lines are GL's rectangles of the (unrounded) width, points their squares
    rng = np.random.default_rng(91)
    n = 30
    win = rng.uniform([2, 2], [W - 2, H - 2], (2 * n, 2))
    pos = window_to_clip(win)
    fb = MultisampleFramebuffer(W, H, 4, depth=False)
    kw = {"line_width": size} if mode == "lines" else {"point_size": size}
    draw(fb, pos, None, None, ones, (), mode=mode, blend="additive", depth_test=False, **kw)
    vs = COUNT_VS if mode == "lines" else COUNT_VS.replace(
        "gl_Position = in_pos;", f"gl_Position = in_pos; gl_PointSize = {size};")
    draws = [({"in_pos": pos}, None, RenderState(blend="additive", depth_test=False), mode)]
    if mode == "lines":
        draws = [draws[0] + (size,)]
    ref, _, _ = gl.render_draws(vs, COUNT_FS, (W, H), draws, samples=4)
    mine = fb.resolve().color[..., 0]
    ref = ref[..., 0]
    if mode == "points":
        np.testing.assert_array_equal(mine, ref)
    else:
        # samples on a rectangle's long edges, whose corners llvmpipe snaps from its
        # own fixed-point offsets, may fall either way: 8 of 3040 and 9 of 7595 here
        assert np.abs(mine - ref).sum() <= 0.004 * ref.sum()
    assert ref.sum() > 100


@pytest.mark.parametrize("samples", [2, 4, 8])
def test_each_sample_is_the_single_sample_coverage_at_its_position(samples):
    # window positions on the 1/256 grid and a power-of-two viewport: moving the
    # geometry by a sample's offset keeps it on the grid, so the reference
    # rasterizer's pixel-centre coverage of the moved triangles is that sample's
    # (inside the viewport, moved or not: clipping the moved triangles would
    # make other vertices)
    width, height = 64, 32
    rng = np.random.default_rng(92 + samples)
    n = 14
    win = rng.integers(256, 63 * 256, (3 * n, 2)) / 256.0
    win[:, 1] = rng.integers(256, 31 * 256, 3 * n) / 256.0
    fb = msaa_count(window_to_clip(win, width, height), soup(n), samples, width, height)
    for s, (sx, sy) in enumerate(SAMPLE_POSITIONS[samples]):
        moved = window_to_clip(win + [0.5 - sx, 0.5 - sy], width, height)
        want = coverage_count_ref(moved, soup(n), width, height)
        np.testing.assert_array_equal(fb.color[s, :, :, 0], want, err_msg=f"sample {s}")
    assert (fb.color[0, ..., 0] != fb.color[-1, ..., 0]).any()


def test_resolve_is_the_mean_and_a_full_screen_pass_covers_every_sample():
    fb = MultisampleFramebuffer(8, 6, 4, stencil=True)
    fb.clear((0.0, 0.0, 0.0, 1.0))
    for s in range(4):
        fb.color[s, 2, 3] = (s, 2 * s, 0.5, 1.0)
    out = fb.resolve()
    np.testing.assert_array_equal(out.color[2, 3], [1.5, 3.0, 0.5, 1.0])
    assert out.depth is None and out.color[0, 0, 3] == 1.0

    @njit
    def grey(x, y, uniforms):
        return (np.float32(0.25), np.float32(0.25), np.float32(0.25), np.float32(1.0))

    shade_fullscreen(fb, grey, (), blend="additive")
    np.testing.assert_array_equal(fb.color[:, 2, 3, 2], [0.75] * 4)
    np.testing.assert_array_equal(fb.resolve().color[0, 0], [0.25, 0.25, 0.25, 2.0])
    target = Framebuffer(8, 6)
    assert fb.resolve(target) is target
    with pytest.raises(ValueError, match="resolve target must be a 8x6"):
        fb.resolve(Framebuffer(4, 4))


@pytest.mark.parametrize("samples", [0, 3, 16, 4.0, True, "4"])
def test_sample_counts_are_checked(samples):
    with pytest.raises(ValueError, match=r"samples must be one of \[1, 2, 4, 8\]"):
        MultisampleFramebuffer(8, 8, samples)


def test_one_sample_is_the_single_sample_framebuffer():
    _, pos = random_triangles(93)
    n = pos.shape[0] // 3
    one = msaa_count(pos, soup(n), samples=1)
    fb = Framebuffer(W, H, depth=False)
    draw(fb, pos, None, soup(n), ones, (), blend="additive", depth_test=False)
    np.testing.assert_array_equal(one.color[0], fb.color)
