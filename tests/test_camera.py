"""The camera: GL conventions, the mirrored camera and its oblique near plane."""

import numpy as np
import pytest
from hypothesis import given, strategies as st

from softgl.camera import Camera, mirror_matrix


def _project(m, p):
    c = m @ np.append(p, 1.0)
    return c[:3] / c[3], c


def test_target_projects_to_the_centre_and_depth_grows_with_distance():
    cam = Camera(eye=(1.0, 2.0, 5.0), target=(0.0, 0.5, -1.0))
    vp = cam.view_projection(16 / 9)
    ndc, _ = _project(vp, np.array(cam.target))
    np.testing.assert_allclose(ndc[:2], 0.0, atol=1e-12)
    eye, fwd = np.array(cam.eye), cam.basis()[2]
    z = [_project(vp, eye + d * fwd)[0][2] for d in (0.1, 1.0, 10.0, 100.0)]
    assert np.all(np.diff(z) > 0) and -1 < z[0] and z[-1] < 1


@given(x=st.floats(-10, 10), z=st.floats(-30, 3), level=st.floats(-1, 1))
def test_points_on_the_mirror_plane_project_to_the_same_pixel(x, z, level):
    cam = Camera(eye=(0.5, 2.0, 6.0), target=(0.0, 0.3, -4.0))
    mir = cam.mirrored(level)
    p = np.array([x, level, z])
    a, ca = _project(cam.view_projection(1.5), p)
    b, cb = _project(mir.view_projection(1.5), p)
    if ca[3] > 1e-3:  # in front of the camera
        np.testing.assert_allclose(a[:2], b[:2], atol=1e-9)


def test_mirrored_camera_clips_everything_below_the_water():
    cam = Camera(eye=(0.0, 1.5, 8.0), target=(0.0, 0.5, -4.0))
    vp = cam.mirrored(0.2).view_projection(16 / 9)
    for y, inside in ((0.5, True), (2.0, True), (0.1, False), (-1.0, False)):
        c = vp @ np.array([0.3, y, -3.0, 1.0])
        assert (c[2] >= -c[3]) == inside, y


def test_mirrored_basis_reflects_directions():
    cam = Camera(eye=(0.0, 1.5, 8.0), target=(0.0, 0.5, -4.0))
    eye, right, up, fwd = cam.mirrored(0.0).world_basis()
    r0, u0, f0 = cam.basis()
    np.testing.assert_allclose(eye, [0.0, -1.5, 8.0])
    np.testing.assert_allclose(fwd, f0 * [1, -1, 1])
    np.testing.assert_allclose(mirror_matrix(0.0) @ np.append(f0, 0.0), np.append(fwd, 0.0))


@pytest.mark.parametrize("kw, msg", [
    (dict(eye=(0, 0, 0), target=(0, 0, 0)), "same point"),
    (dict(eye=(0, 0, 0), target=(0, 5, 0)), "parallel"),
    (dict(fov_y=0), "fov_y"),
    (dict(fov_y=180), "fov_y"),
    (dict(near=0), "near"),
    (dict(near=2, far=1), "near"),
    (dict(eye=(0, float("nan"), 0)), "finite"),
])
def test_bad_cameras_are_rejected(kw, msg):
    with pytest.raises(ValueError, match=msg):
        Camera(**kw)
