"""The order in which a pass's ``prange`` deals out image rows.

Numba's parallel loops hand each thread one contiguous block of
iterations.  A pass whose work sits in one part of the image (water and
terrain in the lower half, the sky in the upper) would then load one
thread and starve the other, so the row kernels walk ``row = (j * stride)
% height`` with a stride near ``height / golden ratio`` that is coprime
with ``height``: every row once, and each thread's block a spread of rows
from the whole image.  Which thread shades a row does not change its
pixels, so the order changes speed only.
"""

from math import gcd


def row_stride(height: int) -> int:
    """A stride near height / golden ratio that is coprime with height."""
    s = max(1, int(height * 0.618))
    while gcd(s, height) != 1:
        s += 1
    return s
