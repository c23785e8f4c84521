"""The triangulated square grid the terrain and the water meshes are built on."""

from __future__ import annotations

import numpy as np


def grid_triangles(n: int) -> np.ndarray:
    """The (2 (n-1)^2, 3) int32 triangles of an n x n vertex grid, vertex ``j * n + i`` at row j.

    Each cell (a = its first vertex, b the next in the row, c and d the
    same in the next row) is split along a-d into (a, b, d) and (a, d, c):
    counter-clockwise when the rows run from +z to -z and the columns
    along +x, seen from above (+y).  All the first triangles, then all the
    second ones.
    """
    j, i = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (j * n + i).ravel()
    b, c, d = a + 1, a + n, a + n + 1
    return np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)], axis=0).astype(np.int32)
