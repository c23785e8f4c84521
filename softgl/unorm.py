"""Float images to 8-bit unorm samples, as a kernel: GL's float-to-unorm8 conversion.

:func:`softgl.image.to_uint8` calls :func:`unorm8` for float32 and float64
images without the sRGB curve: the same arithmetic as its NumPy form
(widen to float64, NaN to 0, clamp to [0, 1], ``floor(x * 255 + 0.5)``),
so the same bytes, one pass over the image instead of five temporaries,
rows in parallel.  ``tests/test_image.py`` checks the two equal.
"""

import numpy as np
from numba import prange

from ._jit import parallel_kernel


@parallel_kernel
def _unorm8_rows(src, out):
    h = src.shape[0]
    w = src.shape[1]
    c = src.shape[2]
    for r in prange(h):
        for x in range(w):
            for k in range(c):
                v = np.float64(src[r, x, k])
                v = 0.0 if v != v else v
                v = 0.0 if v < 0.0 else v
                v = 1.0 if v > 1.0 else v
                out[r, x, k] = np.uint8(np.floor(v * 255.0 + 0.5))


def unorm8(a: np.ndarray) -> np.ndarray:
    """An (H, W, C) float32 or float64 array as uint8 (see the module docstring)."""
    out = np.empty(a.shape, np.uint8)
    _unorm8_rows(a, out)
    return out
