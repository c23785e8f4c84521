"""Height and normal maps: generated deterministically, read from 8/16-bit images."""

import hashlib

import numpy as np
import pytest
from PIL import Image

from softgl.scenes import maps


def test_default_maps_are_deterministic_and_in_range():
    a, b = maps.default_height_map(64, seed=3), maps.default_height_map(64, seed=3)
    assert a.dtype == np.float32 and a.shape == (64, 64)
    np.testing.assert_array_equal(a, b)
    assert a.min() == 0.0 and a.max() == 1.0
    assert not np.array_equal(a, maps.default_height_map(64, seed=4))
    n = maps.default_normal_map(64, seed=3)
    assert n.shape == (64, 64, 3) and n.dtype == np.float32
    decoded = n * 2.0 - 1.0
    np.testing.assert_allclose(np.linalg.norm(decoded, axis=-1), 1.0, atol=2e-6)
    assert (decoded[..., 2] > 0).all(), "tangent-space normals point out of the surface"


def test_default_height_map_bits_are_pinned():
    # Integer hashing and correctly rounded IEEE operations only, so the
    # same bits on every platform.  A regression pin recorded once: if an
    # intended change moves it, every golden frame moves too.
    h = maps.default_height_map(32, seed=7)
    assert hashlib.sha256(h.tobytes()).hexdigest()[:16] == "9c63b154c1662940"


def test_fbm_tiles_seamlessly():
    f = maps.fbm(64, octaves=4, base_cells=4, seed=1)
    # Periodic noise: the wrap-around step is no bigger than an inner step.
    inner = np.abs(np.diff(f, axis=1)).max()
    wrap = np.abs(f[:, 0] - f[:, -1]).max()
    assert wrap <= inner * 1.01


def test_normal_map_of_a_ramp_tilts_against_the_slope():
    x = np.tile(np.linspace(0, 1, 16, dtype=np.float64), (16, 1))  # height rises to the right
    n = maps.normal_map_from_height(x, strength=4.0) * 2 - 1
    inner = n[:, 2:-2]  # away from the wrap-around seam
    assert (inner[..., 0] < 0).all() and np.allclose(inner[..., 1], 0, atol=1e-6)


@pytest.mark.parametrize("bits", [8, 16])
def test_load_height_map_png(tmp_path, bits):
    ramp = np.linspace(0, 1, 20)[None, :].repeat(10, axis=0)
    path = tmp_path / f"h{bits}.png"
    if bits == 8:
        Image.fromarray(np.round(ramp * 255).astype(np.uint8), "L").save(path)
        tol = 0.5 / 255
    else:
        Image.fromarray(np.round(ramp * 65535).astype(np.uint16)).save(path)
        tol = 0.5 / 65535
    h = maps.load_height_map(path)
    assert h.shape == (10, 20) and h.dtype == np.float32
    np.testing.assert_allclose(h, ramp, atol=tol + 1e-7)


def test_load_normal_map_rgb_and_rgba(tmp_path):
    img = np.zeros((4, 5, 4), np.uint8)
    img[..., 2] = 255
    img[..., 3] = 255
    Image.fromarray(img, "RGBA").save(tmp_path / "n.png")
    n = maps.load_normal_map(tmp_path / "n.png")
    assert n.shape == (4, 5, 3)
    np.testing.assert_array_equal(n[..., 2], 1.0)


@pytest.mark.parametrize("content", [b"", b"not an image at all", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00"])
def test_bad_image_files_give_a_clear_error(tmp_path, content):
    p = tmp_path / "bad.png"
    p.write_bytes(content)
    with pytest.raises(ValueError, match="height map: .* is not a readable image"):
        maps.load_height_map(p)


def test_missing_file_and_bad_arrays():
    with pytest.raises(ValueError, match="no such file"):
        maps.load_height_map("/nonexistent/height.png")
    with pytest.raises(ValueError, match="expected an \\(H, W\\) array"):
        maps.as_height_map(np.zeros((4, 4, 3)))
    with pytest.raises(ValueError, match="NaN"):
        maps.as_height_map(np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="expected an \\(H, W, 3\\) array"):
        maps.as_normal_map(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="numeric"):
        maps.as_height_map(np.array([["a", "b"], ["c", "d"]]))


def test_greyscale_normal_map_is_rejected(tmp_path):
    Image.fromarray(np.zeros((4, 4), np.uint8), "L").save(tmp_path / "g.png")
    with pytest.raises(ValueError, match="must be an RGB image"):
        maps.load_normal_map(tmp_path / "g.png")


def test_integer_arrays_are_scaled():
    h = maps.as_height_map(np.array([[0, 65535], [32768, 0]], np.uint16))
    np.testing.assert_allclose(h, [[0, 1], [32768 / 65535, 0]], rtol=1e-6)
