"""A shader's uniforms as a named record on the Python side and one flat float32 array in the kernel.

A :class:`Layout` lists a record's fields and their widths in order.  Its
:meth:`~Layout.pack` is the one function that packs the record (each
field by name, its width checked), and :meth:`~Layout.at` gives the
offsets the kernels read the array at, so the two are generated from the
same list.  A field added to the layout moves every later offset with it.
"""

from __future__ import annotations

import numpy as np


class Layout:
    """Named fields of given widths, packed in order into one float32 array."""

    def __init__(self, what, *fields):
        self.what = what
        self.fields = tuple((str(name), int(width)) for name, width in fields)
        self.offsets = {}
        o = 0
        for name, width in self.fields:
            if name in self.offsets or width < 1:
                raise ValueError(f"{what}: field {name!r} repeated or empty")
            self.offsets[name] = o
            o += width
        self.size = o

    def at(self, name) -> int:
        """The offset of field ``name`` in the packed array."""
        return self.offsets[name]

    def pack(self, **values) -> np.ndarray:
        """The record ``values`` (every field, by name) as a (size,) float32 array, all finite."""
        missing = [n for n, _ in self.fields if n not in values]
        extra = sorted(set(values) - set(self.offsets))
        if missing or extra:
            raise ValueError(f"{self.what}: "
                             + (f"no value for {', '.join(missing)}" if missing else "")
                             + ("; " if missing and extra else "")
                             + (f"no field {', '.join(extra)}" if extra else ""))
        out = np.empty(self.size, np.float32)
        for name, width in self.fields:
            v = np.asarray(values[name], np.float64).reshape(-1)
            if v.shape != (width,):
                raise ValueError(f"{self.what}: {name} must have {width} value"
                                 f"{'s' if width > 1 else ''}, got {v.shape[0]}")
            out[self.offsets[name]:self.offsets[name] + width] = v
        if not np.isfinite(out).all():
            raise ValueError(f"{self.what}: expected finite 3-vectors and scalars")
        return out
