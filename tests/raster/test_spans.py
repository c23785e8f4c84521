"""next_run: the walk over one mesh's pixels of a visibility buffer row (softgl/raster/spans.py)."""

import numpy as np
from hypothesis import given, settings, strategies as st

from softgl.raster import next_run
from softgl.raster.spans import NO_MASK


def _runs(tri_id, r, id_lo, n_tri, mask, use_mask, cap):
    cols = np.empty(cap, np.int64)
    tris = np.empty(cap, np.int64)
    out, c = [], 0
    while c < tri_id.shape[1]:
        n, c = next_run(tri_id, r, c, id_lo, n_tri, mask, use_mask, cols, tris)
        out.append((cols[:n].tolist(), tris[:n].tolist(), c))
    return out


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.integers(1, 9), st.integers(0, 5), st.integers(0, 8),
       st.booleans(), st.integers(0, 2**31 - 1))
def test_runs_are_the_mesh_pixels_in_order_full_or_ending_the_row(width, cap, id_lo, n_tri,
                                                                  use_mask, seed):
    rng = np.random.default_rng(seed)
    tri_id = rng.integers(-1, 15, size=(3, width)).astype(np.int32)
    mask = rng.integers(0, 2, size=(3, width)).astype(np.uint8) if use_mask else NO_MASK
    for r in range(3):
        runs = _runs(tri_id, r, id_lo, n_tri, mask, use_mask, cap)
        want = [c for c in range(width) if id_lo <= tri_id[r, c] < id_lo + n_tri
                and not (use_mask and mask[r, c] == 0)]
        assert [c for cols, _, _ in runs for c in cols] == want
        assert [t for _, tris, _ in runs for t in tris] == [int(tri_id[r, c]) - id_lo for c in want]
        assert runs[-1][2] == width
        for cols, _, end in runs[:-1]:
            assert len(cols) == cap and end == cols[-1] + 1   # full, and resumes after its last
        assert all(len(cols) <= cap for cols, _, _ in runs)


def test_an_empty_row_is_one_empty_run():
    tri_id = np.full((1, 7), -1, np.int32)
    assert _runs(tri_id, 0, 0, 4, NO_MASK, False, 3) == [([], [], 7)]
