"""Host-side matrices: look_at, perspective, orthographic, mirror, to_clip."""

import math

import numpy as np
import pytest

from softgl import transform


def _apply(m, p):
    q = m @ np.append(p, 1.0)
    return q[:3] / q[3]


def test_look_at_puts_the_eye_at_the_origin_looking_down_minus_z():
    eye, target = np.array([1.0, 2.0, 3.0]), np.array([-2.0, 0.5, -1.0])
    v = transform.look_at(eye, target, (0, 1, 0))
    np.testing.assert_allclose(_apply(v, eye), 0, atol=1e-12)
    d = _apply(v, target)
    np.testing.assert_allclose(d[:2], 0, atol=1e-12)
    assert d[2] == pytest.approx(-np.linalg.norm(target - eye))
    np.testing.assert_allclose(v[:3, :3] @ v[:3, :3].T, np.eye(3), atol=1e-12)   # a rotation
    assert np.linalg.det(v[:3, :3]) == pytest.approx(1.0)
    # world up stays up on screen: a point above the target has y > 0
    assert _apply(v, target + [0, 1, 0])[1] > 0
    with pytest.raises(ValueError):
        transform.look_at(eye, eye)
    with pytest.raises(ValueError):
        transform.look_at((0, 0, 0), (0, 5, 0), (0, 1, 0))


def test_perspective_maps_near_and_far_to_the_depth_range():
    p = transform.perspective(60.0, 16 / 9, 0.5, 100.0)
    assert _apply(p, [0, 0, -0.5])[2] == pytest.approx(-1.0)
    assert _apply(p, [0, 0, -100.0])[2] == pytest.approx(1.0)
    # the top of the field of view at distance d is y = d tan(30 degrees)
    d = 7.0
    assert _apply(p, [0, d * math.tan(math.radians(30)), -d])[1] == pytest.approx(1.0)
    assert _apply(p, [d * math.tan(math.radians(30)) * 16 / 9, 0, -d])[0] == pytest.approx(1.0)
    assert (p @ [0, 0, -3.0, 1])[3] == pytest.approx(3.0)      # w_clip = -z_eye
    for bad in ((0, 1, 0.1, 1), (60, 1, 0, 1), (60, 1, 2, 1), (60, -1, 0.1, 1)):
        with pytest.raises(ValueError):
            transform.perspective(*bad)


def test_orthographic_maps_the_box_to_the_cube():
    o = transform.orthographic(-2, 4, -1, 3, 0.5, 10)
    np.testing.assert_allclose(_apply(o, [-2, -1, -0.5]), [-1, -1, -1])
    np.testing.assert_allclose(_apply(o, [4, 3, -10]), [1, 1, 1])


def test_mirror_about_plane():
    n, p0 = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.7, 0.0])
    m = transform.mirror_about_plane(n, p0)
    np.testing.assert_allclose(_apply(m, [3, 2, -1]), [3, 2 * 0.7 - 2, -1], atol=1e-12)
    np.testing.assert_allclose(_apply(m, [5, 0.7, 9]), [5, 0.7, 9])      # the plane is fixed
    np.testing.assert_allclose(m @ m, np.eye(4), atol=1e-12)              # an involution
    assert np.linalg.det(m) == pytest.approx(-1.0)                        # flips winding
    tilted = transform.mirror_about_plane([1, 1, 0], [1, 0, 0])
    np.testing.assert_allclose(_apply(tilted, [0, 0, 5]), [1, 1, 5], atol=1e-12)
    with pytest.raises(ValueError):
        transform.mirror_about_plane([0, 0, 0], [0, 0, 0])


def test_to_clip():
    m = transform.perspective(45.0, 1.0, 0.1, 10.0) @ transform.look_at((0, 0, 5), (0, 0, 0))
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    clip = transform.to_clip(m, pts)
    assert clip.dtype == np.float32 and clip.shape == (2, 4) and clip.flags.c_contiguous
    np.testing.assert_allclose(clip, (np.c_[pts, np.ones(2)] @ m.T).astype(np.float32))
    np.testing.assert_array_equal(transform.to_clip(m, np.c_[pts, np.ones(2)]), clip)
    with pytest.raises(ValueError):
        transform.to_clip(m, pts[:, :2])
