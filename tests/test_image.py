"""8-bit conversion and atomic image files."""

import os

import numpy as np
import pytest
from PIL import Image

from softgl.image import atomic_path, save_image, srgb_encode, to_uint8


def test_to_uint8_rounds_to_nearest_and_clamps():
    x = np.array([[[-1.0, 0.0, 0.5 / 255, 1.5 / 255], [0.5, 1.0, 2.0, np.nan]]], np.float32)
    np.testing.assert_array_equal(to_uint8(x), [[[0, 0, 1, 2], [128, 255, 255, 0]]])


def test_srgb_matches_the_standard_at_known_points():
    np.testing.assert_allclose(srgb_encode(np.array([0.0, 0.0031308, 0.5, 1.0])),
                               [0.0, 0.04045, 0.735356983, 1.0], atol=1e-6)


def test_png_round_trip_is_top_row_first(tmp_path):
    img = np.zeros((3, 4, 3), np.float32)
    img[0, :, 0] = 1.0  # top row red
    p = save_image(tmp_path / "a.png", img)
    back = np.asarray(Image.open(p))
    assert back.shape == (3, 4, 3)
    assert (back[0, :, 0] == 255).all() and (back[1:, :, 0] == 0).all()


def test_written_files_get_ordinary_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        p = save_image(tmp_path / "perm.png", np.zeros((2, 2, 3), np.float32))
    finally:
        os.umask(old)
    assert os.stat(p).st_mode & 0o777 == 0o644


def test_npy_keeps_the_float_data(tmp_path):
    img = np.random.default_rng(0).random((5, 6, 4)).astype(np.float32)
    p = save_image(tmp_path / "a.npy", img)
    np.testing.assert_array_equal(np.load(p), img)


def test_failed_write_leaves_nothing_behind(tmp_path):
    target = tmp_path / "out.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            with open(tmp, "wb") as f:
                f.write(b"half")
            raise RuntimeError("interrupted")
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["out.png"]


@pytest.mark.parametrize("path, msg", [
    ("/nonexistent-folder/x.png", "does not exist"),
    ("x.xyz", "unsupported image file type"),
])
def test_bad_output_paths(tmp_path, path, msg):
    with pytest.raises(ValueError, match=msg):
        save_image(path if path.startswith("/") else tmp_path / path, np.zeros((2, 2, 3), np.float32))


def test_bad_shapes():
    with pytest.raises(ValueError, match="expected an"):
        to_uint8(np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="expected an"):
        to_uint8(np.zeros((0, 2, 3)))
