"""Perspective-correct interpolation against llvmpipe, on triangles where it matters.

A large floor seen at a grazing angle: two triangles spanning depths from 1
to 80 units, so a varying interpolated linearly in screen space would be
off by most of its range across the image.  softgl's ``draw`` and its
visibility-buffer interpolation must agree with llvmpipe's smooth varyings,
and both must be far from the same GLSL with ``noperspective`` varyings
(which shows the test can tell the two apart).
"""

import numpy as np
import pytest
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import VisibilityBuffer, draw, interpolate, rasterize, triangle_setup
from softgl.transform import look_at, perspective

pytestmark = pytest.mark.gl

W, H = 96, 64

VS = """#version 330
in vec4 in_pos;
in vec4 in_uv;
QUALIFIER out vec4 v_uv;
void main() { gl_Position = in_pos; v_uv = in_uv; }
"""
FS = """#version 330
QUALIFIER in vec4 v_uv;
out vec4 frag;
void main() { frag = vec4(v_uv.x, v_uv.y, v_uv.x * v_uv.y, 1.0); }
"""


@njit
def uv_colour(v, x, y, uniforms):
    return (v[0], v[1], v[0] * v[1], np.float32(1.0))


def _floor(eye_height, far_z, half_width):
    corners = np.array([[-half_width, 0.0, -1.0], [half_width, 0.0, -1.0],
                        [half_width, 0.0, far_z], [-half_width, 0.0, far_z]])
    uv = np.array([[0, 0, 0, 1], [1, 0, 0, 1], [1, 1, 0, 1], [0, 1, 0, 1]], np.float32)
    vp = perspective(60.0, W / H, 0.1, 200.0) @ look_at((0.0, eye_height, 0.0),
                                                        (0.0, eye_height * 0.6, -10.0),
                                                        (0.0, 1.0, 0.0))
    pos = (np.c_[corners, np.ones(4)] @ vp.T).astype(np.float32)
    return pos, uv, np.array([[0, 1, 2], [0, 2, 3]], np.int32)


@pytest.mark.parametrize("eye_height, far_z, half_width", [(0.3, -80.0, 20.0), (1.0, -40.0, 6.0),
                                                           (0.4, -120.0, 40.0)])
def test_slanted_floor_interpolates_like_llvmpipe(gl, eye_height, far_z, half_width):
    pos, uv, idx = _floor(eye_height, far_z, half_width)
    attrs = {"in_pos": pos, "in_uv": uv}
    smooth = gl.render_mesh(VS.replace("QUALIFIER", "smooth"), FS.replace("QUALIFIER", "smooth"),
                            (W, H), attrs, idx)
    linear = gl.render_mesh(VS.replace("QUALIFIER", "noperspective"),
                            FS.replace("QUALIFIER", "noperspective"), (W, H), attrs, idx)
    covered = smooth[..., 3] > 0
    assert covered.mean() > 0.15
    fb = Framebuffer(W, H)
    draw(fb, pos, uv, idx, uv_colour, ())
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, idx)
    deferred = interpolate(vis, triangle_setup(pos, idx, W, H), idx, uv)
    np.testing.assert_array_equal(fb.color[..., 3] > 0, covered)
    ours = fb.color[covered, :3]
    err = np.abs(ours - smooth[covered, :3]).max()
    err_deferred = np.abs(deferred[covered, :2] - smooth[covered, :2]).max()
    gap = np.abs(linear[covered, :3] - smooth[covered, :3])
    print(f"floor h={eye_height}: draw vs llvmpipe max {err:.2e}, visibility buffer {err_deferred:.2e}; "
          f"screen-linear differs by up to {gap.max():.3f} (mean {gap.mean():.3f})")
    assert err <= 2e-4 and err_deferred <= 2e-4
    # screen-linear interpolation is visibly wrong here: what the test must catch
    assert gap.max() > 0.2 and gap.mean() > 0.02
