"""A kernel cache that repairs itself: corrupt entries, cache-clear, info, unusable folders.

Each test runs a small probe in a child process (one scalar kernel, so
compiling it takes a second) against a cache folder of its own; the
unusable-folder test runs a copy of the package, so that a write into the
package's ``__pycache__`` would be seen.
"""

import io
import os
import pathlib
import pickle
import shutil
import subprocess
import sys

import pytest

from .common import ROOT

PROBE = "import numpy as np, softgl.glsl as g; print(float(g.fract(np.float32(2.75))))"


def _run(args, cache, root=ROOT, code=None):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), SOFTGL_WARM_HELPER="0",
               PYTHONPATH=str(root))
    cmd = [sys.executable, "-c", code] if code else [sys.executable, "-m", "softgl", *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=root, timeout=300)


def _files(cache):
    return sorted(p for p in pathlib.Path(cache).rglob("*") if p.suffix in (".nbi", ".nbc"))


@pytest.mark.parametrize("damage", ["truncate nbc", "garble nbi", "empty both"])
def test_a_corrupt_entry_is_discarded_and_recompiled_with_a_warning(tmp_path, damage):
    cache = tmp_path / "cache"
    r = _run(None, cache, code=PROBE)
    assert r.returncode == 0 and r.stdout.strip() == "0.75", r.stderr
    files = _files(cache)
    assert any(p.suffix == ".nbc" for p in files) and any(p.suffix == ".nbi" for p in files)
    for p in files:
        data = p.read_bytes()
        if damage == "truncate nbc" and p.suffix == ".nbc":
            p.write_bytes(data[: len(data) // 3])
        elif damage == "garble nbi" and p.suffix == ".nbi":
            f = io.BytesIO(data)
            pickle.load(f)                        # Numba's version stays readable,
            p.write_bytes(data[: f.tell()] + b"\x00garbage" * 8)   # the entries do not
        elif damage == "empty both":
            p.write_bytes(b"")
    r = _run(None, cache, code=PROBE)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "0.75"
    assert "Traceback" not in r.stderr and "discarded a corrupt kernel cache entry" in r.stderr
    # Repaired: the next process loads the kernel from the cache without a word.
    r = _run(None, cache, code=PROBE + "; print(g.fract.stats.cache_hits.most_common(1)[0][1])")
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert r.stdout.split() == ["0.75", "1"]


def test_cache_clear_removes_all_of_softgls_files_and_only_those_and_info_counts_them(tmp_path):
    cache = tmp_path / "cache"
    assert _run(None, cache, code=PROBE).returncode == 0
    ours = _files(cache)
    assert ours
    assert not any("softgl" in str(p.relative_to(cache)) for p in ours)   # what the old count missed
    # Another project's kernels and a file of the user's in the same folder.
    foreign = [cache / "mylib_0123456789abcdef" / "model-step-12.py311.nbi",
               cache / "mylib_0123456789abcdef" / "model-step-12.py311.1.nbc",
               cache / "notes.txt"]
    for p in foreign:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b"keep me")
    r = _run(["info"], cache)
    assert r.returncode == 0, r.stderr
    line = next(s for s in r.stdout.splitlines() if s.startswith("JIT cache"))
    assert f"{len(ours)} files" in line, line
    r = _run(["cache-clear"], cache)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"removed {len(ours)} cached kernel files"
    assert _files(cache) == sorted(p for p in foreign if p.suffix in (".nbi", ".nbc"))
    assert all(p.read_bytes() == b"keep me" for p in foreign)
    assert "empty" in _run(["info"], cache).stdout


@pytest.fixture()
def package_copy(tmp_path):
    root = tmp_path / "src"
    shutil.copytree(pathlib.Path(ROOT) / "softgl", root / "softgl",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return root


def _package_cache_files(root):
    return [p for p in (root / "softgl").rglob("__pycache__/*") if p.suffix in (".nbi", ".nbc")]


@pytest.mark.parametrize("kind", ["under a file", "a file"])
def test_an_unusable_cache_folder_falls_back_to_a_temporary_one(tmp_path, package_copy, kind):
    blocker = tmp_path / "blocker"
    blocker.write_text("not a folder")
    cache = blocker / "cache" if kind == "under a file" else blocker
    r = _run(None, cache, root=package_copy,
             code=PROBE + "; from numba.core import config; print(config.CACHE_DIR)")
    assert r.returncode == 0, r.stderr
    value, where = r.stdout.split()
    assert value == "0.75"
    assert "Traceback" not in r.stderr and f"the kernel cache {cache} is unusable" in r.stderr
    assert where != str(cache) and os.path.isdir(where)
    assert _package_cache_files(package_copy) == []      # nothing written into the package
    # The command line says it in one line.
    r = _run(["info"], cache, root=package_copy)
    assert r.returncode == 0, r.stderr
    warnings = [s for s in r.stderr.splitlines() if s.strip()]
    assert len(warnings) == 1 and warnings[0].startswith("softgl: warning: the kernel cache"), r.stderr
    assert _package_cache_files(package_copy) == []
