"""Perspective-correct barycentrics: algebra, an analytic quad, llvmpipe."""

import numpy as np
import pytest

from softgl import transform
from softgl.raster import (
    VisibilityBuffer, barycentric_derivatives, barycentrics, interpolate, pixel_center, rasterize,
    triangle_setup, window_depth,
)

from .util import H, W

UV_VS = """#version 330
in vec4 in_pos;
in vec2 in_uv;
out vec2 v_uv;
void main() { gl_Position = in_pos; v_uv = in_uv; }
"""
UV_FS = """#version 330
in vec2 v_uv;
out vec4 frag;
void main() { frag = vec4(v_uv, gl_FragCoord.z, 1.0); }
"""


def _tilted_quad(angle_deg=68.0, eye=(0.3, 0.4, 2.2)):
    """A unit quad in the plane y = 0 rotated towards the camera, and its MVP."""
    p = np.array([[-1.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 0.0, -1.0]])
    a = np.radians(90.0 - angle_deg)
    rot = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    p = p @ rot.T
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], np.float32)
    mvp = transform.perspective(50.0, W / H, 0.1, 20.0) @ transform.look_at(eye, (0.0, 0.0, 0.0))
    idx = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    return p, uv, mvp, idx


def _analytic_uv(p, mvp, width, height):
    """uv of the plane point seen through each pixel centre (ray-plane intersection, float64)."""
    inv = np.linalg.inv(mvp)
    ys, xs = np.mgrid[0:height, 0:width]
    ndc_x = (xs + 0.5) / width * 2 - 1
    ndc_y = (height - ys - 0.5) / height * 2 - 1
    near = np.stack([ndc_x, ndc_y, -np.ones_like(ndc_x), np.ones_like(ndc_x)], -1) @ inv.T
    far = np.stack([ndc_x, ndc_y, np.ones_like(ndc_x), np.ones_like(ndc_x)], -1) @ inv.T
    o = near[..., :3] / near[..., 3:]
    d = far[..., :3] / far[..., 3:] - o
    eu, ev = p[1] - p[0], p[3] - p[0]
    n = np.cross(eu, ev)
    t = ((p[0] - o) @ n) / (d @ n)
    q = o + t[..., None] * d - p[0]
    # solve q = u eu + v ev in the plane (least squares on 3 equations)
    m = np.stack([eu, ev], 1)
    uv = np.linalg.lstsq(m, q.reshape(-1, 3).T, rcond=None)[0].T.reshape(height, width, 2)
    return uv


def test_barycentrics_at_vertices_and_sum():
    rng = np.random.default_rng(1)
    pos = np.concatenate([rng.uniform(-1, 1, (3, 3)), rng.uniform(0.5, 3, (3, 1))], 1).astype(np.float32)
    pos[:, :2] *= pos[:, 3:]
    setup = triangle_setup(pos, np.array([[0, 1, 2]], np.int32), W, H)
    assert setup.shape == (1, 9) and setup.dtype == np.float64
    for i in range(3):
        x, y, w = np.float64(pos[i, 0]) / pos[i, 3], np.float64(pos[i, 1]) / pos[i, 3], 1.0
        xw, yw = (x + w) * W / 2, (y + w) * H / 2
        b = barycentrics(setup, 0, xw, yw)
        np.testing.assert_allclose(b, np.eye(3)[i], atol=1e-9)
    b = barycentrics(setup, 0, 13.5, 7.5)
    assert abs(sum(b) - 1.0) < 1e-12


def test_barycentric_derivatives_match_finite_differences():
    rng = np.random.default_rng(2)
    pos = np.concatenate([rng.uniform(-1, 1, (3, 3)), rng.uniform(0.5, 3, (3, 1))], 1).astype(np.float32)
    setup = triangle_setup(pos, np.array([[0, 1, 2]], np.int32), W, H)
    h = 1e-4
    for x, y in ((10.5, 20.5), (40.5, 3.5)):
        d = barycentric_derivatives(setup, 0, x, y)
        fx = (np.array(barycentrics(setup, 0, x + h, y)) - barycentrics(setup, 0, x - h, y)) / (2 * h)
        fy = (np.array(barycentrics(setup, 0, x, y + h)) - barycentrics(setup, 0, x, y - h)) / (2 * h)
        np.testing.assert_allclose(d[:3], fx, rtol=1e-5, atol=1e-9)
        np.testing.assert_allclose(d[3:], fy, rtol=1e-5, atol=1e-9)


def test_pixel_center_is_gl_frag_coord():
    assert pixel_center(0, 0, 48) == (0.5, 47.5)
    assert pixel_center(47, 63, 48) == (63.5, 0.5)


def test_perspective_correct_quad_matches_analytic_uv():
    p, uv, mvp, idx = _tilted_quad()
    pos = transform.to_clip(mvp, p)
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, idx)
    setup = triangle_setup(pos, idx, W, H)
    ours = interpolate(vis, setup, idx, uv)
    exact = _analytic_uv(p, mvp, W, H)
    drawn = vis.tri_id >= 0
    assert drawn.sum() > 500
    err = np.abs(ours - exact)[drawn]
    print(f"perspective-correct uv vs analytic: max abs err {err.max():.2e}")
    assert err.max() < 2e-5
    # screen-linear (affine) interpolation would be far off on this quad
    lin = np.abs(ours[..., 0] - ours[..., 0].mean())
    assert lin.max() > 0.1


def test_window_depth_agrees_with_the_visibility_buffer():
    p, uv, mvp, idx = _tilted_quad()
    pos = transform.to_clip(mvp, p)
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, idx)
    setup = triangle_setup(pos, idx, W, H)
    rows, cols = np.nonzero(vis.tri_id >= 0)
    for r, c in zip(rows[::37], cols[::37]):
        t = vis.tri_id[r, c]
        x, y = pixel_center(r, c, H)
        z = window_depth(setup, t, x, y, *(float(pos[i, 2]) for i in idx[t]))
        assert abs(z - vis.depth[r, c]) < 1e-6


def test_clipped_triangle_barycentrics_are_the_original_triangles():
    # A triangle crossing the near plane (one vertex behind the eye): the
    # setup describes the original triangle, so interpolation stays exact.
    p = np.array([[-1.0, -0.5, -3.0], [1.5, -0.4, -2.0], [0.2, 0.3, 1.0]])   # z=1 is behind the eye
    uv = np.array([[0, 0], [1, 0], [0, 1]], np.float32)
    mvp = transform.perspective(60.0, W / H, 0.5, 10.0)
    pos = transform.to_clip(mvp, p)
    idx = np.array([[0, 1, 2]], np.int32)
    vis = VisibilityBuffer(W, H)
    stats = rasterize(vis, pos, idx)
    assert stats.pieces >= 1 and (vis.tri_id == 0).sum() > 50
    ours = interpolate(vis, triangle_setup(pos, idx, W, H), idx, uv)
    quad = np.array([p[0], p[1], p[1] + (p[2] - p[0]), p[2]])   # parallelogram spanned by the triangle
    exact = _analytic_uv(quad, mvp, W, H)
    drawn = vis.tri_id == 0
    err = np.abs(ours - exact)[drawn]
    print(f"clipped triangle uv vs analytic: max abs err {err.max():.2e}")
    assert err.max() < 2e-5


@pytest.mark.gl
def test_perspective_correct_quad_matches_llvmpipe(gl):
    p, uv, mvp, idx = _tilted_quad()
    pos = transform.to_clip(mvp, p)
    img = gl.render_mesh(UV_VS, UV_FS, (W, H), {"in_pos": pos, "in_uv": uv}, idx,
                         clear=(-1.0, -1.0, 0.0, 0.0))
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, idx)
    ours = interpolate(vis, triangle_setup(pos, idx, W, H), idx, uv)
    drawn = vis.tri_id >= 0
    np.testing.assert_array_equal(drawn, img[..., 3] > 0)
    err = np.abs(ours - img[..., :2])[drawn]
    zerr = np.abs(vis.depth - img[..., 2])[drawn]
    print(f"uv vs llvmpipe: max abs err {err.max():.2e}; gl_FragCoord.z: {zerr.max():.2e}")
    assert err.max() < 2e-5
    assert zerr.max() < 2e-6
