"""Setup stage: snapping, fill rule, tiny exact coverage, facing, validation."""

import numpy as np
import pytest

from softgl.raster import VisibilityBuffer, rasterize
from softgl.raster import setup as S
from softgl.raster.reference import coverage_count_ref, rasterize_ref

from .util import coverage_count, soup, window_to_clip


def test_snap_rounds_half_to_even_from_the_pixel_centre():
    # x_win = 0.5 is the centre of pixel 0: fixed point 0; one sub-pixel step is 1/256.
    assert S.snap(np.float32(0.5)) == 0
    assert S.snap(np.float32(1.5)) == 256
    assert S.snap(np.float32(0.5 + 1 / 256)) == 1
    # ties (half a sub-pixel step) go to even, as lrintf
    assert S.snap(np.float32(0.5 + 0.5 / 256)) == 0
    assert S.snap(np.float32(0.5 + 1.5 / 256)) == 2


def test_viewport_maps_ndc_corners_to_window_corners():
    hw, hh = np.float32(32), np.float32(24)
    one = np.float32(1)
    assert S.viewport(-one, -one, -one, one, hw, hh) == (0.0, 0.0, 0.0)
    assert S.viewport(one, one, one, one, hw, hh) == (64.0, 48.0, 1.0)
    # the divide: (2, 2, 0, 2) is the NDC point (1, 1, 0)
    x, y, z = S.viewport(np.float32(2), np.float32(2), np.float32(0), np.float32(2), hw, hh)
    assert (x, y, z) == (64.0, 48.0, 0.5)


def test_outcodes():
    f = np.float32
    assert S.outcode(f(0), f(0), f(0), f(1)) == 0
    assert S.outcode(f(2), f(0), f(0), f(1)) == S.OUT_X_POS | S.OUT_CLIP
    assert S.outcode(f(0), f(0), f(-2), f(1)) == S.OUT_NEAR | S.OUT_CLIP
    assert S.outcode(f(0), f(0), f(0), f(0)) == S.OUT_CLIP          # w = 0 cannot be divided
    assert S.outcode(f(np.nan), f(0), f(0), f(1)) & S.OUT_BAD


def _cov(win, width=5, height=4):
    pos = window_to_clip(win, width, height)
    vis = VisibilityBuffer(width, height)
    rasterize(vis, pos, soup(len(win) // 3))
    return (vis.tri_id >= 0).astype(int)


def test_tiny_triangle_literal_coverage():
    # A right triangle in a 5 x 4 target (GL window coordinates, y up), its
    # vertices on pixel centres: centres on the left and bottom edges are in,
    # those on the hypotenuse (including both its ends) are out.
    got = _cov([(0.5, 0.5), (4.5, 0.5), (0.5, 3.5)])
    expected = np.array([  # row 0 is the top of the image (GL row 3)
        [0, 0, 0, 0, 0],
        [1, 1, 0, 0, 0],
        [1, 1, 1, 0, 0],
        [1, 1, 1, 1, 0],
    ])
    np.testing.assert_array_equal(got, expected)


def test_fill_rule_horizontal_edge_goes_to_the_triangle_above():
    # Two triangles sharing the horizontal edge y = 2.5 (the centres of GL row 2,
    # array row 1 of a 4-row image): the row belongs to the upper triangle.
    lower = [(0.0, 0.0), (5.0, 2.5), (0.0, 2.5)]
    upper = [(0.0, 2.5), (5.0, 2.5), (5.0, 4.0)]
    lo = _cov(lower)
    up = _cov(upper)
    assert lo[1].sum() == 0          # array row 1 = GL row 2: not in the lower triangle
    assert up[1].sum() > 0
    assert np.all(lo + up <= 1)


def test_fill_rule_vertical_edge_goes_to_the_triangle_on_its_right():
    left = [(0.0, 0.0), (2.5, 0.0), (2.5, 4.0)]
    right = [(2.5, 0.0), (5.0, 0.0), (2.5, 4.0)]
    lc, rc = _cov(left), _cov(right)
    assert lc[:, 2].sum() == 0 and rc[:, 2].sum() > 0
    assert np.all(lc + rc <= 1)


def test_winding_and_back_face_culling():
    ccw = window_to_clip([(1, 1), (60, 2), (30, 40)])
    cw = ccw[[0, 2, 1]]
    idx = soup(1)
    for pos, front in ((ccw, True), (cw, False)):
        vis = VisibilityBuffer(64, 48)
        rasterize(vis, pos, idx, cull_back=True)
        assert (vis.tri_id >= 0).any() == front
        vis.clear()
        rasterize(vis, pos, idx)                  # no culling: both drawn, the same pixels
        assert (vis.tri_id >= 0).sum() == coverage_count_ref(ccw, idx, 64, 48).sum()


def test_degenerate_triangles_draw_nothing():
    pos = window_to_clip([(1, 1), (10, 10), (20, 20),      # collinear
                          (5, 5), (5, 5), (30, 7),         # repeated vertex
                          (7.1, 7.1), (7.1, 7.1), (7.1, 7.1)])
    vis = VisibilityBuffer(64, 48)
    stats = rasterize(vis, pos, soup(3))
    assert stats.pieces == 0 and (vis.tri_id < 0).all()


def test_validation_errors():
    vis = VisibilityBuffer(8, 8)
    pos = np.zeros((3, 4), np.float32)
    idx = np.array([[0, 1, 2]], np.int32)
    with pytest.raises(ValueError, match="float32"):
        rasterize(vis, pos.astype(np.float64), idx)
    with pytest.raises(ValueError, match=r"\(N, 4\)"):
        rasterize(vis, pos[:, :3], idx)
    with pytest.raises(ValueError, match="int32"):
        rasterize(vis, pos, idx.astype(np.int64))
    with pytest.raises(ValueError, match=r"\(T, 3\)"):
        rasterize(vis, pos, idx.reshape(3, 1))
    with pytest.raises(ValueError, match="lie in"):
        rasterize(vis, pos, np.array([[0, 1, 3]], np.int32))
    with pytest.raises(ValueError, match="lie in"):
        rasterize(vis, pos, np.array([[0, -1, 2]], np.int32))
    with pytest.raises(ValueError, match="depth_func"):
        rasterize(vis, pos, idx, depth_func="greater")
    with pytest.raises(ValueError):
        VisibilityBuffer(0, 8)
    # empty inputs are fine
    rasterize(vis, np.zeros((0, 4), np.float32), np.zeros((0, 3), np.int32))
    assert (vis.tri_id < 0).all()


def test_tiny_targets_and_ids():
    # 1 x 1 and odd sizes; tri_id = id_base + t
    for w, h in ((1, 1), (3, 7), (65, 1), (1, 130)):
        pos = window_to_clip([(-1, -1), (w + 2, -1), (-1, h + 2)], w, h)
        vis = VisibilityBuffer(w, h)
        rasterize(vis, pos, soup(1), id_base=17)
        assert (vis.tri_id == 17).sum() == coverage_count_ref(pos, soup(1), w, h).sum()
        tid, depth = rasterize_ref(pos, soup(1), w, h, id_base=17)
        np.testing.assert_array_equal(vis.tri_id, tid)


def test_forward_count_matches_reference_count():
    rng = np.random.default_rng(3)
    win = rng.uniform(-5, 70, (60, 2))
    pos = window_to_clip(win)
    np.testing.assert_array_equal(coverage_count(pos, soup(20)), coverage_count_ref(pos, soup(20), 64, 48))
