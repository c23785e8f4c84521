"""Arrays reused across calls (the rasterizer's setup store, ``out=`` arguments) change nothing."""

import numpy as np
import pytest

from softgl.raster import VisibilityBuffer, rasterize, triangle_setup
from softgl.shaders.terrain import to_clip


def _mesh(rng, n, spread):
    w = rng.uniform(0.3, 3.0, 3 * n)
    pos = np.concatenate([rng.uniform(-spread, spread, (3 * n, 2)) * w[:, None],
                          rng.uniform(-1.2, 1.2, (3 * n, 1)) * w[:, None], w[:, None]], axis=1)
    return pos.astype(np.float32), np.arange(3 * n, dtype=np.int32).reshape(n, 3)


def test_a_reused_visibility_buffer_rasterizes_like_a_fresh_one():
    # A big mesh first (the store grows), then smaller ones with clipped
    # triangles (leftovers of the first call must not leak into them).
    rng = np.random.default_rng(11)
    w, h = 96, 64
    used = VisibilityBuffer(w, h)
    for n, spread in ((900, 1.1), (40, 2.5), (7, 1.6), (0, 1.0), (300, 3.0)):
        pos, idx = _mesh(rng, n, spread)
        used.clear()
        s1 = rasterize(used, pos, idx)
        fresh = VisibilityBuffer(w, h)
        s2 = rasterize(fresh, pos, idx)
        assert s1 == s2
        np.testing.assert_array_equal(used.tri_id, fresh.tri_id)
        np.testing.assert_array_equal(used.depth, fresh.depth)


def test_out_arguments_are_written_and_checked():
    rng = np.random.default_rng(2)
    pos, idx = _mesh(rng, 50, 1.3)
    out = np.full((50, 9), np.nan)
    assert triangle_setup(pos, idx, 64, 48, out=out) is out
    np.testing.assert_array_equal(out, triangle_setup(pos, idx, 64, 48))
    with pytest.raises(ValueError, match="out must be"):
        triangle_setup(pos, idx, 64, 48, out=np.empty((49, 9)))
    world = rng.uniform(-3, 3, (20, 3)).astype(np.float32)
    vp = np.eye(4, dtype=np.float32)
    clip = np.full((20, 4), np.nan, np.float32)
    assert to_clip(world, vp, out=clip) is clip
    np.testing.assert_array_equal(clip, to_clip(world, vp))
    with pytest.raises(ValueError, match="out must be"):
        to_clip(world, vp, out=np.empty((20, 4), np.float64))
