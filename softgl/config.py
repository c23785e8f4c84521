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

#: LLVM fast-math flags used by every kernel: ``nsz`` (the sign of a zero
#: may be ignored) and nothing else.  ``nnan`` and ``ninf`` would let
#: optimisation remove NaN and infinity checks; ``reassoc`` would make results
#: depend on how LLVM vectorised a reduction; ``contract`` (fusing a multiply
#: and an add into an FMA) makes Numba's JIT and the object code it writes to
#: the disk cache disagree in the last bit (kernels that want an FMA ask for
#: one with ``softgl.glsl.fastmath.fma``); ``arcp`` and ``afn`` let LLVM turn
#: a vector loop's divisions and square roots into reciprocal estimates that
#: the scalar remainder of the same loop does not use, so a pixel's value
#: would depend on where in its span it fell, on the SIMD width and on which
#: other pixels were shaded with it.  Without them every lane computes plain
#: IEEE float32: frames are identical with 256- and 512-bit vectors, and a
#: pixel shaded alone equals the same pixel shaded in a span (measured cost
#: of dropping them: within the run-to-run noise of ``softgl bench``).
FASTMATH = frozenset({"nsz"})

#: The largest framebuffer side the library accepts (GL_MAX_VIEWPORT_DIMS of
#: llvmpipe is 16384).
MAX_FRAMEBUFFER_SIZE = 16384

#: Scene times beyond this many seconds (11.6 days) lose the float32
#: precision the shaders' phases need, and leave the range of their inline
#: sin and cos: the scene refuses them.
MAX_TIME = 1.0e6
