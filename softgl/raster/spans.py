"""The walk over the pixels one mesh drew into a visibility buffer, a run at a time.

A mesh rasterized with ``id_base`` owns the ids ``[id_base, id_base + T)``
of :attr:`~softgl.raster.VisibilityBuffer.tri_id`.  Every kernel that reads
such a mesh back (the terrain's and the water's shading, both their fast
and their reference forms, :func:`~softgl.raster.interpolate`) walks a row
with :func:`next_run`: it gathers the next columns of the row that the mesh
drew (and an optional mask allows), up to the caller's run length, with
the mesh's triangle of each.  The span kernels size their runs to
:data:`softgl.config.SPAN_CHUNK` and shade each run in SIMD loops; the
reference kernels loop over the run one fragment at a time.

:class:`~softgl.raster.MeshFragments` is the same thing on the Python
side: which buffer a mesh drew into, its first id, its triangles and their
setup, the one argument a shading function takes for "the pixels this mesh
covers".
"""

import numpy as np

from .._jit import kernel

#: The mask of a walk without one.
NO_MASK = np.ones((1, 1), np.uint8)


@kernel(inline="always")
def next_run(tri_id, r, c, id_lo, n_tri, mask, use_mask, cols, tris):
    """Gather the mesh's next pixels of row ``r``, from column ``c`` on.

    Writes up to ``cols.shape[0]`` columns into ``cols`` and their triangle
    (the id less ``id_lo``, in ``[0, n_tri)``) into ``tris``, skipping
    pixels where ``use_mask`` is set and ``mask[r, col]`` is 0.  Returns
    ``(n, c)``: how many it gathered and the column to go on from (the
    row's width when it is done).  A run is full or ends the row, so a
    row's runs are the same whatever the caller does with them.
    """
    width = tri_id.shape[1]
    cap = cols.shape[0]
    n = 0
    while c < width and n < cap:
        t = tri_id[r, c] - id_lo
        if t >= 0 and t < n_tri and not (use_mask and mask[r, c] == 0):
            cols[n] = c
            tris[n] = t
            n += 1
        c += 1
    return n, c


@kernel(inline="always")
def row_fragments(tri_id, r, id_lo, n_tri, mask, use_mask):
    """The whole of row ``r``'s pixels of the mesh in one run: ``(cols, tris, n)``.

    For the kernels that shade one fragment at a time (the reference
    kernels, :func:`~softgl.raster.interpolate`); arrays of the row's width.
    """
    width = tri_id.shape[1]
    cols = np.empty(width, np.int64)
    tris = np.empty(width, np.int64)
    n = next_run(tri_id, r, 0, id_lo, n_tri, mask, use_mask, cols, tris)[0]
    return cols, tris, n
