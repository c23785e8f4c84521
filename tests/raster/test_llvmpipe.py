"""Coverage and depth against Mesa llvmpipe drawing the same triangles.

With the same fill rule, the same 8 sub-pixel bits and the same float32
viewport and clipping arithmetic the target is zero differing pixels; each
test prints the count it found.
"""

import numpy as np
import pytest

from softgl.raster import VisibilityBuffer, rasterize

from .util import H, W, coverage_count, gl_coverage, random_clip_triangles, soup, window_to_clip

pytestmark = pytest.mark.gl


def _report(name, ours_count, gl_count, ours_last=None, gl_last=None):
    n_count = int((ours_count != gl_count).sum())
    msg = f"{name}: {n_count} pixels with a different coverage count"
    n_last = 0
    if ours_last is not None:
        n_last = int((ours_last != gl_last).sum())
        msg += f", {n_last} with a different last triangle"
    print(msg)
    return n_count + n_last


def _last_drawn(pos, idx, cull_back=False):
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, idx, depth_func="always", cull_back=cull_back)
    return vis.tri_id.astype(np.int64)


@pytest.mark.parametrize("mode", ["half_pixel_grid", "subpixel_grid", "float"])
def test_screen_triangles_coverage_matches_llvmpipe(gl, mode):
    rng = np.random.default_rng({"half_pixel_grid": 1, "subpixel_grid": 2, "float": 3}[mode])
    total = 0
    for _ in range(3):
        n = 120
        if mode == "half_pixel_grid":     # many pixel centres exactly on edges and vertices
            win = np.stack([rng.integers(-8, 2 * W + 8, 3 * n), rng.integers(-8, 2 * H + 8, 3 * n)], 1) / 2
        elif mode == "subpixel_grid":     # exactly representable fixed-point vertices
            win = np.stack([rng.integers(-8 * 256, (W + 8) * 256, 3 * n),
                            rng.integers(-8 * 256, (H + 8) * 256, 3 * n)], 1) / 256
        else:                             # arbitrary floats: rounding in the snap
            win = np.stack([rng.uniform(-8, W + 8, 3 * n), rng.uniform(-8, H + 8, 3 * n)], 1)
        pos, idx = window_to_clip(win), soup(n)
        gl_count, gl_last = gl_coverage(gl, pos, idx)
        total += _report(mode, coverage_count(pos, idx), gl_count, _last_drawn(pos, idx), gl_last)
    assert total == 0


def test_perspective_and_clipped_triangles_coverage_matches_llvmpipe(gl):
    # Random clip coordinates with random w (odd viewport size, so the viewport
    # scale is not a power of two): near/far clipping, vertices behind the eye,
    # triangles crossing the viewport edges.
    rng = np.random.default_rng(4)
    total = 0
    for _ in range(4):
        pos, idx = random_clip_triangles(rng, 60, spread=2.0, w_range=(-1.5, 3.0), z_range=(-2.0, 2.0))
        gl_count, gl_last = gl_coverage(gl, pos, idx)
        total += _report("clip-space", coverage_count(pos, idx), gl_count, _last_drawn(pos, idx), gl_last)
    assert total == 0


def test_back_face_culling_matches_llvmpipe(gl):
    rng = np.random.default_rng(5)
    pos, idx = random_clip_triangles(rng, 80, spread=1.2, w_range=(0.5, 2.0))
    attrs = {"in_pos": pos, "in_id": np.repeat(np.arange(80, dtype=np.float32), 3)[:, None]}
    from .util import ID_FS, ID_VS
    img = gl.render_mesh(ID_VS, ID_FS, (W, H), attrs, idx, depth_test=False, cull_back=True,
                         clear=(0.0, -1.0, 0.0, 0.0))
    gl_last = np.rint(img[:, :, 1]).astype(np.int64)
    ours = _last_drawn(pos, idx, cull_back=True)
    print(f"culled: {int((ours != gl_last).sum())} differing pixels")
    np.testing.assert_array_equal(ours, gl_last)


def test_depth_matches_llvmpipe(gl):
    rng = np.random.default_rng(6)
    pos, idx = random_clip_triangles(rng, 40, spread=1.3, w_range=(0.5, 3.0), z_range=(-1.2, 1.2))
    from .util import ID_FS, ID_VS
    attrs = {"in_pos": pos, "in_id": np.repeat(np.arange(40, dtype=np.float32), 3)[:, None]}
    img, gl_depth = gl.render_mesh(ID_VS, ID_FS, (W, H), attrs, idx, depth_test=True,
                                   clear=(0.0, -1.0, 0.0, 0.0), return_depth=True)
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, idx)
    drawn = vis.tri_id >= 0
    gl_drawn = img[:, :, 1] >= 0
    np.testing.assert_array_equal(drawn, gl_drawn)
    # llvmpipe interpolates depth in float32 and stores 24-bit unorm
    err = np.abs(vis.depth - gl_depth)[drawn]
    print(f"depth vs llvmpipe: max abs err {err.max():.2e} over {drawn.sum()} pixels")
    assert err.max() < 2e-6
    # where the nearest triangle is unambiguous, both keep the same one
    clear_win = drawn & (np.rint(img[:, :, 1]) == vis.tri_id)
    print(f"same nearest triangle on {clear_win.sum()} of {drawn.sum()} pixels")
    assert clear_win.sum() >= drawn.sum() - 8
