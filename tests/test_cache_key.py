"""An edit reaches every cached kernel that can see it, and no other (softgl/_cache.py).

Numba alone stamps a kernel's cache entry with its own file only: a caller
whose callee lives in another, edited file would load its stale machine
code.  The tests copy the package, add a caller and a callee in two files,
fill a fresh cache, edit only the callee and check the caller; and edit a
file the caller does not import and check that the caller stays cached.
"""

import ast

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


def test_edit_to_a_file_the_kernel_does_not_import_keeps_it_cached(package_copy, tmp_path):
    cache = tmp_path / "cache"
    (package_copy / "softgl" / "_probe_callee.py").write_text(CALLEE.format(value="1.0"))
    assert _run(package_copy, cache) == (False, 1.5, 0)
    passes = package_copy / "softgl" / "scenes" / "passes.py"   # imports kernels; none imports it
    passes.write_text(passes.read_text() + "\n# edited\n")
    assert _run(package_copy, cache) == (True, 1.5, 1)
    cfg = package_copy / "softgl" / "config.py"                  # imported by every kernel module
    cfg.write_text(cfg.read_text() + "\n# edited\n")
    assert _run(package_copy, cache)[:2] == (False, 1.5)


def test_key_follows_sources_and_boundscheck(package_copy, tmp_path):
    code = ("import softgl._cache as c; print(c.module_key(c._PACKAGE / 'shaders' / 'aurora.py'), "
            "c.__file__)")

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
    k1 = key(NUMBA_BOUNDSCHECK="0")
    assert k1 != k0
    noise = package_copy / "softgl" / "glsl" / "trig.py"          # aurora imports softgl.glsl
    noise.write_text(noise.read_text() + "\n# edited\n")
    k2 = key(NUMBA_BOUNDSCHECK="0")
    assert k2 != k1
    cli = package_copy / "softgl" / "cli.py"                      # aurora does not import the CLI
    cli.write_text(cli.read_text() + "\n# edited\n")
    assert key(NUMBA_BOUNDSCHECK="0") == k2


def test_package_kernels_carry_the_key():
    from softgl import glsl
    from softgl._cache import module_key
    from softgl.shaders import aurora

    for k in (glsl.fract, aurora._sky_fast):
        stamp = k._cache._cache_file._source_stamp
        assert isinstance(stamp, tuple) and stamp[-1] == module_key(k.py_func.__code__.co_filename)


def test_imports_found_anywhere_in_a_file():
    from softgl._cache import _PACKAGE, module_files

    files = {p.relative_to(_PACKAGE).as_posix() for p in module_files(_PACKAGE / "shaders" / "terrain.py")}
    # direct, relative (one and two levels), through a package's __init__, and config via _jit
    assert {"shaders/terrain.py", "_jit.py", "config.py", "glsl/common.py", "raster/tile.py",
            "raster/__init__.py", "texture.py", "__init__.py"} <= files
    assert not any(f.startswith(("scenes/", "cli")) for f in files)


_DECORATORS = ("kernel", "parallel_kernel", "exact_kernel")


def _names_a_decorator(node):
    """``kernel``, ``kernel(...)``, ``kernel(...)(f)`` or ``kernel(f)``."""
    while isinstance(node, ast.Call):
        node = node.func
    return isinstance(node, ast.Name) and node.id in _DECORATORS


def _nested_kernel_definitions(path):
    """Cached kernels made inside a function or class body of ``path`` (file:line each)."""
    found = []
    for outer in ast.walk(ast.parse(path.read_text())):
        if not isinstance(outer, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            continue
        for stmt in outer.body:
            for node in ast.walk(stmt):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and \
                        any(map(_names_a_decorator, node.decorator_list)):
                    found.append(f"{path.name}:{node.lineno}")
                elif isinstance(node, ast.Call) and _names_a_decorator(node):
                    found.append(f"{path.name}:{node.lineno}")
    return sorted(set(found))


def test_the_nested_kernel_check_finds_closures(tmp_path):
    f = tmp_path / "m.py"
    f.write_text(
        '@kernel(inline="always")\n'
        "def top(x):\n"
        "    return x\n"
        "\n"
        "def factory(g):\n"
        "    @kernel\n"
        "    def inner(x):\n"
        "        return g(x)\n"
        "    return inner, exact_kernel(lambda y: y)\n")
    assert _nested_kernel_definitions(f) == ["m.py:7", "m.py:9"]


def test_cached_kernels_are_defined_at_module_level():
    """A closure could reach code its module does not import; the key would not see it."""
    nested = [hit for p in sorted(PACKAGE.rglob("*.py")) for hit in _nested_kernel_definitions(p)]
    assert nested == []
