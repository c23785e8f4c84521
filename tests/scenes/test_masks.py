"""Pixel masks of the frame pipeline against brute-force NumPy."""

import numpy as np
import pytest

from softgl.raster import VisibilityBuffer
from softgl.scenes.masks import copy_where_ids, id_range_mask, stencil_clear


def _brute_dilate(ids, lo, hi, rx, ry):
    hit = (ids >= lo) & (ids < hi)
    h, w = hit.shape
    out = np.zeros_like(hit)
    for r, c in zip(*np.nonzero(hit)):
        out[max(0, r - ry):r + ry + 1, max(0, c - rx):c + rx + 1] = True
    return out


@pytest.mark.parametrize("shape,rx,ry", [((37, 300), 3, 2), ((5, 129), 0, 0), ((64, 257), 9, 40),
                                         ((1, 1), 1, 1), ((20, 130), 200, 1)])
def test_id_range_mask_is_the_dilated_id_range(shape, rx, ry):
    rng = np.random.default_rng(sum(shape))
    ids = rng.integers(-1, 40, shape).astype(np.int32)
    ids[rng.random(shape) < 0.8] = -1          # sparse hits, so the dilation shows
    got = id_range_mask(ids, 10, 20, rx, ry)
    assert got.dtype == np.bool_
    np.testing.assert_array_equal(got, _brute_dilate(ids, 10, 20, rx, ry))
    work = (np.empty(shape, np.uint8), np.full(shape, 7, np.uint8))
    np.testing.assert_array_equal(id_range_mask(ids, 10, 20, rx, ry, work=work), got)


def test_stencil_clear_and_copy_where_ids():
    rng = np.random.default_rng(4)
    vis = VisibilityBuffer(150, 40)
    vis.tri_id[:] = 5
    vis.depth[:] = 0.5
    mask = rng.random((40, 150)) < 0.5
    stencil_clear(vis, mask)
    assert (vis.tri_id == -1).all()
    np.testing.assert_array_equal(vis.depth, np.where(mask, 1.0, 0.0).astype(np.float32))
    ids = rng.integers(-1, 10, (40, 150)).astype(np.int32)
    src = rng.random((40, 150, 4), dtype=np.float32)
    dst = np.zeros_like(src)
    copy_where_ids(dst, src, ids, 2, 6, mask)
    sel = (ids >= 2) & (ids < 6) & mask
    np.testing.assert_array_equal(dst[sel], src[sel])
    assert (dst[~sel] == 0).all()
