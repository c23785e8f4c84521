"""The cold-cache helper: it fills the cache entries a frame looks up, and stays out of the way."""

import os
import subprocess
import sys

from softgl.scenes import warm

_FRAME_STATS = """
import softgl
from softgl.scenes import ColdPlace
from softgl.scenes.pipeline import Renderer
from softgl.shaders import aurora, snow, terrain, water
Renderer(ColdPlace(width=64, height=36, terrain_resolution=16, water_resolution=6)).render(0.5)
for d in (aurora._sky_fast, water._shade_water, terrain._shade_terrain, snow._snow_fast):
    print(d.py_func.__name__, sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values()))
"""


def test_the_helper_compiles_what_a_frame_then_loads(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CPU_FEATURES"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path)
    # (the helper must start no helper of its own: a Popen there fails it)
    subprocess.run([sys.executable, "-c",
                    "import subprocess; subprocess.Popen = None\n"
                    "from softgl.scenes.warm import compile_late_kernels as f; f()"],
                   env=env, check=True)
    env["SOFTGL_WARM_HELPER"] = "0"
    out = subprocess.run([sys.executable, "-c", _FRAME_STATS], env=env, check=True,
                         capture_output=True, text=True).stdout.split("\n")
    stats = {line.split()[0]: tuple(map(int, line.split()[1:])) for line in out if line.strip()}
    assert stats == {name: (1, 0) for name in
                     ("_sky_fast", "_shade_water", "_shade_terrain", "_snow_fast")}, stats


def test_no_helper_when_the_cache_is_warm_or_it_is_switched_off(monkeypatch):
    monkeypatch.setattr(warm, "_started", False)
    monkeypatch.setenv("SOFTGL_WARM_HELPER", "0")
    assert warm.start_helper() is None
    monkeypatch.delenv("SOFTGL_WARM_HELPER")
    monkeypatch.setattr(warm, "_started", False)
    from softgl import info

    monkeypatch.setattr(info, "kernels_cached", lambda: True)
    assert warm.start_helper() is None
    assert warm._started   # one decision per process
