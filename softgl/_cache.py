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
import os
import pathlib
import tempfile
import warnings

_PACKAGE = pathlib.Path(__file__).resolve().parent


class CacheWarning(UserWarning):
    """The kernel cache was repaired or moved; the run goes on."""


def _warn(message):
    warnings.warn(message, CacheWarning, stacklevel=3)


def _usable(path) -> str | None:
    """None if ``path`` can hold cache files, else why not (one line)."""
    try:
        os.makedirs(path, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".softgl-probe-", dir=path)
        try:
            os.write(fd, b"\0" * 65536)   # room for a kernel or two
            os.fsync(fd)
        finally:
            os.close(fd)
            os.unlink(probe)
        return None
    except OSError as exc:
        return exc.strerror or str(exc)


def fallback_dir() -> str:
    """A per-user cache folder under the system's temporary directory."""
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    return os.path.join(tempfile.gettempdir(), f"softgl-kernels-{uid}")


def ensure_usable_cache_dir():
    """If ``NUMBA_CACHE_DIR`` cannot be written, move the cache to a temporary folder, with a warning.

    Numba itself would fall back to ``__pycache__`` inside the installed
    package (or fail the render on a full disk); softgl never writes there
    when a cache folder was asked for.  Call before any kernel is defined.
    """
    from numba.core import config as nconfig

    wanted = nconfig.CACHE_DIR
    if not wanted:
        return None
    why = _usable(wanted)
    if why is None:
        return None
    alt = fallback_dir()
    if _usable(alt) is not None:
        alt = tempfile.mkdtemp(prefix="softgl-kernels-")
    nconfig.CACHE_DIR = alt
    os.environ["NUMBA_CACHE_DIR"] = alt   # and for the processes this one starts
    _warn(f"the kernel cache {wanted} is unusable ({why}); using {alt} for this run")
    return alt


def _entry_files(cache_file):
    """The index and data files of one kernel's cache entry."""
    folder = pathlib.Path(cache_file._cache_path)
    index = cache_file._index_name
    base = index[:-len(".nbi")]
    try:
        return [p for p in folder.iterdir() if p.name == index or
                (p.name.startswith(base + ".") and p.name.endswith(".nbc"))]
    except OSError:
        return []


def _discard(cache_file, why):
    removed = 0
    for p in _entry_files(cache_file):
        try:
            p.unlink()
            removed += 1
        except OSError:
            pass
    _warn(f"discarded a corrupt kernel cache entry {cache_file._index_name} in "
          f"{cache_file._cache_path} ({why}); recompiling it")
    return removed


_moved = []   # the warning about a failed cache write is printed once per process


def _guard(dispatcher):
    """Make a cached dispatcher repair its entry instead of failing: see :func:`keyed`."""
    numba_cache = getattr(dispatcher, "_cache", None)
    cache_file = getattr(numba_cache, "_cache_file", None)
    if cache_file is None or getattr(numba_cache, "_softgl_guarded", False):
        return
    load, save = numba_cache.load_overload, numba_cache.save_overload

    def load_overload(sig, target_context):
        try:
            return load(sig, target_context)
        except Exception as exc:   # a truncated or garbled index or data file
            _discard(cache_file, f"{type(exc).__name__}: {str(exc).strip()[:80]}")
            return None

    def save_overload(sig, data):
        try:
            return save(sig, data)
        except OSError as exc:   # a full or read-only disk: the kernel still runs
            if not _moved:
                _moved.append(1)
                _warn(f"cannot write the kernel cache in {cache_file._cache_path} "
                      f"({exc.strerror or exc}); kernels are compiled in memory this run")
            numba_cache.disable()
        except Exception as exc:   # the index is corrupt: drop the entry, then save afresh
            _discard(cache_file, f"{type(exc).__name__}")
            try:
                return save(sig, data)
            except Exception:
                numba_cache.disable()

    numba_cache.load_overload = load_overload
    numba_cache.save_overload = save_overload
    numba_cache._softgl_guarded = True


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
    """Add :func:`package_key` to the cache stamp of a cached Numba dispatcher; return it.

    Also: a corrupt entry (truncated ``.nbi`` / ``.nbc``) is discarded with a
    :class:`CacheWarning` and recompiled, never raised; a cache write that
    fails (full disk) warns once and the kernel runs from memory; and with
    ``NUMBA_CACHE_DIR`` set, a kernel whose cache Numba placed anywhere else
    (the package's own ``__pycache__``) is not cached at all.
    """
    from numba.core import config as nconfig

    numba_cache = getattr(dispatcher, "_cache", None)
    cache_file = getattr(numba_cache, "_cache_file", None)
    if cache_file is not None and nconfig.CACHE_DIR:
        root = os.path.abspath(nconfig.CACHE_DIR)
        if not os.path.abspath(cache_file._cache_path).startswith(root + os.sep):
            from numba.core.caching import NullCache

            dispatcher._cache = NullCache()
            return dispatcher
    if cache_file is not None and hasattr(cache_file, "_source_stamp"):
        cache_file._source_stamp = (cache_file._source_stamp, package_key())
        _guard(dispatcher)
    return dispatcher


def package_folders() -> list[pathlib.Path]:
    """The folders of softgl's modules (the package and its subpackages)."""
    return sorted({p.parent for p in _PACKAGE.rglob("*.py") if "__pycache__" not in p.parts})


def cache_files_in(root) -> list[pathlib.Path]:
    """softgl's kernel cache files under a ``NUMBA_CACHE_DIR`` ``root``, and nothing else.

    Numba keeps the kernels of the modules in folder F in
    ``root/<name of F>_<sha1 of F's path>/``, named after the module
    (``MODULE.FUNCTION-LINE.pyXY.nbi``, ``... .N.nbc``, and ``.tmp.`` files
    of an interrupted write).
    """
    from numba.core.caching import _CacheLocator

    root = pathlib.Path(root)
    found = []
    for folder in package_folders():
        sub = root / _CacheLocator.get_suitable_cache_subpath(str(folder / "x.py"))
        modules = {p.stem for p in folder.glob("*.py")}
        try:
            names = list(sub.iterdir())
        except OSError:
            continue
        for p in names:
            stem = p.name.split(".", 1)[0]
            if stem in modules and (p.name.endswith((".nbi", ".nbc")) or ".nbi.tmp." in p.name
                                    or ".nbc.tmp." in p.name):
                found.append(p)
    return sorted(found)


def has_fresh_entries(dispatcher) -> bool:
    """Whether the disk cache holds entries of ``dispatcher`` compiled from these sources."""
    cache_file = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
    try:
        return bool(cache_file._load_index())
    except Exception:   # another Numba layout, or an unreadable index: treat as empty
        return False
