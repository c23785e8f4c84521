"""Shared test fixtures: hypothesis profiles and the llvmpipe reference.

Tests marked ``gl`` use the ``gl`` fixture, a headless Mesa llvmpipe context.
Where none can be opened they are skipped with the reason, unless the
environment sets ``SOFTGL_REQUIRE_GL=1`` (CI does), which turns the skip
into a failure so the GL comparisons can never silently stop running.
"""

import os
import signal

import softgl  # noqa: F401  (first: it picks the SIMD width before anything imports Numba)

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

# Kernels compile on their first example, so no per-example deadline.
settings.register_profile("dev", max_examples=60, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("ci", max_examples=150, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("lots", max_examples=5000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))

# A run started in the background by a non-interactive shell inherits SIGINT ignored
# (POSIX), and so would every process it starts; the tests of Ctrl-C need Python's handler.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def _require_gl() -> bool:
    return os.environ.get("SOFTGL_REQUIRE_GL", "") not in ("", "0")


@pytest.fixture(scope="session")
def gl():
    """A :class:`softgl.reference.GLReference` on Mesa llvmpipe."""
    from softgl.reference import GLUnavailable, open_reference

    try:
        ref = open_reference()
    except GLUnavailable as exc:
        if _require_gl():
            pytest.fail(f"SOFTGL_REQUIRE_GL=1 but no GL reference: {exc}")
        pytest.skip(f"no GL reference: {exc}")
    if "llvmpipe" not in ref.renderer.lower() and _require_gl():
        pytest.fail(f"expected Mesa llvmpipe, got {ref.renderer!r}")
    yield ref
    ref.release()


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


def image_report(name, ours, ref):
    """Mean and max absolute error and PSNR of two float images, printed."""
    diff = np.abs(np.asarray(ours, np.float64) - np.asarray(ref, np.float64))
    mae = float(diff.mean())
    mse = float((diff ** 2).mean())
    psnr = float("inf") if mse == 0 else 10.0 * np.log10(1.0 / mse)
    print(f"{name}: mean abs err {mae:.3e}, max abs err {diff.max():.3e}, PSNR {psnr:.1f} dB")
    return mae, float(diff.max()), psnr
