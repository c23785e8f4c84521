"""GL's scissor test in rasterize() and draw(): only pixels inside the box are touched.

A scissored draw is the same draw unscissored inside the box and leaves
every pixel outside it as it was (GL 4.6 §14.9.2); the box is in window
pixels with y up and may reach past the viewport or be empty.  Checked
against the unscissored draw, exactly, and against llvmpipe with the same
glScissor.
"""

import numpy as np
import pytest
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import VisibilityBuffer, draw, rasterize
from softgl.raster.visibility import scissor_box

from .test_forward import COLOR_FS, COLOR_VS, _scene, varying_color

W, H = 150, 100      # 3 x 2 tiles of 64: boxes that cut tiles, span them, or miss them

BOXES = [(10, 5, 37, 20), (-20, -10, 60, 200), (70, 30, 500, 9), (0, 0, W, H), (5, 5, 0, 10),
         (3, 4, 1, 1), (W + 5, 0, 10, 10)]


def _inside(box):
    """(H, W) bool: the pixels GL's box (x, y, w, h) covers, rows from the top."""
    x, y, w, h = box
    cols = np.arange(W)
    rows_up = H - 1 - np.arange(H)                        # window y of each array row
    return ((rows_up[:, None] >= y) & (rows_up[:, None] < y + h)
            & (cols[None, :] >= x) & (cols[None, :] < x + w))


@pytest.mark.parametrize("box", BOXES)
def test_rasterize_inside_the_box_is_the_unscissored_result(box):
    pos, idx, _ = _scene(11, n=60)
    whole = VisibilityBuffer(W, H)
    rasterize(whole, pos, idx)
    vis = VisibilityBuffer(W, H)
    vis.tri_id[:] = 7
    vis.depth[:] = 0.75          # an earlier draw's depth: the test still applies inside
    rasterize(vis, pos, idx, scissor=box)
    ref = VisibilityBuffer(W, H)
    ref.tri_id[:] = 7
    ref.depth[:] = 0.75
    rasterize(ref, pos, idx)
    inside = _inside(box)
    np.testing.assert_array_equal(vis.tri_id[inside], ref.tri_id[inside])
    np.testing.assert_array_equal(vis.depth[inside], ref.depth[inside])
    assert (vis.tri_id[~inside] == 7).all() and (vis.depth[~inside] == 0.75).all()
    if box == BOXES[0]:
        assert (whole.tri_id[inside] >= 0).sum() > 100 and (whole.tri_id[~inside] >= 0).sum() > 100


@pytest.mark.parametrize("box", BOXES[:3])
@pytest.mark.parametrize("blend", [None, "additive"])
def test_draw_inside_the_box_is_the_unscissored_draw(box, blend):
    pos, idx, color = _scene(12, n=40)
    clear = (0.1, 0.2, 0.3, 0.4)
    fb, ref = Framebuffer(W, H), Framebuffer(W, H)
    fb.clear(clear)
    ref.clear(clear)
    draw(fb, pos, color, idx, varying_color, (), blend=blend, scissor=box)
    draw(ref, pos, color, idx, varying_color, (), blend=blend)
    inside = _inside(box)
    np.testing.assert_array_equal(fb.color[inside], ref.color[inside])
    np.testing.assert_array_equal(fb.depth[inside], ref.depth[inside])
    np.testing.assert_array_equal(fb.color[~inside], np.broadcast_to(np.float32(clear), fb.color[~inside].shape))
    assert (fb.depth[~inside] == 1.0).all()


@njit
def _counting(v, x, y, calls):
    calls[0] += 1.0
    return (v[0], v[1], v[2], v[3])


def test_fragments_outside_the_box_are_not_shaded():
    pos, idx, color = _scene(13, n=20)
    calls = np.zeros(1, np.float64)
    fb = Framebuffer(W, H, depth=False)
    draw(fb, pos, color, idx, _counting, calls, scissor=(0, 0, 0, 0))
    assert calls[0] == 0 and (fb.color == 0).all()
    box = (70, 45, 8, 8)
    draw(fb, pos, color, idx, _counting, calls, scissor=box)
    assert 0 < calls[0] <= 64 * 20    # at most 64 pixels, each under at most 20 triangles
    inside = _inside(box)
    assert (fb.color[inside][:, 3] > 0).any() and (fb.color[~inside] == 0).all()


@pytest.mark.gl
@pytest.mark.parametrize("box", BOXES[:3])
def test_scissored_blending_matches_llvmpipe(gl, box):
    pos, idx, color = _scene(14, n=30)
    fb = Framebuffer(W, H)
    fb.clear((0.1, 0.2, 0.3, 0.4))
    draw(fb, pos, color, idx, varying_color, (), blend="alpha", depth_test=False, scissor=box)
    gl.scissor = box
    try:
        img = gl.render_mesh_blended(COLOR_VS, COLOR_FS, (W, H), {"in_pos": pos, "in_color": color},
                                     idx, blend="alpha", clear=(0.1, 0.2, 0.3, 0.4))
    finally:
        gl.scissor = None
    inside = _inside(box)
    assert (np.abs(img[~inside] - np.float32([0.1, 0.2, 0.3, 0.4])) == 0).all()
    assert np.abs(fb.color - img).max() < 1e-5


@pytest.mark.parametrize("bad", [(1, 2, 3), (0, 0, -1, 4), (0, 0, 4, -1), (0.5, 0, 4, 4),
                                 (True, 0, 4, 4), (float("nan"), 0, 4, 4), "box", 5,
                                 (0, 0, 2**31, 4)])
def test_bad_scissor_boxes_are_refused(bad):
    with pytest.raises(ValueError, match="scissor"):
        scissor_box(bad, W, H)
    pos, idx, color = _scene(15, n=3)
    with pytest.raises(ValueError, match="scissor"):
        rasterize(VisibilityBuffer(W, H), pos, idx, scissor=bad)
    with pytest.raises(ValueError, match="scissor"):
        draw(Framebuffer(W, H), pos, color, idx, varying_color, (), scissor=bad)


def test_the_box_in_tile_loop_terms():
    assert scissor_box(None, 64, 32) == (0, 63, 0, 31)
    assert scissor_box((3, 4, 10, 2), 64, 32) == (3, 12, 4, 5)
    assert scissor_box(np.array([0, 0, 0, 0]), 64, 32) == (0, -1, 0, -1)
