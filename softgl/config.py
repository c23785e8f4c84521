"""Constants that every stage agrees on, in one place.

Nothing here is ever reassigned at run time: Numba freezes module globals
into compiled code, so a value that changes after import would silently
disagree with the kernels that were compiled before.
"""

#: Fixed-point sub-pixel precision of snapped vertex positions (GL requires
#: at least 4; llvmpipe uses 8).
SUBPIXEL_BITS = 8
SUBPIXEL_SCALE = 1 << SUBPIXEL_BITS

#: Edge length of a screen tile in pixels; tiles are the unit of parallel work.
TILE_SIZE = 64

#: Fragments per chunk in the span (vectorised) shading kernels: a row's
#: fragments are shaded this many at a time, each varying in a run of this
#: many floats of one scratch array.  A compile-time constant, so LLVM sees
#: the runs at fixed distances and vectorises the loops over them with no
#: run-time alias checks.
SPAN_CHUNK = 256

#: LLVM fast-math flags used by every kernel. ``nnan`` and ``ninf`` are left
#: out on purpose so NaN and infinity checks survive optimisation; ``reassoc``
#: is left out so results do not depend on how LLVM chose to vectorise a
#: reduction; ``contract`` (fusing a multiply and an add into an FMA) is left
#: out because Numba's JIT and the object code it writes to the disk cache
#: fuse differently: with it, a kernel compiled in this process and the same
#: kernel loaded from the cache in the next disagree in the last bit, and
#: frames would depend on whether the cache was warm (measured on the aurora).
FASTMATH = frozenset({"nsz", "arcp", "afn"})

#: The largest framebuffer side the library accepts (GL_MAX_VIEWPORT_DIMS of
#: llvmpipe is 16384).
MAX_FRAMEBUFFER_SIZE = 16384
