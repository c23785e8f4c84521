"""A fragment function must return (r, g, b, a): other tuple lengths are refused before drawing.

Before the check, a fragment returning 1 or 3 numbers made ``draw`` read
past the end of the tuple for alpha (4.57e-41 and the like, silently).
"""

import numpy as np
import pytest
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import draw, shade_fullscreen

POS = np.array([[-1, -1, 0, 1], [3, -1, 0, 1], [-1, 3, 0, 1]], np.float32)
IDX = np.array([[0, 1, 2]], np.int32)


@njit
def one(v, x, y, u):
    return (np.float32(0.5),)


@njit
def three(v, x, y, u):
    return (np.float32(0.5), np.float32(0.25), np.float32(1.0))


@njit
def five(v, x, y, u):
    return (np.float32(0.5), np.float32(0.25), np.float32(1.0), np.float32(1.0), np.float32(1.0))


@njit
def scalar(v, x, y, u):
    return np.float32(0.5)


@njit
def rgba(v, x, y, u):
    return (np.float32(0.5), np.float32(0.25), np.float32(1.0), np.float32(0.75))


@njit
def full_three(x, y, u):
    return (np.float32(0.5), np.float32(0.25), np.float32(1.0))


@njit
def full_rgba(x, y, u):
    return (np.float32(0.5), np.float32(0.25), np.float32(1.0), np.float32(0.75))


@pytest.mark.parametrize("fragment", [one, three, five, scalar])
def test_draw_refuses_a_fragment_that_does_not_return_four_numbers(fragment):
    fb = Framebuffer(8, 6)
    with pytest.raises(ValueError, match=r"must return \(r, g, b, a\), a tuple of 4 numbers"):
        draw(fb, POS, None, IDX, fragment)
    assert not fb.color.any() and (fb.depth == 1.0).all()   # nothing drawn


def test_shade_fullscreen_refuses_three_numbers_and_both_draw_rgba():
    fb = Framebuffer(8, 6)
    with pytest.raises(ValueError, match="fragment\\(x, y, uniforms\\) must return"):
        shade_fullscreen(fb, full_three)
    assert not fb.color.any()
    shade_fullscreen(fb, full_rgba)
    assert (fb.color == np.float32([0.5, 0.25, 1.0, 0.75])).all()
    fb.clear()
    draw(fb, POS, None, IDX, rgba, blend="additive")
    assert (fb.color == np.float32([0.5, 0.25, 1.0, 0.75])).all()
