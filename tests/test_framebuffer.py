"""Framebuffers: clear, readback, 8-bit output, render-to-texture."""

import numpy as np
import pytest
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import draw, shade_fullscreen
from softgl.texture import texture


@njit
def varying_color(v, x, y, uniforms):
    return (v[0], v[1], v[2], np.float32(1.0))


@njit
def copy_pass(x, y, uniforms):
    tex, width, height = uniforms
    return texture(tex, x / width, y / height)


def test_clear_and_read():
    fb = Framebuffer(5, 3)
    assert fb.color.shape == (3, 5, 4) and fb.color.dtype == np.float32
    assert fb.depth.shape == (3, 5) and (fb.depth == 1.0).all()
    fb.clear((0.25, 0.5, 0.75, 1.0), depth=0.5)
    np.testing.assert_array_equal(fb.color[2, 4], [0.25, 0.5, 0.75, 1.0])
    assert (fb.depth == 0.5).all()
    copy = fb.read()
    copy[...] = 0
    assert fb.color[0, 0, 0] == 0.25          # read() is a copy
    assert Framebuffer(2, 2, depth=False).depth is None
    with pytest.raises(ValueError):
        Framebuffer(0, 4)
    with pytest.raises(ValueError):
        fb.clear((1, 2, 3))


def test_read_u8_rounds_clamps_and_encodes_srgb():
    fb = Framebuffer(4, 1)
    fb.color[0] = [[0.5, 1.5, -1.0, 0.2], [1 / 255 * 0.49, 1 / 255 * 0.51, np.nan, 1.0],
                   [0.0031308, 0.5, 1.0, 0.5], [0.0, 0.0, 0.0, 0.0]]
    u8 = fb.read_u8()
    assert u8.dtype == np.uint8 and u8.shape == (1, 4, 4)
    np.testing.assert_array_equal(u8[0, 0], [128, 255, 0, 51])
    np.testing.assert_array_equal(u8[0, 1], [0, 1, 0, 255])
    s = fb.read_u8(srgb=True)
    # sRGB: 0.5 linear -> 0.7354 -> 188; alpha stays linear
    assert s[0, 2, 1] == 188 and s[0, 2, 3] == 128
    assert s[0, 2, 0] == round(255 * 0.0031308 * 12.92)


def test_render_to_texture_round_trip():
    # Pass 1 renders a colourful mesh; pass 2 samples pass 1's colour
    # attachment at uv = gl_FragCoord.xy / resolution: the same image.
    rng = np.random.default_rng(1)
    w, h = 40, 30
    pos = np.concatenate([rng.uniform(-1.2, 1.2, (30, 2)), rng.uniform(-0.9, 0.9, (30, 1)),
                          np.ones((30, 1))], 1).astype(np.float32)
    color = rng.uniform(0, 1, (30, 3)).astype(np.float32)
    idx = np.arange(30, dtype=np.int32).reshape(10, 3)
    first = Framebuffer(w, h)
    first.clear((0.1, 0.2, 0.3, 1.0))
    draw(first, pos, color, idx, varying_color, ())
    tex = first.color_texture(filter="nearest")
    second = Framebuffer(w, h)
    shade_fullscreen(second, copy_pass, (tex.data, np.float32(w), np.float32(h)))
    np.testing.assert_array_equal(second.color, first.color)
    # bilinear at texel centres is the same texel too (up to the rounding of x / width)
    tex = first.color_texture(filter="linear")
    shade_fullscreen(second, copy_pass, (tex.data, np.float32(w), np.float32(h)))
    np.testing.assert_allclose(second.color, first.color, atol=1e-5)
    # the texture is the attachment (as in GL): later draws show through
    first.clear((1.0, 0.0, 0.0, 1.0))
    shade_fullscreen(second, copy_pass, (tex.data, np.float32(w), np.float32(h)))
    np.testing.assert_array_equal(second.color[..., 0], 1.0)


def test_color_texture_with_mipmaps_is_a_snapshot():
    fb = Framebuffer(8, 8)
    fb.clear((0.5, 0.5, 0.5, 1.0))
    tex = fb.color_texture(filter="linear", mipmaps=True)
    assert tex.n_levels == 4
    fb.clear((0.0, 0.0, 0.0, 0.0))
    np.testing.assert_allclose(tex.sample(0.5, 0.5, lod=2.0), [0.5, 0.5, 0.5, 1.0])
