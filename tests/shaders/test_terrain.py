"""Terrain (paper section 3): the port against its GLSL original on llvmpipe."""

import numpy as np
import pytest

from softgl.camera import Camera
from softgl.raster import MeshFragments, VisibilityBuffer, rasterize
from softgl.scenes import ColdPlace
from softgl.scenes.maps import default_height_map, default_normal_map
from softgl.scenes.pipeline import Renderer
from softgl.reference.scene import GLColdPlace
from softgl.shaders import terrain
from softgl.texture import Texture2D
from tests.conftest import image_report

MAE_MAX = 1.0 / 255.0
PSNR_MIN = 40.0


def test_grid_winds_counter_clockwise_seen_from_above():
    uv, idx = terrain.grid_uv(4)
    x, z = uv[:, 0], -uv[:, 1]  # world x and z (v runs towards -z)
    a, b, c = idx[:, 0], idx[:, 1], idx[:, 2]
    # Seen from above (+y) with x to the right and -z up the page.
    cross = (x[b] - x[a]) * (-z[c] + z[a]) - (-z[b] + z[a]) * (x[c] - x[a])
    assert (cross > 0).all()
    assert idx.shape == (2 * 3 * 3, 3) and idx.max() == 15


def test_vertex_height_is_the_neighbourhood_mean():
    rng = np.random.default_rng(1)
    h = rng.random((9, 9)).astype(np.float32)
    uv, _ = terrain.grid_uv(9)
    params = terrain.TerrainParams(size=8.0, height_scale=1.0, height_offset=0.0, radius=1)
    _, world, normal = terrain.terrain_vertex(uv, h, np.eye(4), params)
    # Vertex (i, j) sits on texel (column i, row 8 - j): v = 0 is the bottom row.
    i, j = 4, 2
    k = j * 9 + i
    row = 8 - j
    expect = h[row - 1:row + 2, i - 1:i + 2].mean()
    assert world[k, 1] == pytest.approx(expect, abs=1e-6)
    # A flat map gives vertical normals.
    _, _, n_flat = terrain.terrain_vertex(uv, np.full((9, 9), 0.5, np.float32), np.eye(4), params)
    np.testing.assert_allclose(n_flat, [[0, 1, 0]] * 81, atol=1e-7)


def test_vertex_normal_tilts_away_from_the_uphill_side():
    x = np.linspace(0, 1, 16, dtype=np.float32)
    h = np.tile(x, (16, 1))  # rises towards +x
    uv, _ = terrain.grid_uv(16)
    _, _, n = terrain.terrain_vertex(uv, h, np.eye(4), terrain.TerrainParams(radius=1))
    inner = n.reshape(16, 16, 3)[2:-2, 2:-2]
    assert (inner[..., 0] < 0).all() and np.allclose(inner[..., 2], 0, atol=1e-6)


def test_fully_lit_flat_terrain_matches_the_analytic_colour():
    # A flat map, no bump and no fog, the light far overhead: colour =
    # albedo * (ambient + light * dot(n, l)) with dot(n, l) = 1.
    sh = terrain.TerrainShading(bump=0.0, fog_density=0.0, light_position=(0.0, 1e5, 0.0))
    cam = Camera(eye=(0.0, 6.0, 0.1), target=(0.0, 0.0, 0.0))
    w, h = 32, 24
    params = terrain.TerrainParams(size=40.0, height_scale=1.0, height_offset=0.0)
    uv, idx = terrain.grid_uv(8)
    hmap = np.full((8, 8), 0.25, np.float32)
    pos, world, normal = terrain.terrain_vertex(uv, hmap, cam.view_projection(w / h), params)
    vis = VisibilityBuffer(w, h)
    rasterize(vis, pos, idx)
    assert (vis.tri_id >= 0).all()
    out = np.zeros((h, w, 4), np.float32)
    nm = Texture2D(default_normal_map(16), filter="linear", wrap="repeat")
    terrain.shade_terrain(out, MeshFragments.of(vis, pos, idx), world, normal, uv, nm, sh,
                          cam.eye)
    expect = np.array(sh.albedo) * (np.array(sh.ambient) + np.array(sh.light_color))
    np.testing.assert_allclose(out[..., :3], np.broadcast_to(expect, (h, w, 3)), atol=2e-6)
    # A light at a position: dot(n, normalize(light - p)) = (ly - y) / |light - p|
    # on the flat ground, brightest right under the light.
    sh = sh._replace(light_position=(3.0, 2.25, -2.0))
    terrain.shade_terrain(out, MeshFragments.of(vis, pos, idx), world, normal, uv, nm, sh,
                          cam.eye)
    inv = np.linalg.inv(cam.view_projection(w / h))
    for r, c in [(0, 0), (5, 20), (12, 16), (23, 31)]:
        ndc = np.array([(c + 0.5) / w * 2 - 1, (h - r - 0.5) / h * 2 - 1])
        near, far = (inv @ np.array([*ndc, z, 1.0]) for z in (-1.0, 1.0))
        near, far = near[:3] / near[3], far[:3] / far[3]
        p = near + (far - near) * (0.25 - near[1]) / (far[1] - near[1])   # on y = 0.25
        d = np.array(sh.light_position) - p
        lit = max(0.0, d[1] / np.linalg.norm(d))
        expect = np.array(sh.albedo) * (np.array(sh.ambient) + np.array(sh.light_color) * lit)
        np.testing.assert_allclose(out[r, c, :3], expect, atol=2e-4)


@pytest.mark.gl
@pytest.mark.parametrize("t", [0.0, 4.0])
def test_terrain_matches_its_glsl_original(gl, t):
    scene = ColdPlace(width=160, height=90, terrain_resolution=128, passes=("terrain",))
    ours = Renderer(scene).render(t)
    ref = GLColdPlace(gl, scene)
    theirs = ref.render(t)
    ref.release()
    covered = (theirs[..., :3] != 0).any(-1).mean()
    assert covered > 0.3, "the test camera should see a good part of the terrain"
    mae, _, psnr = image_report(f"terrain t={t}", ours[..., :3], theirs[..., :3])
    assert mae <= MAE_MAX and psnr >= PSNR_MIN


@pytest.mark.parametrize("masked", [False, True])
def test_fast_terrain_kernel_matches_the_one_fragment_at_a_time_kernel(masked):
    # Rows longer than one chunk of the span kernel, a normal map of an odd
    # size that repeats many times (the wrap in the SIMD footprint), and a
    # random mask as the reflection pass uses.
    w, h = 600, 150
    cam = Camera(eye=(0.0, 9.0, 3.0), target=(0.0, 0.0, 0.0), fov_y=70.0)
    params = terrain.TerrainParams()
    sh = terrain.TerrainShading(normal_tiling=13.0)
    uv, idx = terrain.grid_uv(64)
    pos, world, normal = terrain.terrain_vertex(uv, default_height_map(64),
                                                cam.view_projection(w / h), params)
    vis = VisibilityBuffer(w, h)
    rasterize(vis, pos, idx)
    frags = MeshFragments.of(vis, pos, idx)
    nm = Texture2D(default_normal_map(37), filter="linear", wrap="repeat")
    mask = np.random.default_rng(5).random((h, w)) < 0.9 if masked else None
    outs = []
    for method in ("fast", "reference"):
        out = np.full((h, w, 4), -1.0, np.float32)
        terrain.shade_terrain(out, frags, world, normal, uv, nm, sh, cam.eye, mask, method=method)
        outs.append(out)
    fast, ref = outs
    drawn = (ref[..., 3] == 1.0)
    assert drawn.sum(1).max() > 256
    assert np.array_equal(drawn, fast[..., 3] == 1.0)
    np.testing.assert_array_equal(fast, ref)   # same operations, same order: same bits


def test_terrain_method_is_checked():
    with pytest.raises(ValueError, match="method"):
        terrain.shade_terrain(np.zeros((1, 1, 4), np.float32),
                              MeshFragments(np.full((1, 1), -1, np.int32), 0, np.zeros((0, 9)),
                                            np.zeros((0, 3), np.int32)),
                              np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32),
                              np.zeros((0, 2), np.float32),
                              Texture2D(np.zeros((2, 2, 3), np.float32)), terrain.TerrainShading(),
                              (0.0, 1.0, 0.0), method="fastest")
