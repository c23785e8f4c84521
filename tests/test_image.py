"""8-bit conversion and atomic image files."""

import os

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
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


# ------------------------------------------------------ 16-bit and float output

def test_to_uint16_rounds_to_nearest_and_clamps():
    from softgl.image import to_uint16

    x = np.array([[[-1.0, 0.0, 0.5 / 65535, 1.5 / 65535], [0.5, 1.0, 2.0, np.nan]]], np.float64)
    np.testing.assert_array_equal(to_uint16(x), [[[0, 0, 1, 2], [32768, 65535, 65535, 0]]])
    np.testing.assert_array_equal(to_uint16(np.array([[[0, 1, 255]]], np.uint8)), [[[0, 257, 65535]]])


@pytest.mark.parametrize("channels", [1, 3, 4])
def test_16_bit_png_keeps_16_bits(tmp_path, channels):
    import imagecodecs

    img = np.random.default_rng(channels).random((5, 7, channels)).astype(np.float32)
    p = save_image(tmp_path / "a.png", img, bit_depth=16)
    data = open(p, "rb").read()
    assert data[24] == 16                                   # IHDR: 16 bits per sample
    back = imagecodecs.png_decode(data)
    want = np.floor(img.astype(np.float64) * 65535 + 0.5).astype(np.uint16)
    np.testing.assert_array_equal(back, want[..., 0] if channels == 1 else want)
    assert os.listdir(tmp_path) == ["a.png"]


@pytest.mark.parametrize("bits", [16, 32])
def test_tiff_at_16_bits_and_float32(tmp_path, bits):
    import tifffile

    img = np.random.default_rng(bits).random((4, 6, 3)).astype(np.float32) * 1.5   # > 1 kept as float
    back = tifffile.imread(save_image(tmp_path / "a.tiff", img, bit_depth=bits))
    if bits == 16:
        np.testing.assert_array_equal(back, np.floor(np.clip(img, 0, 1) * 65535.0 + 0.5))
        assert back.dtype == np.uint16
    else:
        np.testing.assert_array_equal(back, img)


def test_exr_keeps_float32(tmp_path):
    OpenEXR = pytest.importorskip("OpenEXR")
    img = (np.random.default_rng(5).random((4, 6, 4)).astype(np.float32) - 0.25) * 8.0
    p = save_image(tmp_path / "a.exr", img)
    with OpenEXR.File(str(p)) as f:
        (channels,) = f.channels().values()
        np.testing.assert_array_equal(channels.pixels, img)


@pytest.mark.parametrize("name, bits, msg", [
    ("a.jpg", 16, "cannot write .jpg at 16 bits"), ("a.png", 32, "cannot write .png at 32 bits"),
    ("a.exr", 8, "cannot write .exr at 8 bits"), ("a.png", 12, "bit depth must be 8, 16 or 32"),
])
def test_bit_depths_a_type_cannot_hold(tmp_path, name, bits, msg):
    with pytest.raises(ValueError, match=msg):
        save_image(tmp_path / name, np.zeros((2, 2, 3), np.float32), bit_depth=bits)
    assert os.listdir(tmp_path) == []


def test_write_errors_name_the_users_path_not_the_temporary_one(tmp_path, monkeypatch):
    import tempfile

    def refused(prefix="", suffix="", dir=None):
        name = os.path.join(dir, f"{prefix}k_7_pad7{suffix}")
        raise PermissionError(13, "Permission denied", name)
    monkeypatch.setattr(tempfile, "mkstemp", refused)
    with pytest.raises(PermissionError) as info:
        save_image(tmp_path / "x.png", np.zeros((2, 2, 3), np.float32))
    assert info.value.filename == str(tmp_path / "x.png")
    assert "partial" not in str(info.value) and str(tmp_path) in str(info.value)
    monkeypatch.undo()

    def full_disk(src, dst):
        raise OSError(28, "No space left on device", src, None, dst)
    monkeypatch.setattr(os, "replace", full_disk)
    with pytest.raises(OSError) as info:
        save_image(tmp_path / "y.png", np.zeros((2, 2, 3), np.float32))
    assert info.value.filename == str(tmp_path / "y.png") and info.value.errno == 28
    assert os.listdir(tmp_path) == []


@settings(max_examples=60, deadline=None)
@given(st.sampled_from([np.float32, np.float64]), st.integers(1, 5), st.integers(1, 7),
       st.sampled_from([1, 3, 4]), st.integers(0, 2 ** 32 - 1), st.booleans())
def test_the_uint8_kernel_equals_the_numpy_conversion(dtype, h, w, c, seed, strided):
    # values near every rounding boundary k / 255 +- half a step, specials and out-of-range
    rng = np.random.default_rng(seed)
    k = rng.integers(0, 256, (h, w, c))
    x = (k + 0.5 + rng.choice([-1e-7, 0.0, 1e-7, 0.3], (h, w, c))) / 255.0
    specials = np.array([np.nan, np.inf, -np.inf, -0.0, 0.0, 1.0, -3.0, 7.0, 0.5 / 255.0])
    x = np.where(rng.random((h, w, c)) < 0.2, rng.choice(specials, (h, w, c)), x).astype(dtype)
    if strided:
        x = np.repeat(x, 2, axis=1)[:, ::2]                     # a non-contiguous view
    from softgl.image import _to_uint8_numpy

    np.testing.assert_array_equal(to_uint8(x), _to_uint8_numpy(x, False))
