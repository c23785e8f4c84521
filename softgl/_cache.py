"""The on-disk kernel cache, keyed on the whole package's sources.

Numba stamps each cache index with the modification time and size of the
one file that defines the kernel.  A kernel that calls (or inlines) a kernel
of *another* file keeps its cached machine code when only that other file
changes, and so does every kernel when only :mod:`softgl.config` (the
fast-math flags) changes: after an edit, a ``git pull`` into an editable
install or a partial upgrade, a cached frame could run yesterday's shader.

softgl adds :func:`package_key` to every cached kernel's stamp: a digest of
the bytes of every ``.py`` file of the package, Numba's version and the
compile switches a cache entry does not record (``NUMBA_BOUNDSCHECK``).  Any
change to any of them makes every softgl index stale, and Numba recompiles
and overwrites the entries in place (the data files are numbered per
index, so the cache does not grow).  Where the cache lives is unchanged
(``NUMBA_CACHE_DIR``, else ``__pycache__`` next to each module).

The hook sets one private attribute of Numba's per-function cache object
(``Dispatcher._cache._cache_file._source_stamp``, checked with Numba 0.68).
Where a Numba version lays that out differently the hook does nothing, and
Numba's own stamp applies; ``tests/test_cache_key.py`` then fails, and it
also checks that an edit to a callee's file reaches its caller through a
warm cache.
"""

from __future__ import annotations

import functools
import hashlib
import pathlib

_PACKAGE = pathlib.Path(__file__).resolve().parent


@functools.lru_cache(maxsize=None)
def package_key() -> str:
    """A hex digest of softgl's sources and the compile switches that change kernels."""
    import numba
    from numba.core import config as nconfig

    h = hashlib.sha256()
    h.update(f"numba {numba.__version__} boundscheck {nconfig.BOUNDSCHECK}\0".encode())
    for path in sorted(_PACKAGE.rglob("*.py")):
        h.update(path.relative_to(_PACKAGE).as_posix().encode() + b"\0")
        try:
            h.update(path.read_bytes())
        except OSError:  # pragma: no cover - unreadable source: key on its name only
            pass
        h.update(b"\0")
    return h.hexdigest()[:32]


def keyed(dispatcher):
    """Add :func:`package_key` to the cache stamp of a cached Numba dispatcher; return it."""
    cache_file = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
    if cache_file is not None and hasattr(cache_file, "_source_stamp"):
        cache_file._source_stamp = (cache_file._source_stamp, package_key())
    return dispatcher


def has_fresh_entries(dispatcher) -> bool:
    """Whether the disk cache holds entries of ``dispatcher`` compiled from these sources."""
    cache_file = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
    try:
        return bool(cache_file._load_index())
    except Exception:   # another Numba layout, or an unreadable index: treat as empty
        return False
