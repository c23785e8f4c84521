"""Arrays that callers hand in (``out=``) or that a pass keeps from frame to frame.

Reusing an array saves more than the allocation: a fresh multi-megabyte
array is fresh pages from the operating system, and their first-touch page
faults can cost as much as the work that fills them.
"""

import math

import numpy as np

from . import config


def _whole(v):
    if isinstance(v, (bool, np.bool_)):
        return None
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)) and math.isfinite(v) and float(v).is_integer():
        return int(v)
    return None


def check_size(width, height, *, what="size", max_pixels=None):
    """An image or buffer size checked and returned as two ints: the one size check.

    Whole numbers (ints, or floats with no fraction), at least 1x1, at most
    ``config.MAX_FRAMEBUFFER_SIZE`` per side and, if given, ``max_pixels``
    in all.  ``what`` names the size in the error.
    """
    w, h = _whole(width), _whole(height)
    got = f"got {width!r} x {height!r}"
    if w is None or h is None:
        raise ValueError(f"{what} must be whole numbers, {got}")
    if w < 1 or h < 1:
        raise ValueError(f"{what} must be at least 1x1, {got}")
    side = config.MAX_FRAMEBUFFER_SIZE
    if w > side or h > side or (max_pixels is not None and w * h > max_pixels):
        limit = f"at most {side} per side" + (f" and {max_pixels} pixels" if max_pixels else "")
        raise ValueError(f"{what} is too large, {got}: {limit}")
    return w, h


def out_array(out, shape, dtype, what):
    """``out`` checked to be a writeable C-contiguous ``shape`` ``dtype`` array, or a new one if None."""
    shape = tuple(int(n) for n in shape)
    if out is None:
        return np.empty(shape, dtype)
    if not (isinstance(out, np.ndarray) and out.shape == shape and out.dtype == dtype
            and out.flags.c_contiguous and out.flags.writeable):
        raise ValueError(f"{what}: out must be a writeable C-contiguous {shape} "
                         f"{np.dtype(dtype)} array")
    return out


def work_array(work, name, shape, dtype):
    """An uninitialised ``shape`` array from the reusable store ``work`` (a dict), or a new one.

    The store keeps one grow-only buffer per name, with half as much again
    as asked for (the number of clipped pieces varies from frame to frame),
    so a store stops growing after the first frames; the array returned is
    a view of it, valid until the next request of that name.
    """
    if work is None:
        return np.empty(shape, dtype)
    size = int(np.prod(shape))
    buf = work.get(name)
    if buf is None or buf.dtype != dtype or buf.shape[0] < size:
        buf = np.empty(max(size + size // 2, 1), dtype)
        work[name] = buf
    return buf[:size].reshape(shape)
