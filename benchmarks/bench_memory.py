"""Memory over a long run: many frames rendered by one Renderer.

    python benchmarks/bench_memory.py [--frames 500] [--size 320x180] [--warm-up 10]
                                      [--no-tracemalloc]

Renders ``--frames`` frames of the default ColdPlace (moving camera, every
pass) with one Renderer after a warm-up, and prints, every tenth of the run,
the resident set size (``/proc/self/statm``: NumPy's and the kernels' own
allocations) and the Python allocations still held (tracemalloc; it slows
Python code a little, not the kernels; ``--no-tracemalloc`` leaves it off),
each as growth since the end of the warm-up, and the time per frame.  A leak of one
frame per render would grow by the frame's size every frame; flat means
none.  Linux only for the resident set (no psutil needed).
"""

import argparse
import gc
import os
import pathlib
import sys
import time
import tracemalloc

try:
    import softgl  # noqa: F401
except ImportError:   # run from a checkout without installing
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
    import softgl  # noqa: F401  (before Numba: it picks the SIMD width)

from softgl.scenes import ColdPlace  # noqa: E402
from softgl.scenes.pipeline import Renderer  # noqa: E402


def rss_bytes():
    """Resident set size from /proc/self/statm, or None where there is none."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return None


def _mib(n):
    return "-" if n is None else f"{n / 2**20:+.2f}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=500)
    ap.add_argument("--size", default="320x180")
    ap.add_argument("--warm-up", type=int, default=10)
    ap.add_argument("--no-tracemalloc", dest="tracemalloc", action="store_false",
                    help="do not track Python allocations")
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.size.lower().split("x"))
    frame_bytes = w * h * 4 * 4

    renderer = Renderer(ColdPlace(width=w, height=h))
    for k in range(args.warm_up):
        renderer.render(0.05 * k)
    gc.collect()
    rss0 = rss_bytes()
    if args.tracemalloc:
        tracemalloc.start()
    print(f"{args.frames} frames at {w}x{h} after {args.warm_up} warm-up frames; "
          f"one frame is {frame_bytes / 2**20:.2f} MiB; resident set at start "
          f"{'-' if rss0 is None else f'{rss0 / 2**20:.1f} MiB'}")
    print(f"{'frames':>7} {'RSS growth MiB':>15} {'Python held MiB':>16} {'ms/frame':>9}")
    step = max(1, args.frames // 10)
    t0 = time.perf_counter()
    last_t, last_k = t0, 0
    rows = []
    for k in range(1, args.frames + 1):
        frame = renderer.render(1.0 + k / 24.0)
        del frame
        if k % step == 0 or k == args.frames:
            gc.collect()
            now = time.perf_counter()
            rss = rss_bytes()
            held = tracemalloc.get_traced_memory()[0] if args.tracemalloc else None
            grown = None if rss is None or rss0 is None else rss - rss0
            rows.append(grown)
            print(f"{k:>7} {_mib(grown):>15} {_mib(held):>16} "
                  f"{1e3 * (now - last_t) / (k - last_k):>9.1f}")
            last_t, last_k = now, k
    if args.tracemalloc:
        tracemalloc.stop()
    total = rows[-1]
    if total is not None:
        print(f"resident set grew {total / 2**20:+.2f} MiB over {args.frames} frames "
              f"({total / args.frames / 1024:+.1f} KiB per frame; a leaked frame per render "
              f"would be {frame_bytes / 1024:.0f} KiB per frame)")


if __name__ == "__main__":
    main()
