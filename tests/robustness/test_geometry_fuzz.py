"""Fuzzed bad geometry through both paths: the visibility buffer and the forward path.

Every example is rasterized into a buffer with guard rows around it
(:mod:`tests.robustness.common`) and must: not crash or hang, write nothing
outside the buffer, leave ``tri_id`` at -1 or a valid id and ``depth`` in
[0, 1], draw nothing of a triangle with a NaN or infinite coordinate, and
equal the slow reference rasterizer (:mod:`softgl.raster.reference`) to the
bit.  The forward path (:func:`softgl.raster.draw` with the one trivial
fragment function) must shade exactly the pixels the visibility buffer
drew, at the same depth, and cover each pixel as often as the reference
counts.

Categories (one hypothesis test each; the example counts are the active
profile's ``max_examples``, see docs/robustness.md): non-finite positions,
non-finite varyings, zero-area / collinear / duplicate-vertex triangles,
triangles crossing the near plane or behind the eye, huge coordinates,
sub-pixel triangles; every category also draws its framebuffer size, 1x1
included.  Empty meshes and the 8K framebuffer are plain tests.
"""

import numpy as np
import pytest
from hypothesis import given, note
from hypothesis import strategies as st

from softgl import transform
from softgl.raster import draw, interpolate, rasterize, triangle_setup

from .common import (
    assert_guards_intact, check_visibility, draw_checked, finite_triangles, first_varying,
    guarded_fb, guarded_vis, rasterize_checked, soup,
)

F32 = np.float32
FLT_MAX = float(np.finfo(np.float32).max)

#: Framebuffer sizes every category draws from: 1x1, single rows and
#: columns, partial tiles, the widest and tallest accepted.
SIZES = st.sampled_from([(1, 1), (1, 5), (7, 1), (3, 2), (64, 48), (65, 33), (130, 7),
                         (16384, 1), (1, 16384)])
SMALL_SIZES = st.sampled_from([(1, 1), (1, 5), (7, 1), (3, 2), (64, 48), (65, 33), (130, 7)])
NON_FINITE = st.sampled_from([np.nan, np.inf, -np.inf])
HUGE = st.sampled_from([1e30, -1e30, 1e20, -1e20, 1e10, -1e10, FLT_MAX, -FLT_MAX, 1e-30, -1e-30,
                        1e-45, -1e-45, 0.0, -0.0])
OPTIONS = st.fixed_dictionaries({"cull_back": st.booleans(),
                                 "depth_func": st.sampled_from(["less", "lequal", "always"]),
                                 "depth_write": st.booleans()})


def _f32(lo, hi):
    return st.floats(float(F32(lo)), float(F32(hi)), width=32, allow_nan=False,
                     allow_infinity=False)


@st.composite
def clip_vertices(draw, n, spread=1.5, w=(0.2, 3.0)):
    """(n, 4) float32 clip positions: x, y within ``spread * w``, z within 1.2 w."""
    ws = np.array(draw(st.lists(_f32(*w), min_size=n, max_size=n)), np.float64)
    unit = np.array(draw(st.lists(st.tuples(_f32(-spread, spread), _f32(-spread, spread),
                                            _f32(-1.2, 1.2)), min_size=n, max_size=n)), np.float64)
    unit = unit.reshape(n, 3)
    return np.concatenate([unit * np.abs(ws)[:, None], ws[:, None]], 1).astype(F32)


@st.composite
def meshes(draw, max_tris=12, **kw):
    """A soup or an indexed mesh with shared vertices: (pos, idx)."""
    t = draw(st.integers(1, max_tris))
    if draw(st.booleans()):
        return draw(clip_vertices(3 * t, **kw)), soup(t)
    n = draw(st.integers(3, 10))
    pos = draw(clip_vertices(n, **kw))
    idx = np.array(draw(st.lists(st.tuples(*[st.integers(0, n - 1)] * 3), min_size=t, max_size=t)),
                   np.int32).reshape(t, 3)
    return pos, idx


def _both_paths(pos, idx, size, options=None, varyings=None, id_base=0):
    """Rasterize with ``options`` (checked against the reference), then the forward path."""
    options = dict(options or {})
    vis, stats = rasterize_checked(pos, idx, *size, id_base=id_base, **options)
    cull = options.pop("cull_back", False)
    same = id_base == 0 and options.get("depth_func", "less") == "less" \
        and options.get("depth_write", True)
    draw_checked(pos, idx, *size, varyings, vis=vis if same else None, cull_back=cull)
    return vis, stats


@given(meshes(), st.lists(st.tuples(st.integers(0, 2**31 - 1), st.integers(0, 3), NON_FINITE),
                          min_size=1, max_size=6),
       SIZES, OPTIONS, st.integers(0, 1000))
def test_non_finite_positions_drop_their_triangles(mesh, poison, size, options, id_base):
    pos, idx = mesh
    pos = pos.copy()
    for vertex, comp, value in poison:
        pos[vertex % pos.shape[0], comp] = value
    keep = finite_triangles(pos, idx)
    note(f"{(~keep).sum()} of {idx.shape[0]} triangles poisoned")
    vis, _ = _both_paths(pos, idx, size, options, id_base=id_base)
    # the same image as the finite triangles alone
    clean, _ = rasterize_checked(pos, idx[keep], *size, id_base=0, reference=False, **options)
    kept = np.append(np.flatnonzero(keep), -1)     # (-1: padding when nothing is kept)
    expect = np.where(clean.tri_id >= 0, kept[np.maximum(clean.tri_id, 0)] + id_base, -1)
    np.testing.assert_array_equal(vis.tri_id, expect)
    np.testing.assert_array_equal(vis.depth, clean.depth)


@given(meshes(), st.integers(1, 4),
       st.lists(st.tuples(st.integers(0, 2**31 - 1), st.integers(0, 3),
                          st.one_of(NON_FINITE, HUGE)), min_size=1, max_size=12),
       SMALL_SIZES)
def test_non_finite_varyings_change_no_coverage(mesh, nv, poison, size):
    pos, idx = mesh
    rng = np.random.default_rng(len(poison))
    vary = rng.uniform(-1, 1, (pos.shape[0], nv)).astype(F32)
    for vertex, comp, value in poison:
        vary[vertex % vary.shape[0], comp % nv] = value
    vis, _ = _both_paths(pos, idx, size, varyings=vary)
    # interpolation may give NaN where a varying is NaN, but only there
    out = interpolate(vis, triangle_setup(pos, idx, *size), idx, vary, fill=0.0)
    assert out.shape == size[::-1] + (nv,)
    assert np.isfinite(out[vis.tri_id < 0]).all()


@st.composite
def degenerate_meshes(draw):
    """Zero-area, duplicate-vertex and collinear triangles among ordinary ones.

    Returns (pos, idx, empty): ``empty`` marks triangles that must draw
    nothing (a repeated index, or two vertices with identical coordinates).
    """
    pos = draw(clip_vertices(8))
    rows, empty = [], []
    extra = []
    for _ in range(draw(st.integers(1, 10))):
        kind = draw(st.sampled_from(["ordinary", "repeated_index", "all_same", "same_coords",
                                     "collinear", "collinear_window"]))
        i, j, k = (draw(st.integers(0, 7)) for _ in range(3))
        if kind == "ordinary":
            rows.append((i, j, k))
            empty.append(False)
        elif kind == "repeated_index":
            rows.append(draw(st.permutations([i, i, j])))
            empty.append(True)
        elif kind == "all_same":
            rows.append((i, i, i))
            empty.append(True)
        elif kind == "same_coords":           # a second vertex with the same coordinates
            extra.append(pos[i])
            rows.append(draw(st.permutations([i, 8 + len(extra) - 1, j])))
            empty.append(True)
        else:
            a, b = pos[i].astype(np.float64), pos[j].astype(np.float64)
            t = draw(st.sampled_from([-1.0, 0.5, 2.0, 0.25, 3.0]))
            if kind == "collinear":            # on the clip-space line: a line in the window too
                c = a + t * (b - a)
            else:                              # on the same window-space line, another w
                c = (a + t * (b - a)) * draw(_f32(0.3, 2.0))
            extra.append(c.astype(F32))
            rows.append(draw(st.permutations([i, j, 8 + len(extra) - 1])))
            empty.append(False)
    if extra:
        pos = np.concatenate([pos, np.array(extra, F32).reshape(-1, 4)])
    return pos, np.array(rows, np.int32).reshape(-1, 3), np.array(empty, bool)


@given(degenerate_meshes(), SIZES, OPTIONS)
def test_degenerate_triangles(mesh, size, options):
    pos, idx, empty = mesh
    vis, _ = _both_paths(pos, idx, size, options)
    assert not np.isin(vis.tri_id, np.flatnonzero(empty)).any()
    # a mesh of only degenerate triangles draws nothing at all
    only = idx[empty]
    vis2, stats = rasterize_checked(pos, only, *size, reference=False)
    assert stats.pieces == 0 and (vis2.tri_id < 0).all()


MVP = transform.perspective(60.0, 4 / 3, 0.5, 20.0)


@given(st.lists(st.tuples(_f32(-4, 4), _f32(-3, 3), _f32(-8, 3)), min_size=3, max_size=36),
       st.lists(st.sampled_from(["front", "crossing", "behind", "on_eye_plane"]), min_size=1,
                max_size=12),
       SIZES, OPTIONS)
def test_near_plane_crossing_and_behind_the_eye(points, kinds, size, options):
    """Eye-space triangles through a perspective camera: in front, crossing z = -near, behind."""
    eye = np.array(points, np.float64).reshape(-1, 3)
    tris = []
    for k, kind in enumerate(kinds):
        v = eye[[(3 * k + m) % eye.shape[0] for m in range(3)]].copy()
        if kind == "front":
            v[:, 2] = -np.abs(v[:, 2]) - 0.6
        elif kind == "crossing":
            v[0, 2] = abs(v[0, 2]) + 0.1            # one behind the eye
            v[1, 2] = -abs(v[1, 2]) - 0.6           # one in front
        elif kind == "behind":
            v[:, 2] = np.abs(v[:, 2]) + 1e-3
        else:                                     # a vertex exactly at w = 0
            v[0, 2] = 0.0
        tris.append(v)
    pos = transform.to_clip(MVP, np.concatenate(tris))
    idx = soup(len(kinds))
    vis, _ = _both_paths(pos, idx, size, options)
    behind = np.flatnonzero(np.array(kinds) == "behind")
    assert (pos[idx[behind]][..., 3] < 0).all()
    assert not np.isin(vis.tri_id, behind).any(), "a triangle behind the eye was drawn"


@given(st.lists(st.tuples(*[st.one_of(HUGE, _f32(-2, 2))] * 4), min_size=3, max_size=15),
       st.lists(st.tuples(*[st.integers(0, 14)] * 3), min_size=1, max_size=10), SIZES, OPTIONS)
def test_huge_coordinates_do_not_overflow(verts, tris, size, options):
    """Coordinates up to FLT_MAX (far beyond 2**31 / 256 in fixed point) with ordinary ones."""
    pos = np.array(verts, np.float64).astype(F32)
    idx = np.array(tris, np.int32) % pos.shape[0]
    _both_paths(pos, idx, size, options)


@st.composite
def sub_pixel_triangles(draw, size):
    """Triangles smaller than a pixel: (pos, idx, between) with ``between`` marking those
    strictly between pixel centres (they must cover nothing)."""
    w, h = size
    verts, between = [], []
    for _ in range(draw(st.integers(1, 10))):
        cx = draw(st.integers(-1, w))
        cy = draw(st.integers(-1, h))
        inside = draw(st.booleans())
        if inside:   # in the open square between four pixel centres, a sub-pixel step away
            lo, hi = 0.5 + 2 / 256, 1.5 - 2 / 256
        else:        # anywhere in a one-pixel box, centres on the boundary included
            lo, hi = 0.0, 1.0
        pts = [(cx + draw(st.floats(lo, hi)), cy + draw(st.floats(lo, hi))) for _ in range(3)]
        wv = draw(_f32(0.25, 4.0))
        for x, y in pts:
            verts.append(((x / w * 2 - 1) * wv, (y / h * 2 - 1) * wv, draw(_f32(-0.9, 0.9)) * wv, wv))
        between.append(inside)
    return np.array(verts, np.float64).astype(F32), soup(len(between)), np.array(between)


@given(st.data(), SMALL_SIZES)
def test_sub_pixel_triangles(data, size):
    pos, idx, between = data.draw(sub_pixel_triangles(size))
    vis, _ = _both_paths(pos, idx, size)
    assert not np.isin(vis.tri_id, np.flatnonzero(between)).any()
    # each sub-pixel triangle covers at most the one centre inside its box
    for t in np.flatnonzero(~between):
        assert (vis.tri_id == t).sum() <= 1


@pytest.mark.parametrize("case", ["no_vertices", "no_triangles", "all_non_finite", "all_behind",
                                  "all_culled", "all_outside"])
@pytest.mark.parametrize("size", [(1, 1), (64, 48)])
def test_empty_meshes_draw_nothing(case, size):
    w, h = size
    tri = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [0, 1, 0, 1]], F32)   # counter-clockwise
    pos, idx = {
        "no_vertices": (np.zeros((0, 4), F32), np.zeros((0, 3), np.int32)),
        "no_triangles": (tri, np.zeros((0, 3), np.int32)),
        "all_non_finite": (np.where(np.eye(3, 4, dtype=bool), np.nan, tri).astype(F32), soup(1)),
        "all_behind": (tri * np.array([1, 1, 1, -1], F32), soup(1)),
        "all_culled": (tri[[0, 2, 1]], soup(1)),
        "all_outside": (tri + np.array([3, 0, 0, 0], F32), soup(1)),
    }[case]
    vis, stats = rasterize_checked(pos, idx, w, h, cull_back=True)
    assert stats.pieces == 0 and (vis.tri_id == -1).all() and (vis.depth == 1.0).all()
    fb = draw_checked(pos, idx, w, h, vis=vis, cull_back=True)
    assert (fb.color == 0.0).all()


def test_8k_framebuffer():
    """7680 x 4320 (33M pixels): a screen-filling quad, big and small triangles, bad ones.

    One visibility buffer and one colour target of that size; the small
    triangles are also checked against the reference at full size.
    """
    w, h = 7680, 4320
    rng = np.random.default_rng(8)
    # ids 0, 1: the quad, farthest of all; 2..41: small; 42: ordinary; 43: a wedge given in
    # homogeneous coordinates of magnitude 1e30 (NDC (-3, -3), (3, -3), (0, -0.2)); 44: NaN
    quad = np.array([[-1, -1, 0.9, 1], [1, -1, 0.9, 1], [1, 1, 0.9, 1], [-1, 1, 0.9, 1]], F32)
    quad_idx = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    small = []
    for _ in range(40):                      # a few pixels each, anywhere on screen
        c = rng.uniform(-1, 1, 2)
        for _ in range(3):
            p = c + rng.uniform(-4, 4, 2) / np.array([w, h])
            small.append((p[0], p[1], rng.uniform(-0.5, 0.5), 1.0))
    small = np.array(small, F32)
    big = np.array([[-0.9, -0.9, 0.0, 1.0], [0.2, -0.8, 0.1, 1.0], [-0.5, 0.3, -0.1, 1.0],
                    [-3e30, -3e30, 2e29, 1e30], [3e30, -3e30, 2e29, 1e30], [0, -2e29, 2e29, 1e30],
                    [0.0, 0.0, 0.0, np.nan], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0]], F32)
    vis, stats = rasterize_checked(small, soup(40), w, h)
    assert stats.pieces > 0 and (vis.tri_id >= 0).sum() > 0
    del vis
    pos = np.concatenate([quad, small, big])
    idx = np.concatenate([quad_idx, soup(40) + 4, soup(3) + 4 + 120]).astype(np.int32)
    vis, guards = guarded_vis(w, h)
    rasterize(vis, pos, idx)
    check_visibility(vis, pos, idx, guards=guards, reference=False)
    assert (vis.tri_id >= 0).all(), "the quad leaves no pixel empty"
    assert not (vis.tri_id == 44).any()
    # the wedge covers 17.1% of the screen, less what nearer triangles hide
    assert 0.1 < (vis.tri_id == 43).mean() < 0.172
    # the forward path, colour only, without the quad: covers what drew in front of it
    fb, guards = guarded_fb(w, h, depth=False)
    draw(fb, pos[4:], None, idx[2:] - 4, first_varying, ())
    assert_guards_intact(guards)
    np.testing.assert_array_equal(fb.color[..., 3] == 1.0, vis.tri_id >= 2)


# Known limit, kept visible: float32 clipping of coordinates near FLT_MAX (the
# plane distances overflow to infinity, so t = 0 and the "clipped" vertex is
# the outside one) or of 1e30 next to 1e10 (catastrophic cancellation) can
# leave a clipper-made vertex far outside the viewport.  Its fixed-point
# position then overflows int64 in the kernels (and raises OverflowError in
# the reference), so coverage there is undefined though memory-safe (the
# bounding box is clamped to the viewport, as the fuzz tests above check).
# A fix clamps the window position of clipper-made vertices to the viewport
# in setup._clipped_vertex and reference._fixed alike; this then passes.
OVERFLOWING_CLIPS = [
    ([(1e30, 1e30, 1e30, 1e30), (-1e30, 1e10, 1e10, 0.0), (FLT_MAX, 1e30, 1e30, FLT_MAX)], (1, 1)),
    ([(1e30, 1e30, 1e30, FLT_MAX), (1e10, FLT_MAX, -1e20, -1e20), (1e30, 1e30, 1e30, 1e30)], (3, 2)),
]


@pytest.mark.parametrize("verts, size", OVERFLOWING_CLIPS)
def test_clipped_vertices_stay_in_the_fixed_point_range(verts, size):
    from .common import reference_applies

    pos = np.array(verts, F32)
    vis, _ = rasterize_checked(pos, soup(1), *size, reference=False)
    assert reference_applies(pos, soup(1), *size)
