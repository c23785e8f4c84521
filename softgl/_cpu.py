"""The SIMD width the kernels are compiled for, chosen at import for this CPU.

LLVM compiles for the host CPU, but on CPUs with AVX-512 it prefers
256-bit vectors unless told otherwise (``prefer-256-bit``).  softgl's
vectorised kernels (the aurora's ray march above all) run about 1.5x
faster with 512-bit vectors on such CPUs, so when the CPU has AVX-512F
softgl sets ``NUMBA_CPU_FEATURES`` to the host's features with
``-prefer-256-bit`` before Numba is imported.

Control it with ``SOFTGL_VECTOR_WIDTH``:

* ``auto`` (default): 512 where the CPU has AVX-512F, else the default;
* ``256``: leave LLVM's default;
* ``512``: as ``auto``; ignored (with the default) on CPUs without AVX-512F.

Nothing is changed when ``NUMBA_CPU_FEATURES`` is already set, or when
Numba was imported before softgl (its configuration is read once); the
chosen width is :data:`softgl.VECTOR_WIDTH` and ``softgl info`` shows it.
The on-disk kernel cache is keyed on these features, so each width keeps
its own compiled kernels.
"""

import os
import sys


def choose_vector_width() -> str:
    """Set NUMBA_CPU_FEATURES if it helps; return a description of the choice."""
    want = os.environ.get("SOFTGL_VECTOR_WIDTH", "auto").strip().lower()
    if os.environ.get("NUMBA_CPU_FEATURES"):
        return "as NUMBA_CPU_FEATURES sets it"
    if want == "256":
        return "256-bit (SOFTGL_VECTOR_WIDTH=256)"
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
