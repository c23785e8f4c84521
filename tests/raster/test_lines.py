"""Line segments (draw(..., mode="lines" | "line_strip" | "line_loop")).

Coverage is checked two ways: exactly against GL's diamond-exit rule
written out here from its definition (the segment meets the fragment's
diamond, the end's diamond excluded, ties broken by moving both ends by
-(eps, eps**2)), in exact rational arithmetic; and against llvmpipe, which
approximates the rule at a segment's ends, so there the test allows what
GL allows an implementation (each differing fragment within one unit of
one the other produced, the count off by at most one).  Depth and
varyings are compared with llvmpipe on the fragments both produce.
"""

from fractions import Fraction

import numpy as np
import pytest
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import RenderState, draw
from softgl.raster.lines import line_width_value, segments

from .test_forward import COLOR_FS, COLOR_VS
from .util import window_to_clip

EPS = Fraction(1, 2 ** 60)


def _l1(px, py, cx, cy):
    return abs(px - cx) + abs(py - cy)


def diamond_exit(a, b, width=None, height=None):
    """GL's fragments of the segment a -> b (window coordinates, exact), as a set of
    (col, row), those in the viewport when its size is given."""
    ax, ay = Fraction(a[0]) - EPS, Fraction(a[1]) - EPS * EPS
    bx, by = Fraction(b[0]) - EPS, Fraction(b[1]) - EPS * EPS
    dx, dy = bx - ax, by - ay
    out = set()
    lo_x, hi_x = int(np.floor(min(a[0], b[0]))) - 1, int(np.floor(max(a[0], b[0]))) + 1
    lo_y, hi_y = int(np.floor(min(a[1], b[1]))) - 1, int(np.floor(max(a[1], b[1]))) + 1
    for c in range(lo_x, hi_x + 1):
        for r in range(lo_y, hi_y + 1):
            cx, cy = Fraction(2 * c + 1, 2), Fraction(2 * r + 1, 2)
            ts = [Fraction(0), Fraction(1)]
            if dx:
                ts.append(min(max((cx - ax) / dx, Fraction(0)), Fraction(1)))
            if dy:
                ts.append(min(max((cy - ay) / dy, Fraction(0)), Fraction(1)))
            meets = min(_l1(ax + t * dx, ay + t * dy, cx, cy) for t in ts) < Fraction(1, 2)
            if meets and not _l1(bx, by, cx, cy) < Fraction(1, 2):
                out.add((c, r))
    if width is not None:
        out = {(c, r) for c, r in out if 0 <= c < width and 0 <= r < height}
    return out


def wide_diamond_exit(a, b, w, width, height):
    """GL's non-antialiased wide line: the segment moved by -(w-1)/2 across its major
    axis, each fragment a column (x-major) or row of w."""
    a = [Fraction(v) for v in a]
    b = [Fraction(v) for v in b]
    xmajor = abs(b[0] - a[0]) >= abs(b[1] - a[1])
    k = 1 if xmajor else 0
    shift = Fraction(w - 1, 2)
    a[k] -= shift
    b[k] -= shift
    out = set()
    for c, r in diamond_exit(a, b):
        for j in range(w):
            f = (c, r + j) if xmajor else (c + j, r)
            if 0 <= f[0] < width and 0 <= f[1] < height:
                out.add(f)
    return out


@njit
def count_fragment(v, x, y, uniforms):
    return (np.float32(1.0), np.float32(0.0), np.float32(0.0), np.float32(1.0))


def drawn(width, height, win, pairs, line_width=1, mode="lines"):
    """softgl's coverage count per pixel, (col, row) sets per segment drawn alone."""
    pos = window_to_clip(win, width, height)
    out = []
    for a, b in pairs:
        fb = Framebuffer(width, height, depth=False)
        draw(fb, pos, None, np.array([a, b], np.int32), count_fragment, (), mode=mode,
             line_width=line_width, blend="additive", depth_test=False)
        count = fb.color[::-1, :, 0]          # row 0 = window y 0
        assert count.max() <= 1
        out.append({(int(c), int(r)) for r, c in np.argwhere(count > 0)})
    return out


def grid_lines(rng, n, width, height):
    """Segments with ends on the 1/256 grid (snapping keeps them): random, on pixel
    centres, corners, halves and quarters, axis-aligned and diagonal."""
    pts = []
    for k in range(n):
        kind = k % 6
        if kind == 0:
            p = rng.integers(0, 256 * np.array([width, height]), (2, 2)) / 256
        elif kind == 1:
            p = rng.integers(0, [width, height], (2, 2)) + 0.5
        elif kind == 2:
            p = rng.integers(0, [width, height], (2, 2)) * 1.0
        elif kind == 3:
            p = rng.integers(0, 4 * np.array([width, height]), (2, 2)) / 4
        elif kind == 4:                         # horizontal or vertical
            p = rng.integers(0, 2 * np.array([width, height]), (2, 2)) / 2
            p[1, k % 2] = p[0, k % 2]
        else:                                   # slope +-1
            p = rng.integers(0, 4 * np.array([width, height]), (2, 2)) / 4
            d = min(abs(p[1, 0] - p[0, 0]), height / 2)
            p[1] = p[0] + (d, d if k % 4 < 2 else -d)
        pts.append(p)
    win = np.concatenate(pts)
    win = np.clip(win, 0.0, [width - 1 / 256, height - 1 / 256])
    return win, [(2 * k, 2 * k + 1) for k in range(n)]


@pytest.mark.parametrize("line_width", [1, 2, 3])
def test_lines_are_the_diamond_exit_rule_exactly(line_width):
    # a power-of-two viewport keeps grid positions exact through the viewport transform
    width, height = 32, 16
    rng = np.random.default_rng(60 + line_width)
    win, pairs = grid_lines(rng, 60, width, height)
    got = drawn(width, height, win, pairs, line_width)
    total = 0
    for (a, b), mine in zip(pairs, got):
        want = wide_diamond_exit(win[a], win[b], line_width, width, height)
        assert mine == want, (f"segment {win[a].tolist()} -> {win[b].tolist()}: softgl only "
                              f"{sorted(mine - want)}, GL's rule only {sorted(want - mine)}")
        total += len(want)
    assert total > 200


def test_strips_and_loops_draw_each_segment_half_open():
    width, height = 32, 16
    win = np.array([[2.5, 2.5], [20.5, 3.5], [24.5, 12.5], [6.5, 14.5]])
    pos = window_to_clip(win, width, height)
    expect = {}
    for mode, pairs in (("line_strip", [(0, 1), (1, 2), (2, 3)]),
                        ("line_loop", [(0, 1), (1, 2), (2, 3), (3, 0)])):
        want = np.zeros((height, width))
        for a, b in pairs:
            for c, r in diamond_exit(win[a], win[b], width, height):
                want[r, c] += 1
        fb = Framebuffer(width, height, depth=False)
        draw(fb, pos, None, None, count_fragment, (), mode=mode, blend="additive",
             depth_test=False)
        np.testing.assert_array_equal(fb.color[::-1, :, 0], want)
        expect[mode] = want
    # the loop closes on vertex 0: its fragment is drawn once, by the last segment's start
    assert expect["line_loop"][2, 2] == 1 and expect["line_strip"][2, 2] == 1
    assert expect["line_loop"].sum() > expect["line_strip"].sum()


def test_segments_of_each_mode():
    v = np.array([4, 7, 1, 9, 3], np.int32)
    np.testing.assert_array_equal(segments("lines", v), [[4, 7], [1, 9]])
    np.testing.assert_array_equal(segments("line_strip", v), [[4, 7], [7, 1], [1, 9], [9, 3]])
    np.testing.assert_array_equal(segments("line_loop", v[:3]), [[4, 7], [7, 1], [1, 4]])
    np.testing.assert_array_equal(segments("line_loop", v[:2]), [[4, 7], [7, 4]])
    assert segments("line_strip", v[:1]).shape == (0, 2)
    assert segments("lines", v[:1]).shape == (0, 2)
    assert [line_width_value(x) for x in (0.2, 1, 1.49, 1.5, 2.6, 1000)] == [1, 1, 1, 2, 3, 255]


def test_line_arguments_are_checked():
    fb = Framebuffer(8, 8)
    pos = window_to_clip(np.array([[1.0, 1.0], [6.0, 5.0]]), 8, 8)
    for bad in (0, -1, float("nan"), float("inf"), "2", True, [1]):
        with pytest.raises(ValueError, match="line_width"):
            draw(fb, pos, None, None, count_fragment, (), mode="lines", line_width=bad)
    with pytest.raises(ValueError, match="line_width is for the line modes"):
        draw(fb, pos, None, np.array([[0, 1, 1]], np.int32), count_fragment, (), line_width=2)
    with pytest.raises(ValueError, match="point_size is for mode='points'"):
        draw(fb, pos, None, None, count_fragment, (), mode="lines", point_size=2)
    with pytest.raises(ValueError, match="1-D array of vertex indices"):
        draw(fb, pos, None, np.array([[0, 1]], np.int32), count_fragment, (), mode="lines")
    with pytest.raises(ValueError, match=r"indices must lie in \[0, 2\)"):
        draw(fb, pos, None, np.array([0, 2], np.int32), count_fragment, (), mode="line_strip")
    with pytest.raises(ValueError, match="mode must be one of"):
        draw(fb, pos, None, None, count_fragment, (), mode="line")


def test_degenerate_and_outside_segments_draw_nothing():
    fb = Framebuffer(16, 16, depth=False)
    fb.clear((0, 0, 0, 0))
    win = np.array([[3.3, 4.4], [3.3, 4.4], [-9.0, 3.0], [-2.0, 12.0], [5.0, 5.0], [9.0, 9.0]])
    pos = window_to_clip(win, 16, 16)
    pos[4, 3] = np.nan                                    # not finite: dropped
    draw(fb, pos, None, None, count_fragment, (), mode="lines", blend="additive",
         depth_test=False)
    assert not fb.color.any()
    pos[4] = window_to_clip(win[4:5], 16, 16)[0]
    draw(fb, pos, None, None, count_fragment, (), mode="lines", blend="additive",
         depth_test=False)
    assert fb.color[..., 0].sum() == 4                   # only the last segment


# ------------------------------------------------------------------ against llvmpipe

LINE_VS = COLOR_VS
LINE_FS = COLOR_FS


@njit
def varying_color(v, x, y, uniforms):
    return (v[0], v[1], v[2], v[3])


CLEAR = (0.0, 0.0, 0.0, 0.0)


def _near(pixels, others):
    """Whether each (col, row) has one of ``others`` within one unit (Chebyshev)."""
    return all(any(abs(c - oc) <= 1 and abs(r - orow) <= 1 for oc, orow in others)
               for c, r in pixels)


@pytest.mark.gl
@pytest.mark.parametrize("line_width", [1, 3])
def test_lines_match_llvmpipe(gl, line_width):
    # random segments with perspective (w from 0.5 to 2), colours and depths per
    # vertex, some crossing the viewport's edges (clipped); each drawn alone
    width, height = 48, 32
    rng = np.random.default_rng(70 + line_width)
    n = 40
    win = rng.uniform([-6, -6], [width + 6, height + 6], (2 * n, 2))
    win[: n] = rng.uniform([1, 1], [width - 1, height - 1], (n, 2))       # half inside
    w = rng.uniform(0.5, 2.0, 2 * n)
    pos = window_to_clip(win, width, height, z=rng.uniform(-0.9, 0.9, 2 * n), w=w)
    color = rng.uniform(0.0, 1.0, (2 * n, 4)).astype(np.float32)
    diff = same = 0
    for k in range(n):
        idx = np.array([k, n + k] if k % 2 else [n + k, k], np.int32)
        fb = Framebuffer(width, height)
        fb.clear(CLEAR)
        draw(fb, pos, color, idx, varying_color, (), mode="lines", line_width=line_width)
        ref, ref_depth, _ = gl.render_draws(
            LINE_VS, LINE_FS, (width, height),
            [({"in_pos": pos, "in_color": color}, idx, RenderState(), "lines", line_width)],
            clear=CLEAR)
        mine = fb.depth < 1
        theirs = ref_depth < 1
        both = mine & theirs
        a = {(c, r) for r, c in np.argwhere(mine & ~theirs)}
        b = {(c, r) for r, c in np.argwhere(theirs & ~mine)}
        assert abs(int(mine.sum()) - int(theirs.sum())) <= line_width, f"segment {k}"
        assert _near(a, {(c, r) for r, c in np.argwhere(theirs)}), f"segment {k}: {a}"
        assert _near(b, {(c, r) for r, c in np.argwhere(mine)}), f"segment {k}: {b}"
        diff += len(a) + len(b)
        same += int(both.sum())
        err = np.abs(fb.color[both] - ref[both]).max(initial=0)
        assert err < 2e-4, f"segment {k}: colour off by {err:.3g}"
        derr = np.abs(fb.depth[both] - ref_depth[both]).max(initial=0)
        assert derr < 1e-6, f"segment {k}: depth off by {derr:.3g}"
    assert same > 300 * line_width
    assert diff <= 0.03 * same


@pytest.mark.gl
@pytest.mark.parametrize("mode", ["line_strip", "line_loop"])
def test_strips_and_loops_match_llvmpipe(gl, mode):
    # a star of segments in one draw, over a depth-tested triangle that hides part of it
    width, height = 48, 32
    rng = np.random.default_rng(80)
    n = 9
    win = rng.uniform([2, 2], [width - 2, height - 2], (n, 2))
    pos = window_to_clip(win, width, height, z=rng.uniform(-0.5, 0.5, n))
    color = rng.uniform(0.0, 1.0, (n, 4)).astype(np.float32)
    tri = window_to_clip(np.array([[0.0, 0.0], [40.0, 0.0], [0.0, 30.0]]), width, height,
                         z=0.0)
    tri_color = np.full((3, 4), 0.5, np.float32)
    fb = Framebuffer(width, height)
    fb.clear(CLEAR)
    draw(fb, tri, tri_color, np.array([[0, 1, 2]], np.int32), varying_color, ())
    draw(fb, pos, color, None, varying_color, (), mode=mode)
    ref, ref_depth, _ = gl.render_draws(
        LINE_VS, LINE_FS, (width, height),
        [({"in_pos": tri, "in_color": tri_color}, np.array([0, 1, 2]), RenderState()),
         ({"in_pos": pos, "in_color": color}, np.arange(n), RenderState(), mode)],
        clear=CLEAR)
    differ = (np.abs(fb.color - ref) > 2e-4).any(axis=2)
    assert differ.sum() <= 6, f"{int(differ.sum())} pixels differ"
    lines = (fb.color != np.float32(0.5)).any(axis=2) & (fb.depth < 1)
    assert lines.sum() > 60
