"""A frame is the same bits whether its kernels were just compiled or loaded from the disk cache.

Numba's JIT and the object code it writes to the cache may make different
instruction choices where fast-math allows them (fusing multiply-adds, for
one, which softgl therefore does not allow); this renders one small frame
in a process with an empty cache (compiling every kernel) and again in a
second process that loads them, and compares the float data bit for bit.
"""

import os
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CODE = ("import sys, numpy as np; from softgl.scenes import ColdPlace; "
        "from softgl.scenes.pipeline import Renderer; "
        "s = ColdPlace(width=64, height=36, terrain_resolution=32, water_resolution=8); "
        "np.save(sys.argv[1], Renderer(s).render(1.25))")


def test_cold_and_warm_cache_render_the_same_bits(tmp_path):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (ROOT, env.get("PYTHONPATH")) if p)
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")
    for name in ("cold", "warm"):
        r = subprocess.run([sys.executable, "-c", CODE, str(tmp_path / f"{name}.npy")], env=env,
                           capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, r.stderr
    cold, warm = np.load(tmp_path / "cold.npy"), np.load(tmp_path / "warm.npy")
    assert cold.tobytes() == warm.tobytes(), \
        f"{int((cold != warm).any(-1).sum())} pixels differ, by at most {np.abs(cold - warm).max():.3g}"
