"""What keeping the terrain between frames gains with a still camera.

    python benchmarks/bench_still.py [--size 1280x720] [--frames 7]

Two renderers of the same still-camera scene, one as shipped (from the
second frame of a still camera on, the terrain's coverage and colours are
kept and copied in) and one with that reuse switched off, alternate frame
by frame in one process; prints the median per pass of each and checks
that their frames are the same bits.
"""

import argparse
import pathlib
import sys

import numpy as np

try:
    import softgl  # noqa: F401
except ImportError:   # run from a checkout without installing
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
    import softgl  # noqa: F401  (before Numba: it picks the SIMD width)

from softgl.bench import PASS_ORDER, format_table, time_renderers  # noqa: E402
from softgl.camera import Camera  # noqa: E402
from softgl.scenes import ColdPlace  # noqa: E402
from softgl.scenes.pipeline import Renderer  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", default="1280x720")
    p.add_argument("--frames", type=int, default=7)
    a = p.parse_args(argv)
    w, h = (int(v) for v in a.size.lower().split("x"))
    scene = ColdPlace(width=w, height=h,
                      camera=Camera(eye=(0.0, 1.7, 9.0), target=(0.0, 0.5, -4.0)))
    kept, fresh = Renderer(scene), Renderer(scene)
    fresh._static_layers = lambda *args: None       # every frame rendered in full
    fa = np.empty((h, w, 4), np.float32)
    fb = np.empty_like(fa)
    times = [0.5 + 0.7 * i for i in range(max(2, a.frames))]
    ra, rb = time_renderers([lambda t, d: kept.render(t, d, out=fa),
                             lambda t, d: fresh.render(t, d, out=fb)], times)
    rows = [(k, f"{1e3 * rb[k]:.1f}", f"{1e3 * ra[k]:.1f}") for k in PASS_ORDER if k in ra]
    print(format_table(rows, ("pass", "rendered ms", "kept ms"),
                       f"still camera, {w}x{h}, median of {len(times)} frames"))
    print("same bits:", "yes" if np.array_equal(fa, fb) else "NO")


if __name__ == "__main__":
    main()
