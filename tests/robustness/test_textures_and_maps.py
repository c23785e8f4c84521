"""Textures from odd arrays, height and normal maps from odd and broken files.

* Texture2D and TextureCube from any valid array shape (1x1, non-power-of-two,
  1 to 4 channels, float16/32/64) build complete mip chains and sample
  anywhere (NaN, infinite and huge coordinates and levels of detail) without
  reading outside their texels: results stay within the image's range.
* Height and normal maps from files: 8- and 16-bit greyscale, RGB and RGBA,
  palette and 1-bit images, float TIFFs, non-power-of-two sizes load; truncated,
  corrupted, empty, non-image, too small, too large (decompression bomb) and
  non-finite files give a ValueError that names the file, also through
  ``ColdPlace(height_map=path)``, before anything is rendered.
"""

import io
import struct
import zlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from softgl.scenes import ColdPlace, maps
from softgl.texture import FILTERS, WRAPS, Texture2D, TextureCube

F32 = np.float32
WILD = st.sampled_from([np.nan, np.inf, -np.inf, 1e30, -1e30, 3.4e38, -3.4e38, 1e-40, 0.0, -0.0,
                        0.5, 1.0, -1.0, 2.0**24, 2.0**31, -2.0**31 - 1.0, 1e10])
COORD = st.one_of(WILD, st.floats(-3, 3, width=32))
LOD = st.one_of(WILD, st.floats(-2, 20, width=32))
NON_MIP_FILTERS = ("nearest", "linear")


@st.composite
def images(draw, square=False):
    h = draw(st.sampled_from([1, 2, 3, 5, 8, 17]))
    w = h if square else draw(st.sampled_from([1, 2, 3, 7, 16, 33]))
    c = draw(st.integers(1, 4))
    dtype = draw(st.sampled_from([np.float16, np.float32, np.float64]))
    seed = draw(st.integers(0, 2**32 - 1))
    img = np.random.default_rng(seed).uniform(-2, 2, (h, w, c)).astype(dtype)
    if c == 1 and draw(st.booleans()):
        img = img[:, :, 0]                  # (H, W): one channel
    return img


def _padded_range(*images):
    """Per-channel [lo, hi] of what sampling these images may return (GL's padding included)."""
    flat = [np.asarray(a, np.float32).reshape(a.shape[0] * a.shape[1], -1) for a in images]
    a = np.concatenate(flat)
    lo = np.array([0.0, 0.0, 0.0, 1.0], np.float32)
    hi = lo.copy()
    c = a.shape[1]
    lo[:c] = a.min(axis=0)
    hi[:c] = a.max(axis=0)
    return lo, hi


def _within(out, lo, hi, finite):
    """Samples are texel blends: within the texels' range (rounding aside), and finite
    wherever ``finite`` says the coordinates were (a bilinear weight at a NaN or
    infinite coordinate is NaN, as IEEE arithmetic has it, but no texel outside the
    texture is ever read)."""
    tol = 1e-5 * np.maximum(1.0, np.abs(np.concatenate([lo, hi])).max())
    assert np.isfinite(out[finite]).all()
    ok = np.isnan(out) | ((out >= lo - tol) & (out <= hi + tol))
    assert ok.all()


@given(images(), st.sampled_from(sorted(FILTERS)), st.sampled_from(sorted(WRAPS)),
       st.sampled_from(sorted(WRAPS)),
       st.lists(st.tuples(COORD, COORD, LOD), min_size=1, max_size=24))
def test_texture2d_builds_and_samples_anywhere(img, filter, wrap_s, wrap_t, points):
    mips = filter not in NON_MIP_FILTERS or len(points) % 2 == 0
    tex = Texture2D(img, filter=filter, wrap=(wrap_s, wrap_t), mipmaps=mips)
    h, w = img.shape[:2]
    # GL's chain: max(1, size >> l) down to 1 x 1
    if mips:
        assert tex.n_levels == max(h, w).bit_length()
        for lvl in range(tex.n_levels):
            assert tex.level(lvl).shape == (max(1, h >> lvl), max(1, w >> lvl), 4)
        assert tex.level(tex.n_levels - 1).shape[:2] == (1, 1)
    u, v, lod = (np.array(c, F32) for c in zip(*points))
    lo, hi = _padded_range(img)
    with np.errstate(over="ignore", invalid="ignore"):    # texel coordinates, as the kernels
        finite = np.isfinite(u * F32(w)) & np.isfinite(v * F32(h))
    nearest = tex.mag_filter == FILTERS["nearest"]
    _within(tex.sample(u, v), lo, hi, finite | nearest)
    _within(tex.sample(u, v, lod), lo, hi, finite | (nearest and tex.min_filter in (
        FILTERS["nearest"], FILTERS["nearest_mipmap_nearest"])))


@given(images(square=True), st.sampled_from(["nearest", "linear", "trilinear"]),
       st.lists(st.tuples(COORD, COORD, COORD), min_size=1, max_size=24))
def test_cube_map_builds_and_samples_any_direction(face, filter, dirs):
    faces = [face * F32(k + 1) for k in range(6)]
    cube = TextureCube(faces, filter=filter, mipmaps=filter == "trilinear")
    d = np.array(dirs, F32)
    d[0] = 0.0                                   # the zero direction too
    lo, hi = _padded_range(*faces)
    out = cube.sample(d)
    assert out.shape == (len(dirs), 4)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):   # 1 / major axis
        finite = np.isfinite(d).all(axis=1) & np.isfinite(F32(1.0) / np.abs(d).max(axis=1))
    _within(out, lo, hi, finite | (filter == "nearest"))


# ------------------------------------------------------------------ files

def _png(width, height, bit_depth, color_type, raw_rows):
    """A PNG written by hand (16-bit colour, odd headers): filter byte 0 per row."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)
    raw = b"".join(b"\x00" + row for row in raw_rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))


def _save(path, data):
    path.write_bytes(data)
    return path


def _pil_bytes(img, fmt="PNG", mode=None):
    buf = io.BytesIO()
    (Image.fromarray(img, mode) if mode else Image.fromarray(img)).save(buf, format=fmt)
    return buf.getvalue()


def _palette_png(rgb):
    buf = io.BytesIO()
    Image.fromarray(rgb).convert("P").save(buf, format="PNG")
    return buf.getvalue()


RNG = np.random.default_rng(17)
GREY8 = (RNG.uniform(0, 1, (5, 7)) * 255).round().astype(np.uint8)
GREY16 = (RNG.uniform(0, 1, (9, 6)) * 65535).round().astype(np.uint16)
RGB8 = (RNG.uniform(0, 1, (6, 5, 3)) * 255).round().astype(np.uint8)
RGBA8 = (RNG.uniform(0, 1, (3, 11, 4)) * 255).round().astype(np.uint8)
RGB16 = (RNG.uniform(0, 1, (4, 3, 3)) * 65535).round().astype(np.uint16)
RGBA16 = (RNG.uniform(0, 1, (3, 5, 4)) * 65535).round().astype(np.uint16)


def _rows16(a):
    return [a[r].astype(">u2").tobytes() for r in range(a.shape[0])]


@pytest.mark.parametrize("case", ["grey8", "grey16", "rgb8", "rgba8", "rgb16", "rgba16", "palette",
                                  "one_bit", "grey_alpha8", "float_tiff", "jpeg"])
def test_map_files_of_every_kind_load(tmp_path, case):
    """8/16-bit, 1 to 4 channels, non-power-of-two: heights in [0, 1], normals (H, W, 3)."""
    data, shape, expect_height = {
        "grey8": (_pil_bytes(GREY8), GREY8.shape, GREY8 / 255.0),
        "grey16": (_pil_bytes(GREY16), GREY16.shape, GREY16 / 65535.0),
        "rgb8": (_pil_bytes(RGB8), RGB8.shape[:2], RGB8.mean(axis=-1) / 255.0),
        "rgba8": (_pil_bytes(RGBA8), RGBA8.shape[:2], RGBA8[..., :3].mean(axis=-1) / 255.0),
        "rgb16": (_png(3, 4, 16, 2, _rows16(RGB16)), RGB16.shape[:2], None),
        "rgba16": (_png(5, 3, 16, 6, _rows16(RGBA16)), RGBA16.shape[:2], None),
        "palette": (_palette_png(RGB8), RGB8.shape[:2], None),
        "one_bit": (_pil_bytes(GREY8 > 127), GREY8.shape, (GREY8 > 127).astype(float)),
        "grey_alpha8": (_pil_bytes(RGBA8[..., :2], mode="LA"), RGBA8.shape[:2], RGBA8[..., 0] / 255.0),
        "float_tiff": (_pil_bytes(GREY8 / np.float32(255.0), "TIFF", "F"), GREY8.shape, GREY8 / 255.0),
        "jpeg": (_pil_bytes(RGB8, "JPEG"), RGB8.shape[:2], None),
    }[case]
    path = _save(tmp_path / f"map.{'tif' if 'tiff' in case else 'jpg' if case == 'jpeg' else 'png'}",
                 data)
    h = maps.load_height_map(path)
    assert h.shape == shape and h.dtype == np.float32
    assert np.isfinite(h).all() and h.min() >= 0.0 and h.max() <= 1.0
    if expect_height is not None:
        np.testing.assert_allclose(h, expect_height, atol=1e-6)
    if case in ("grey8", "grey16", "grey_alpha8", "float_tiff"):
        with pytest.raises(ValueError, match="must be an RGB image"):
            maps.load_normal_map(path)
    else:
        n = maps.load_normal_map(path)
        assert n.shape == shape + (3,) and n.dtype == np.float32
        assert np.isfinite(n).all() and n.min() >= 0.0 and n.max() <= 1.0
    # the scene takes the same files (validated at construction, nothing rendered)
    scene = ColdPlace(width=8, height=8, height_map=path)
    assert scene.height_image.shape == shape


GOOD_PNG = _pil_bytes((RNG.uniform(0, 1, (24, 31, 3)) * 255).astype(np.uint8))
GOOD_PIXELS = np.asarray(Image.open(io.BytesIO(GOOD_PNG)), np.float64)[..., :3] / 255.0


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(0, len(GOOD_PNG) - 1))
def test_truncated_files_give_a_clear_error(tmp_path, cut):
    path = _save(tmp_path / "cut.png", GOOD_PNG[:cut])
    try:
        n = maps.load_normal_map(path)
    except ValueError as exc:
        assert "cut.png" in str(exc) and "not a readable image" in str(exc)
    else:
        # only the end marker was lost: every pixel is there
        np.testing.assert_allclose(n, GOOD_PIXELS, atol=1e-6)


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.integers(0, len(GOOD_PNG) - 1), st.integers(0, 255)), min_size=1,
                max_size=8))
def test_corrupted_files_give_a_clear_error_or_an_image(tmp_path, flips):
    data = bytearray(GOOD_PNG)
    for k, byte in flips:
        data[k] = byte
    path = _save(tmp_path / "bad.png", bytes(data))
    try:
        n = maps.load_normal_map(path)
    except ValueError as exc:
        assert "bad.png" in str(exc)
    else:                       # a flip in pixel data decodes to other pixels, never garbage
        assert n.shape[2] == 3 and np.isfinite(n).all() and n.min() >= 0 and n.max() <= 1


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from([b"", b"\x89PNG\r\n\x1a\n", b"GIF89a", b"BM", b"II*\x00", b"\xff\xd8\xff"]),
       st.binary(max_size=200))
def test_non_image_bytes_give_a_clear_error(tmp_path, magic, tail):
    path = _save(tmp_path / "junk.png", magic + tail)
    with pytest.raises(ValueError, match=r"junk\.png"):
        maps.load_height_map(path)


def _f_tiff(values):
    return _pil_bytes(np.asarray(values, np.float32), "TIFF", "F")


@pytest.mark.parametrize("case, match", [
    ("empty", "not a readable image"), ("text", "not a readable image"),
    ("npy", "not a readable image"), ("directory", "not a readable image"),
    ("missing", "no such file"), ("one_pixel", "too small"), ("one_row", "too small"),
    ("zero_size_header", "not a readable image"), ("bomb", "too large to read"),
    ("nan_tiff", "NaN or infinite"), ("inf_tiff", "NaN or infinite"),
])
def test_bad_map_files(tmp_path, case, match):
    path = tmp_path / "map.png"
    if case == "empty":
        path.write_bytes(b"")
    elif case == "text":
        path.write_text("P3 not really an image\n")
    elif case == "npy":
        np.save(tmp_path / "a.npy", np.zeros((4, 4)))
        path = tmp_path / "a.npy"
    elif case == "directory":
        path.mkdir()
    elif case == "missing":
        path = tmp_path / "nowhere" / "map.png"
    elif case == "one_pixel":
        path.write_bytes(_pil_bytes(np.zeros((1, 1, 3), np.uint8)))
    elif case == "one_row":
        path.write_bytes(_pil_bytes(np.zeros((1, 64, 3), np.uint8)))
    elif case == "zero_size_header":
        path.write_bytes(_png(0, 0, 8, 2, []))
    elif case == "bomb":   # a 40000 x 40000 header over a few bytes of data
        path.write_bytes(_png(40000, 40000, 8, 0, [b""]))
    elif case == "nan_tiff":
        path = _save(tmp_path / "map.tif", _f_tiff([[0.5, np.nan], [0.2, 0.1]]))
    elif case == "inf_tiff":
        path = _save(tmp_path / "map.tif", _f_tiff([[0.5, np.inf], [0.2, 0.1]]))
    for load, what in ((maps.load_height_map, "height map"), (maps.load_normal_map, "normal map")):
        with pytest.raises(ValueError, match=match) as info:
            load(path)
        assert str(info.value).startswith(what)
    with pytest.raises(ValueError, match=match):
        ColdPlace(width=8, height=8, height_map=path)
    with pytest.raises(ValueError, match=match):
        ColdPlace(width=8, height=8, normal_map=str(path))


@pytest.mark.parametrize("value, match", [
    (np.zeros((4, 4), bool), "numeric"), (np.zeros((4, 4), np.complex64), "numeric"),
    (np.zeros((4, 4), object), "numeric"), (np.zeros((1, 4)), "H, W >= 2"),
    (np.zeros((0, 0)), "H, W >= 2"), (np.full((4, 4), np.inf), "NaN or infinite"),
    (np.full((3, 3), 1e300), "NaN or infinite"),
])
def test_bad_map_arrays(value, match):
    with pytest.raises(ValueError, match=match):
        maps.as_height_map(value)
    normal = np.repeat(np.asarray(value)[..., None], 3, axis=-1)
    with pytest.raises(ValueError, match=match):
        maps.as_normal_map(normal)


def test_scene_renders_with_odd_map_files(tmp_path):
    """A 16-bit, non-power-of-two height map and an 8-bit RGBA normal map from files."""
    from softgl.scenes.pipeline import Renderer

    yy, xx = np.mgrid[0:23, 0:37]
    heights = (0.5 + 0.5 * np.sin(xx / 5.0) * np.cos(yy / 3.0)) * 65535
    hpath = _save(tmp_path / "h16.png", _pil_bytes(heights.round().astype(np.uint16)))
    npath = _save(tmp_path / "n.png", _pil_bytes(RGBA8))
    scene = ColdPlace(width=48, height=27, terrain_resolution=24, water_resolution=6,
                      height_map=hpath, normal_map=npath)
    assert scene.height_image.shape == (23, 37) and scene.normal_image.shape == (3, 11, 3)
    frame = Renderer(scene).render(1.0)
    assert frame.shape == (27, 48, 4) and np.isfinite(frame).all()
