"""An edit anywhere in the package reaches every cached kernel (softgl/_cache.py).

Numba alone stamps a kernel's cache entry with its own file only: a caller
whose callee lives in another, edited file would load its stale machine
code.  The test copies the package, adds a caller and a callee in two
files, fills a fresh cache, edits only the callee and checks the caller.
"""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "softgl"

CALLEE = '''from ._jit import kernel


@kernel
def value():
    return {value}
'''

CALLER = '''from ._jit import kernel
from ._probe_callee import value


@kernel
def call():
    return value() + 0.5
'''

PROBE = """
import sys
import softgl._probe_caller as m
from softgl._cache import has_fresh_entries
assert m.__file__.startswith(sys.argv[1]), m.__file__
fresh = has_fresh_entries(m.call)
print(int(fresh), m.call(), m.call.stats.cache_hits.get(m.call.signatures[0], 0) if m.call.signatures else 0)
"""


def _run(root, cache):
    env = dict(os.environ, PYTHONPATH=str(root), NUMBA_CACHE_DIR=str(cache),
               SOFTGL_WARM_HELPER="0")
    r = subprocess.run([sys.executable, "-c", PROBE, str(root)], env=env, cwd=root, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    fresh, result, hits = r.stdout.split()
    return bool(int(fresh)), float(result), int(hits)


@pytest.fixture()
def package_copy(tmp_path):
    root = tmp_path / "src"
    shutil.copytree(PACKAGE, root / "softgl", ignore=shutil.ignore_patterns("__pycache__"))
    (root / "softgl" / "_probe_caller.py").write_text(CALLER)
    return root


def test_edit_to_a_callee_file_recompiles_its_caller(package_copy, tmp_path):
    cache = tmp_path / "cache"
    callee = package_copy / "softgl" / "_probe_callee.py"
    callee.write_text(CALLEE.format(value="1.0"))
    assert _run(package_copy, cache) == (False, 1.5, 0)   # compiled and saved
    assert _run(package_copy, cache) == (True, 1.5, 1)    # loaded from the cache
    callee.write_text(CALLEE.format(value="2.25"))        # the caller's file is untouched
    assert _run(package_copy, cache)[:2] == (False, 2.75)  # stale: recompiled
    assert _run(package_copy, cache) == (True, 2.75, 1)   # and cached again


def test_key_follows_sources_and_boundscheck(package_copy, tmp_path):
    code = "import softgl._cache as c; print(c.package_key(), c.__file__)"

    def key(**env):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=dict(os.environ, PYTHONPATH=str(package_copy), **env),
                           cwd=package_copy, timeout=120)
        assert r.returncode == 0, r.stderr
        digest, where = r.stdout.split()
        assert where.startswith(str(package_copy)), where
        return digest

    k0 = key(NUMBA_BOUNDSCHECK="0")
    assert key(NUMBA_BOUNDSCHECK="0") == k0
    assert key(NUMBA_BOUNDSCHECK="1") != k0
    cfg = package_copy / "softgl" / "config.py"
    cfg.write_text(cfg.read_text() + "\n# edited\n")
    assert key(NUMBA_BOUNDSCHECK="0") != k0


def test_package_kernels_carry_the_key():
    from softgl import glsl
    from softgl._cache import package_key

    stamp = glsl.fract._cache._cache_file._source_stamp
    assert isinstance(stamp, tuple) and stamp[-1] == package_key()
