"""When this folder runs under NUMBA_BOUNDSCHECK=1, the kernels really are bounds-checked.

Numba's on-disk cache does not key on the bounds-check setting, so kernels
cached by an ordinary run would load unchecked into a NUMBA_BOUNDSCHECK=1
run sharing its NUMBA_CACHE_DIR; softgl's cache stamp includes it
(softgl/_cache.py).  This catches a regression (the main suite calls
``barycentrics`` from Python with the same signature, so a shared cache
holds an unchecked copy of it).
"""

import os

import numpy as np
import pytest

from softgl.raster.interp import barycentrics


@pytest.mark.skipif(os.environ.get("NUMBA_BOUNDSCHECK", "0") in ("", "0"),
                    reason="only under NUMBA_BOUNDSCHECK=1")
def test_kernels_are_bounds_checked():
    setup = np.zeros((1, 9), np.float64)
    try:
        barycentrics(setup, 5, 0.5, 0.5)   # row 5 of a 1-row table
    except IndexError:
        return
    pytest.fail("NUMBA_BOUNDSCHECK=1, yet a kernel read out of bounds unchecked: it was loaded "
                "from a cache compiled without bounds checks; give this run a fresh NUMBA_CACHE_DIR")
