"""The decorator flavours used by every kernel, defined once.

* ``kernel``: a module-level, fixed-purpose function compiled in nopython
  mode and cached on disk.  Scalar GLSL built-ins and per-pixel shading
  terms use it; they are callable from Python and from other kernels.
* ``parallel_kernel``: the same with ``parallel=True`` for the one loop
  owner of a pass (``prange`` over tiles or rows).

Both use ``error_model='numpy'`` (a division by zero gives inf/NaN as in
GLSL, not a Python exception, and divisions need no extra branch) and the
fast-math set of :mod:`softgl.config`.  No other module spells out
``fastmath=`` or ``cache=``; ``tests/test_jit_hygiene.py`` checks that.

The on-disk cache lives in ``NUMBA_CACHE_DIR`` when it is set, else in
``__pycache__`` next to each module; it is keyed on the CPU, so a cache
copied to another machine recompiles, and on the source of the kernel's
module and of every softgl module it imports (:mod:`softgl._cache`), so an
edit recompiles exactly the kernels that can see it.
"""

from numba import njit

from . import config
from ._cache import ensure_usable_cache_dir, keyed

# Before any kernel is defined: an unusable NUMBA_CACHE_DIR moves to a
# temporary folder (with a warning) instead of into the package.
ensure_usable_cache_dir()

_COMMON = dict(cache=True, nogil=True, error_model="numpy", fastmath=set(config.FASTMATH))


def _cached(opts, fn):
    def decorate(f):
        return keyed(njit(**opts)(f))

    return decorate if fn is None else decorate(fn)


def kernel(fn=None, **overrides):
    """``@kernel`` or ``@kernel(inline="always")``: a cached nopython function."""
    return _cached(dict(_COMMON, **overrides), fn)


def parallel_kernel(fn=None, **overrides):
    """Like :func:`kernel` with ``parallel=True``: the loop owner of a pass."""
    return _cached(dict(_COMMON, parallel=True, **overrides), fn)


def exact_kernel(fn=None, **overrides):
    """A cached nopython function with no fast-math at all.

    For code whose result must be reproducible to the bit against another
    implementation (integer hashes, fixed-point setup, reference twins).
    """
    return _cached(dict(_COMMON, fastmath=False, **overrides), fn)


def shader_kernel(fn=None, *, exact=False, **overrides):
    """A nopython function that takes a user's shader function as an argument.

    Not cached on disk: Numba compiles such a kernel anew for every
    function object in every process, so a cache entry could never be
    loaded again and would only grow the cache.  ``exact=True`` turns
    fast-math off as :func:`exact_kernel` does.
    """
    opts = dict(_COMMON, cache=False, **overrides)
    if exact:
        opts["fastmath"] = False
    if fn is None:
        return njit(**opts)
    return njit(**opts)(fn)


#: What a function compiled by Numba without options of its own gets when it
#: is first called from Python (Numba's defaults).  A function compiled
#: while another is compiling inherits these two from its caller instead.
_USER_DEFAULTS = dict(error_model="python", fastmath=False)


def user_call_kernel(fn):
    """The frame through which a shader kernel calls a user's function.

    A jitted function that sets no ``error_model`` or ``fastmath`` of its
    own takes them from whatever is being compiled when Numba first
    compiles it for a signature.  Were a user's fragment first compiled
    while :func:`shader_kernel` code is (``error_model='numpy'``, softgl's
    fast-math set), ``1 // 0`` in it would give 0 where called from Python
    it raises ``ZeroDivisionError``.  Calling it through this function,
    compiled with Numba's defaults for both, gives the user's function the
    flags it has when called from Python, whichever compiles it first;
    options the user did set are never inherited, so they are kept too.

    Keep the frame to the call (and conversions of what it returns): any
    division in it would run under Python's error model.  It is never
    inlined into its caller (its flags would be lost with it).  Not cached,
    like :func:`shader_kernel`.
    """
    return njit(**dict(_COMMON, cache=False, inline="never", **_USER_DEFAULTS))(fn)
