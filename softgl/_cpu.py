"""The SIMD width of the kernels: LLVM's default, or 512-bit vectors on request.

LLVM compiles for the host CPU, but on CPUs with AVX-512 it prefers
256-bit vectors (``prefer-256-bit``).  softgl's vectorised kernels (the
aurora's ray march above all) run about 1.5x faster with 512-bit vectors on
such CPUs, but the bits of a frame then differ slightly: a vector lane and
the scalar remainder of a loop may round a fused multiply-add apart, and
which pixels fall in which depends on the width.  Frames must be
bit-identical across processes (a distributed animation mixes frames from
many), so the default stays LLVM's choice for the CPU, and 512 bits is an
opt-in for a whole deployment:

* ``SOFTGL_VECTOR_WIDTH=auto`` (default) or ``256``: LLVM's default for the
  host CPU (AVX2 or AVX-512 instructions, 256-bit vectors);
* ``SOFTGL_VECTOR_WIDTH=512``: on CPUs with AVX-512F, softgl sets
  ``NUMBA_CPU_FEATURES`` to the host's features with ``-prefer-256-bit``
  before Numba is imported (set it in every process that renders frames
  that will be compared or combined).

Nothing is changed when ``NUMBA_CPU_FEATURES`` is already set, or when
Numba was imported before softgl (its configuration is read once).  The
choice is :data:`softgl.VECTOR_WIDTH`; ``softgl info`` shows it.  The
on-disk kernel cache is keyed on the features, so each width keeps its own
compiled kernels.
"""

import os
import sys


def choose_vector_width() -> str:
    """Set NUMBA_CPU_FEATURES if it helps; return a description of the choice."""
    want = os.environ.get("SOFTGL_VECTOR_WIDTH", "auto").strip().lower()
    if os.environ.get("NUMBA_CPU_FEATURES"):
        return "as NUMBA_CPU_FEATURES sets it"
    if want in ("auto", "256", ""):
        return "LLVM's default for this CPU"
    if want != "512":
        return f"LLVM's default (SOFTGL_VECTOR_WIDTH={want!r} is not auto, 256 or 512)"
    if "numba" in sys.modules:
        return "LLVM's default (numba was imported before softgl)"
    try:
        import llvmlite.binding as llvm

        features = llvm.get_host_cpu_features()
    except Exception:  # pragma: no cover - llvmlite without host introspection
        return "LLVM's default"
    if not features.get("avx512f", False):
        return "LLVM's default (no AVX-512)"
    os.environ["NUMBA_CPU_FEATURES"] = features.flatten() + ",-prefer-256-bit"
    return "512-bit (AVX-512F, prefer-256-bit off)"
