"""What ``softgl info`` and ``softgl cache-clear`` report and do, and the cache's state for
the first run's notice (:func:`kernels_cached`, :func:`compile_estimate`)."""

from __future__ import annotations

import os
import pathlib
import platform
import sys


def cache_dir() -> pathlib.Path | None:
    """Where Numba caches softgl's compiled kernels (NUMBA_CACHE_DIR, else next to the modules)."""
    from numba.core import config as nconfig

    if nconfig.CACHE_DIR:
        return pathlib.Path(nconfig.CACHE_DIR)
    return None


def _package_dir() -> pathlib.Path:
    return pathlib.Path(__file__).resolve().parent


def cached_files() -> list[pathlib.Path]:
    """softgl's kernel cache files (``*.nbi`` index and ``*.nbc`` code)."""
    from ._cache import cache_files_in

    root = cache_dir()
    files = []
    if root is None:
        for d in _package_dir().rglob("__pycache__"):
            files += [p for p in d.iterdir() if p.suffix in (".nbi", ".nbc")]
        return sorted(files)
    return cache_files_in(root)


#: The estimate of a first run's compile time until one has been measured here.
DEFAULT_COMPILE_SECONDS = 30.0
_RECORD_NAME = "softgl-compile-seconds"


def kernels_cached() -> bool:
    """Whether the kernel cache holds the frame's kernels compiled from these sources.

    The sky kernel stands for them (the cold-cache helper compiles it first,
    :mod:`softgl.scenes.warm`).  With ``NUMBA_DISABLE_JIT=1`` nothing compiles: True.
    """
    from numba.core import config as nconfig

    if nconfig.DISABLE_JIT:
        return True
    from . import _jit  # noqa: F401  (an unusable cache folder is replaced first)
    from ._cache import has_fresh_entries
    from .shaders import aurora

    return has_fresh_entries(aurora._sky_fast)


def _record_path() -> pathlib.Path:
    root = cache_dir()
    return (root if root is not None else _package_dir() / "__pycache__") / _RECORD_NAME


def compile_estimate() -> float:
    """Seconds a cold cache takes to fill: the last measured here, else a default."""
    try:
        v = float(_record_path().read_text().strip())
        if 0.5 <= v <= 3600.0:
            return v
    except (OSError, ValueError):
        pass
    return DEFAULT_COMPILE_SECONDS


def record_compile_time(seconds: float) -> None:
    """Keep how long filling the cold cache took, for the next run's estimate (best effort)."""
    path = _record_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}")
        tmp.write_text(f"{seconds:.1f}\n")
        os.replace(tmp, path)
    except OSError:
        pass


def clear_cache() -> int:
    """Remove every kernel cache file of this softgl (and nothing else); return how many."""
    n = 0
    for p in cached_files():
        try:
            p.unlink()
            n += 1
        except FileNotFoundError:
            pass
    return n


def info_lines() -> list[str]:
    import numba
    import numpy

    from . import __version__

    lines = [
        f"softgl {__version__} ({_package_dir()})",
        f"python {platform.python_version()} on {platform.system()} {platform.machine()}",
        f"numpy {numpy.__version__}, numba {numba.__version__}",
    ]
    try:
        import llvmlite.binding as llvm

        cpu = llvm.get_host_cpu_name()
        lines.append(f"cpu: {cpu}, {os.cpu_count()} logical cores")
    except Exception:  # pragma: no cover
        lines.append(f"cpu: {os.cpu_count()} logical cores")
    from numba.core import config as nconfig

    from . import VECTOR_WIDTH

    lines.append(f"vector width: {VECTOR_WIDTH}")
    lines.append(f"threads: {numba.get_num_threads()} (NUMBA_NUM_THREADS={nconfig.NUMBA_NUM_THREADS}, "
                 f"layer {nconfig.THREADING_LAYER})")
    from . import _jit  # noqa: F401  (an unusable cache folder is replaced first)

    root = cache_dir()
    files = cached_files()
    size = 0
    for p in files:
        try:
            size += p.stat().st_size
        except OSError:
            pass
    where = str(root) if root is not None else f"__pycache__ folders under {_package_dir()}"
    from ._cache import has_fresh_entries, package_key
    from .shaders import aurora

    if not files:
        state = "empty (cold)"
    elif has_fresh_entries(aurora._sky_fast):
        state = f"{len(files)} files, {size / 1e6:.1f} MB (warm)"
    else:
        state = f"{len(files)} files, {size / 1e6:.1f} MB (stale: other sources; recompiles)"
    lines.append(f"JIT cache: {where}: {state}")
    lines.append("  each kernel keyed on its module and the softgl modules that module imports; "
                 f"sources digest {package_key()}")
    lines.append("  set SOFTGL_CACHE_DIR or NUMBA_CACHE_DIR to move it; 'softgl warmup' fills it")
    try:
        import moderngl  # noqa: F401

        from .reference import GLUnavailable, open_reference

        try:
            ref = open_reference()
            lines.append(f"GL reference: {ref.renderer} ({ref.ctx.info['GL_VERSION']})")
            ref.release()
        except GLUnavailable as exc:
            lines.append(f"GL reference: unavailable ({exc})")
    except ImportError:
        lines.append("GL reference: moderngl not installed (pip install 'softgl[gl]')")
    try:
        import imageio_ffmpeg

        lines.append(f"video: imageio-ffmpeg {imageio_ffmpeg.__version__} (MP4 export available)")
    except ImportError:  # pragma: no cover
        lines.append("video: imageio-ffmpeg not installed (no MP4 export)")
    lines.append(f"executable: {sys.executable}")
    return lines
