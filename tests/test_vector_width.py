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


_FRAME = ("import sys, numpy as np; from softgl.scenes import ColdPlace; "
          "from softgl.scenes.pipeline import Renderer; "
          "r = Renderer(ColdPlace(width=80, height=45, terrain_resolution=48, water_resolution=12)); "
          "sys.stdout.buffer.write(b''.join(r.render(t).tobytes() for t in (0.4, 2.2)))")


def test_frames_are_bit_identical_with_256_and_512_bit_vectors():
    if not llvm.get_host_cpu_features().get("avx512f", False):
        pytest.skip("needs an AVX-512 CPU to compare the two widths")
    outs = []
    for width in ("256", "512"):
        env = {k: v for k, v in os.environ.items() if k != "NUMBA_CPU_FEATURES"}
        env["SOFTGL_VECTOR_WIDTH"] = width   # (the kernel cache keys on the CPU features)
        outs.append(subprocess.run([sys.executable, "-c", _FRAME], env=env, capture_output=True,
                                   check=True).stdout)
    assert len(outs[0]) == 2 * 80 * 45 * 4 * 4
    assert outs[0] == outs[1]


def _import_warnings(code, **env):
    full = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CPU_FEATURES", "SOFTGL_VECTOR_WIDTH")}
    full.update(env)
    return subprocess.run([sys.executable, "-W", "always", "-c", code], env=full,
                          capture_output=True, text=True, check=True).stderr


def test_importing_numba_first_warns_where_it_costs_the_wider_vectors():
    late = _import_warnings("import numba, softgl")
    if llvm.get_host_cpu_features().get("avx512f", False):
        assert "numba was imported before softgl" in late
    else:
        assert "numba was imported before softgl" not in late
    assert "numba was imported before softgl" not in _import_warnings("import softgl, numba")
    assert "numba was imported before softgl" not in _import_warnings(
        "import numba, softgl", SOFTGL_VECTOR_WIDTH="256")
