"""Watertightness and the tiled rasterizer against the slow reference.

* triangle fans: every pixel is covered at most once, and every pixel whose
  centre is well inside the fan's polygon exactly once;
* closed meshes seen from outside: every pixel is covered by as many
  front-facing as back-facing triangles (a line of sight enters the surface
  as often as it leaves it), so any crack or double cover along a shared
  edge shows up as a difference;
* random scenes (with clipping, culling, depth functions, several meshes in
  one buffer): ``tri_id`` and ``depth`` bit-identical to ``reference.py``.
"""

import math

import numpy as np
from hypothesis import assume, given, note, settings
from hypothesis import strategies as st

from softgl import transform
from softgl.raster import VisibilityBuffer, rasterize
from softgl.raster.reference import coverage_count_ref, rasterize_ref

from .util import H, W, coverage_count, random_clip_triangles, window_to_clip

# Vertex positions on a 1/4-pixel grid put many pixel centres exactly on
# edges and vertices, where the fill rule decides.
GRID = 4


@st.composite
def fans(draw):
    """A closed fan: a centre and n rim points around it, counter-clockwise.

    Rim angles are jittered around equal steps so consecutive rim points are
    less than half a turn apart (the fan surrounds its centre); the fan
    may leave the viewport.
    """
    n = draw(st.integers(3, 12))
    cx = draw(st.integers(8 * GRID, 56 * GRID)) / GRID
    cy = draw(st.integers(8 * GRID, 40 * GRID)) / GRID
    jitter = draw(st.lists(st.floats(0.0, 0.4), min_size=n, max_size=n))
    radii = draw(st.lists(st.floats(2.0, 40.0), min_size=n, max_size=n))
    angles = [2 * math.pi * (k + j) / n for k, j in enumerate(jitter)]
    rim = [(round((cx + r * math.cos(a)) * GRID) / GRID, round((cy + r * math.sin(a)) * GRID) / GRID)
           for a, r in zip(angles, radii)]
    return (cx, cy), rim


@settings(max_examples=40)
@given(fans(), st.booleans())
def test_fan_covers_each_pixel_at_most_once(fan, clockwise):
    centre, rim = fan
    note(f"centre {centre}, rim {rim}")
    n = len(rim)
    win = np.array([centre] + rim, np.float64)
    idx = np.array([[0, 1 + k, 1 + (k + 1) % n] for k in range(n)], np.int32)
    a, b, c = win[idx[:, 0]], win[idx[:, 1]], win[idx[:, 2]]
    # snapping the rim to the grid must leave every fan triangle counter-clockwise
    assume(np.all((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1]) > 0))
    if clockwise:
        idx = idx[:, [0, 2, 1]]
    pos = window_to_clip(win)
    count = coverage_count(pos, idx)
    assert count.max() <= 1
    np.testing.assert_array_equal(count, coverage_count_ref(pos, idx, W, H))
    # Pixels with centres strictly inside every fan triangle's closed interior
    # (by more than a small margin) must be covered: no holes.
    ys, xs = np.mgrid[0:H, 0:W]
    px, py = xs + 0.5, (H - 1 - ys) + 0.5
    inside_any = np.zeros((H, W), bool)
    for a, b, c in win[idx]:
        area = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
        if abs(area) < 1e-9:
            continue
        s = np.sign(area)
        ok = np.ones((H, W), bool)
        for p0, p1 in ((a, b), (b, c), (c, a)):
            e = (p1[0] - p0[0]) * (py - p0[1]) - (p1[1] - p0[1]) * (px - p0[0])
            ok &= s * e > 1e-6 * np.hypot(*(p1 - p0))
        inside_any |= ok
    assert np.all(count[inside_any] == 1)


def _star_mesh(rng, n_lat, n_lon, bumpy=True):
    """A closed star-shaped mesh around the origin, outward faces counter-clockwise.

    With ``bumpy=False`` every vertex is on the unit sphere: a convex polytope.
    """
    verts = [(0.0, 1.0, 0.0)]
    for i in range(1, n_lat):
        th = math.pi * i / n_lat
        for j in range(n_lon):
            ph = 2 * math.pi * j / n_lon
            verts.append((math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph)))
    verts.append((0.0, -1.0, 0.0))
    v = np.array(verts) * (rng.uniform(0.6, 1.0, (len(verts), 1)) if bumpy else 1.0)
    faces = []

    def ring(i, j):
        return 1 + (i - 1) * n_lon + j % n_lon
    for j in range(n_lon):
        faces.append((0, ring(1, j), ring(1, j + 1)))
    for i in range(1, n_lat - 1):
        for j in range(n_lon):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
            faces += [(a, c, b), (b, c, d)]
    south = len(verts) - 1
    for j in range(n_lon):
        faces.append((south, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)))
    return v, np.array(faces, np.int32)


@settings(max_examples=25)
@given(st.integers(0, 2**32 - 1), st.integers(3, 7), st.integers(3, 9))
def test_closed_mesh_front_and_back_coverage_agree(seed, n_lat, n_lon):
    rng = np.random.default_rng(seed)
    v, f = _star_mesh(rng, n_lat, n_lon)
    # signed volume > 0: faces are outward and counter-clockwise seen from outside
    assert np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() > 0
    eye = rng.normal(size=3)
    eye = 2.5 * eye / np.linalg.norm(eye)
    up = (0.0, 1.0, 0.0) if abs(eye[1]) < 2.4 else (1.0, 0.0, 0.0)
    mvp = transform.perspective(60.0, W / H, 0.1, 10.0) @ transform.look_at(eye, (0, 0, 0), up)
    pos = transform.to_clip(mvp, v)
    total = coverage_count(pos, f)
    front = coverage_count(pos, f, cull_back=True)
    back = total - front
    note(f"eye {eye}, front-back values {np.unique(front - back)}")
    np.testing.assert_array_equal(front, back)
    # the silhouette is what the visibility buffer covers, and it is not empty
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, f)
    np.testing.assert_array_equal(front >= 1, vis.tri_id >= 0)
    assert front.sum() > 0
    # a convex mesh is one front layer deep: exactly once inside the silhouette
    v, f = _star_mesh(rng, n_lat, n_lon, bumpy=False)
    pos = transform.to_clip(mvp, v)
    front = coverage_count(pos, f, cull_back=True)
    assert front.max() == 1
    np.testing.assert_array_equal(2 * front, coverage_count(pos, f))


def _compare(pos, idx, **kw):
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, idx, **kw)
    tid, depth = rasterize_ref(pos, idx, W, H, **kw)
    np.testing.assert_array_equal(vis.tri_id, tid)
    np.testing.assert_array_equal(vis.depth, depth)
    return vis


@settings(max_examples=30)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["less", "lequal", "always"]), st.booleans(),
       st.booleans())
def test_tiled_equals_reference_on_random_scenes(seed, depth_func, cull_back, depth_write):
    rng = np.random.default_rng(seed)
    kind = seed % 3
    if kind == 0:     # screen-space triangles, some crossing the viewport edges
        pos, idx = random_clip_triangles(rng, 25, spread=1.4)
    elif kind == 1:   # perspective: random w (some behind the eye), near/far crossings
        pos, idx = random_clip_triangles(rng, 25, spread=1.5, w_range=(-1.0, 3.0), z_range=(-1.6, 1.6))
    else:             # shared vertices: an indexed mesh with random connectivity
        pos = random_clip_triangles(rng, 12, spread=1.2, w_range=(0.5, 2.0))[0]
        idx = rng.integers(0, pos.shape[0], (30, 3)).astype(np.int32)
    _compare(pos, idx, depth_func=depth_func, cull_back=cull_back, depth_write=depth_write)


def test_two_meshes_share_one_buffer_with_id_bases():
    rng = np.random.default_rng(7)
    pos_a, idx_a = random_clip_triangles(rng, 20)
    pos_b, idx_b = random_clip_triangles(rng, 20)
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos_a, idx_a, id_base=0)
    rasterize(vis, pos_b, idx_b, id_base=1000)
    tid, depth = rasterize_ref(pos_a, idx_a, W, H, id_base=0)
    tid, depth = rasterize_ref(pos_b, idx_b, W, H, id_base=1000, tri_id=tid, depth=depth)
    np.testing.assert_array_equal(vis.tri_id, tid)
    np.testing.assert_array_equal(vis.depth, depth)
    assert ((vis.tri_id >= 0) & (vis.tri_id < 20)).any() and (vis.tri_id >= 1000).any()


def test_large_scene_spanning_many_tiles_equals_reference():
    # 200 x 150 is 4 x 3 tiles of 64 (the last ones partial).
    rng = np.random.default_rng(11)
    w, h = 200, 150
    pos, idx = random_clip_triangles(rng, 40, spread=1.3, w_range=(0.3, 2.0))
    vis = VisibilityBuffer(w, h)
    rasterize(vis, pos, idx)
    tid, depth = rasterize_ref(pos, idx, w, h)
    np.testing.assert_array_equal(vis.tri_id, tid)
    np.testing.assert_array_equal(vis.depth, depth)


def test_early_depth_rejection_keeps_images_exact():
    # Full-screen layers in random depth order over random small triangles:
    # most layers cover whole tiles and let the tile kernel skip later,
    # farther pieces; the result must not change.
    rng = np.random.default_rng(13)
    w, h = 200, 150
    quads = []
    for z in rng.permutation(np.linspace(-0.8, 0.8, 9)):
        tilt = rng.uniform(-0.1, 0.1, 2)
        for tri in (((-1, -1), (1, -1), (1, 1)), ((-1, -1), (1, 1), (-1, 1))):
            quads += [(x * 1.1, y * 1.1, z + tilt[0] * x + tilt[1] * y, 1.0) for x, y in tri]
    small, small_idx = random_clip_triangles(rng, 40, spread=1.0)
    pos = np.concatenate([np.array(quads, np.float32), small])
    idx = np.concatenate([np.arange(len(quads), dtype=np.int32).reshape(-1, 3),
                          small_idx + len(quads)]).astype(np.int32)
    for depth_func in ("less", "lequal"):
        vis = VisibilityBuffer(w, h)
        rasterize(vis, pos, idx, depth_func=depth_func)
        tid, depth = rasterize_ref(pos, idx, w, h, depth_func=depth_func)
        np.testing.assert_array_equal(vis.tri_id, tid)
        np.testing.assert_array_equal(vis.depth, depth)


def test_tile_depth_scan_on_bit_patterns_equals_the_float_maximum():
    # The early-z bound of a tile is an integer maximum over the depth's
    # float32 bits: equal to max(0, the float maximum) for every non-NaN
    # value, -0.0, negatives, subnormals and infinity included.
    from softgl.raster.tile import tile_max_depth_bits

    rng = np.random.default_rng(5)
    special = np.array([0.0, -0.0, 1.0, 0.5, -1.0, -np.inf, np.inf, 1e-45, -1e-45, 3e38,
                        np.nextafter(np.float32(1.0), np.float32(0.0))], np.float32)
    w, h = 37, 23
    for trial in range(300):
        depth = rng.choice(special, (h, w)) if trial % 2 else rng.uniform(-2, 2, (h, w))
        depth = depth.astype(np.float32)
        if trial % 3 == 0:
            depth = np.abs(depth)
        flat = depth.reshape(-1)
        c_lo, c_hi = sorted(rng.integers(0, w, 2))
        py_lo, py_hi = sorted(rng.integers(0, h, 2))
        bits = tile_max_depth_bits(flat.view(np.int32), c_lo, c_hi, py_lo, py_hi, w, h)
        got = np.array([bits], np.int32).view(np.float32)[0]
        rows = slice(h - 1 - py_hi, h - py_lo)          # GL rows py are array rows h - 1 - py
        want = max(np.float32(0.0), depth[rows, c_lo:c_hi + 1].max())
        assert got == want and not np.signbit(got), (trial, got, want)
