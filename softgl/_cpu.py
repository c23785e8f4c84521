"""The SIMD width of the kernels, chosen at import for the CPU softgl runs on.

LLVM compiles for the host CPU, but on CPUs with AVX-512 it prefers
256-bit vectors (``prefer-256-bit``, a guard against the clock drop of
early AVX-512 parts).  softgl's vectorised kernels are arithmetic-bound
(the aurora's ray march above all), and on such CPUs they run faster with
512-bit vectors (the sky most; the measurement is in benchmarks/README.md).
So:

* ``SOFTGL_VECTOR_WIDTH=auto`` (the default): 512-bit vectors on CPUs with
  AVX-512F (softgl sets ``NUMBA_CPU_FEATURES`` to the host's features with
  ``-prefer-256-bit`` before Numba is imported), LLVM's default elsewhere;
* ``SOFTGL_VECTOR_WIDTH=256``: LLVM's default for the host CPU;
* ``SOFTGL_VECTOR_WIDTH=512``: the same as ``auto``, spelled out.

The choice changes speed, not pixels: kernels compile with no fast-math
flag that lets a vector lane round differently from a scalar one
(:data:`softgl.config.FASTMATH`), so frames are bit-identical with 256- and
512-bit vectors (``tests/test_vector_width.py`` renders both and compares).

Nothing is changed when ``NUMBA_CPU_FEATURES`` is already set, or when
Numba was imported before softgl (its configuration is read once; on an
AVX-512 CPU that case warns, since it silently costs speed).  The
choice is :data:`softgl.VECTOR_WIDTH`; ``softgl info`` shows it.  The
on-disk kernel cache is keyed on the features, so each width keeps its own
compiled kernels.
"""

import os
import sys
import warnings


def choose_vector_width() -> str:
    """Set NUMBA_CPU_FEATURES if it helps; return a description of the choice."""
    want = os.environ.get("SOFTGL_VECTOR_WIDTH", "auto").strip().lower() or "auto"
    if os.environ.get("NUMBA_CPU_FEATURES"):
        return "as NUMBA_CPU_FEATURES sets it"
    if want == "256":
        return "LLVM's default for this CPU (SOFTGL_VECTOR_WIDTH=256)"
    if want not in ("auto", "512"):
        return f"LLVM's default (SOFTGL_VECTOR_WIDTH={want!r} is not auto, 256 or 512)"
    try:
        import llvmlite.binding as llvm

        features = llvm.get_host_cpu_features()
    except Exception:  # pragma: no cover - llvmlite without host introspection
        return "LLVM's default"
    if not features.get("avx512f", False):
        return "LLVM's default (no AVX-512)"
    if "numba" in sys.modules:
        warnings.warn(
            "numba was imported before softgl, so softgl's kernels use LLVM's default 256-bit "
            "vectors on this AVX-512 CPU (same pixels, about 1.5x slower on the sky): import "
            "softgl first, or set SOFTGL_VECTOR_WIDTH=256 to choose that width and silence this",
            RuntimeWarning, stacklevel=2)
        return "LLVM's default (numba was imported before softgl)"
    os.environ["NUMBA_CPU_FEATURES"] = features.flatten() + ",-prefer-256-bit"
    return "512-bit (AVX-512F, prefer-256-bit off)"
