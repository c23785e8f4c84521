"""The SIMD width is chosen once per process, the same way in every process."""

import os
import subprocess
import sys

import llvmlite.binding as llvm
import pytest

import softgl


def _width_in_fresh_process(**env):
    full = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CPU_FEATURES", "SOFTGL_VECTOR_WIDTH")}
    full.update(env)
    out = subprocess.run([sys.executable, "-c", "import softgl; print(softgl.VECTOR_WIDTH)"],
                         env=full, capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_the_test_process_renders_with_the_width_a_fresh_process_picks():
    # Tests compare frames across processes: both sides must use one width.
    if softgl.VECTOR_WIDTH.startswith("as NUMBA_CPU_FEATURES") or os.environ.get("SOFTGL_VECTOR_WIDTH"):
        pytest.skip("the width is set from outside")
    assert softgl.VECTOR_WIDTH == _width_in_fresh_process()


def test_auto_uses_512_bit_vectors_exactly_on_avx512_cpus():
    auto = _width_in_fresh_process(SOFTGL_VECTOR_WIDTH="auto")
    if llvm.get_host_cpu_features().get("avx512f", False):
        assert auto.startswith("512-bit")
    else:
        assert "no AVX-512" in auto
    assert _width_in_fresh_process(SOFTGL_VECTOR_WIDTH="256").startswith("LLVM's default")
    assert "is not auto, 256 or 512" in _width_in_fresh_process(SOFTGL_VECTOR_WIDTH="1024")
