"""Clipping and robustness: near plane, behind the eye, huge and non-finite input."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from softgl import transform
from softgl.raster import VisibilityBuffer, rasterize
from softgl.raster.reference import rasterize_ref

from .util import H, W, gl_coverage, random_clip_triangles, soup

MVP = transform.perspective(60.0, W / H, 0.5, 10.0)


def _draw(pos, idx, **kw):
    vis = VisibilityBuffer(W, H)
    stats = rasterize(vis, pos, idx, **kw)
    return vis, stats


def test_triangle_behind_the_eye_draws_nothing():
    p = np.array([[-1.0, -1.0, 2.0], [1.0, -1.0, 3.0], [0.0, 1.0, 2.5]])   # z > 0: behind
    vis, stats = _draw(transform.to_clip(MVP, p), soup(1))
    assert stats.pieces == 0 and (vis.tri_id < 0).all()


def test_triangle_straddling_the_near_plane_is_clipped_not_dropped():
    # Two vertices in front of the camera, one behind it; without clipping the
    # projected triangle would be inverted ("external" triangle).
    p = np.array([[-1.0, -0.6, -3.0], [1.0, -0.6, -3.0], [0.0, -0.6, 2.0]])
    pos = transform.to_clip(MVP, p)
    assert (pos[:, 3] < 0).any()
    vis, stats = _draw(pos, soup(1))
    assert stats.pieces >= 1
    drawn = vis.tri_id == 0
    assert drawn.sum() > 100
    # the visible part is the floor between the two front vertices and the near plane:
    # it fills the bottom of the image, all of it below the horizon
    rows = np.nonzero(drawn.any(axis=1))[0]
    assert rows.max() == H - 1 and rows.min() > H // 2
    tid, depth = rasterize_ref(pos, soup(1), W, H)
    np.testing.assert_array_equal(vis.tri_id, tid)
    np.testing.assert_array_equal(vis.depth, depth)
    # nearer at the bottom of the image than at its top edge
    assert depth[rows.max()][drawn[rows.max()]].max() < depth[rows.min()][drawn[rows.min()]].min()
    # a triangle whose cut by the near plane is in view (a horizontal line at
    # y_win = 15.69): drawn down to the cut, where depth falls steeply to 0
    p = np.array([[-1.0, -0.3, -3.0], [1.0, -0.3, -3.0], [0.0, 0.1, 2.0]])
    pos = transform.to_clip(MVP, p)
    vis, stats = _draw(pos, soup(1))
    drawn = vis.tri_id == 0
    assert stats.pieces >= 2 and drawn.sum() > 100
    assert drawn[H - 1 - 16].all() and not drawn[H - 1 - 15].any()
    assert vis.depth[H - 1 - 16].max() < 0.25


@pytest.mark.gl
def test_near_plane_and_behind_the_eye_match_llvmpipe(gl):
    rng = np.random.default_rng(9)
    # eye-space triangles around the camera: many cross z = -near, some lie behind
    p = rng.uniform([-3, -2, -6], [3, 2, 2], (3 * 50, 3))
    pos = transform.to_clip(MVP, p)
    idx = soup(50)
    vis, stats = _draw(pos, idx, depth_func="always")
    gl_count, gl_last = gl_coverage(gl, pos, idx)
    diff = int((vis.tri_id != gl_last).sum())
    print(f"near-plane scene: {diff} pixels differ from llvmpipe ({stats.pieces} pieces from 50 triangles)")
    assert diff == 0


def test_depth_is_independent_of_submission_order():
    rng = np.random.default_rng(12)
    pos, idx = random_clip_triangles(rng, 60, spread=1.2, w_range=(0.3, 3.0), z_range=(-1.5, 1.5))
    vis, _ = _draw(pos, idx)
    for seed in range(3):
        perm = np.random.default_rng(seed).permutation(idx.shape[0])
        vis_p, _ = _draw(pos, idx[perm])
        np.testing.assert_array_equal(vis_p.depth, vis.depth)
        mapped = np.where(vis_p.tri_id >= 0, perm[np.maximum(vis_p.tri_id, 0)], -1)
        np.testing.assert_array_equal(mapped, vis.tri_id)


def test_non_finite_triangles_are_dropped():
    rng = np.random.default_rng(13)
    pos, idx = random_clip_triangles(rng, 10)
    clean, _ = _draw(pos, idx[5:])
    bad = pos.copy()
    bad[0, 0] = np.nan        # triangle 0
    bad[4, 3] = np.inf        # triangle 1
    bad[8, 1] = -np.inf       # triangle 2
    bad[9:15] = np.nan        # triangles 3 and 4
    vis, stats = _draw(bad, idx)
    assert not np.isin(vis.tri_id, [0, 1, 2, 3, 4]).any()
    np.testing.assert_array_equal(np.where(vis.tri_id >= 0, vis.tri_id - 5, -1), clean.tri_id)


@settings(max_examples=25)
@given(st.lists(st.tuples(*[st.floats(-1e30, 1e30, allow_nan=False, allow_infinity=False)] * 4),
                min_size=3, max_size=15),
       st.integers(0, 2**32 - 1))
def test_huge_and_degenerate_coordinates_match_reference(verts, seed):
    pos = np.array(verts, np.float64)
    pos = np.clip(pos, -3e38, 3e38).astype(np.float32)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, pos.shape[0], (8, 3)).astype(np.int32)
    vis, _ = _draw(pos, idx)
    tid, depth = rasterize_ref(pos, idx, W, H)
    np.testing.assert_array_equal(vis.tri_id, tid)
    np.testing.assert_array_equal(vis.depth, depth)
    assert ((vis.depth >= 0) & (vis.depth <= 1)).all()


def test_huge_triangle_covering_the_screen():
    # vertices far outside the viewport (1e7 w): clipped to the frustum, no overflow
    pos = np.array([[-1e7, -1e7, 0.0, 1.0], [1e7, -1e7, 0.0, 1.0], [0.0, 1e7, 0.0, 1.0]], np.float32)
    vis, stats = _draw(pos, soup(1))
    assert (vis.tri_id == 0).all()
    np.testing.assert_allclose(vis.depth, 0.5, atol=1e-6)
