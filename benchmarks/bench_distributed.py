"""Frames per minute of an animation rendered serially and on dask.distributed workers.

    python benchmarks/bench_distributed.py [--size 640x360] [--frames 8] [--workers 2]

All in one run, on the same machine, the same frames (PNG written) each time:

serial       this process, every core for Numba's parallel loops
             (``softgl.animate.animate``); kernels loaded before timing;
workers=N    ``render_animation(..., workers=N)``: starts a LocalCluster
             of N single-threaded processes, renders, closes it; the time
             includes the cluster start and each worker loading its kernels
             from the disk cache (what one ``softgl animate --workers N``
             costs);
cluster      the same N workers already running (a LocalCluster reached
             through ``dask_address``, warmed by one short render first):
             the steady rate of a long animation.

Each worker process is given cores / N Numba threads.  Run ``softgl
warmup`` once first so no line includes compiling the kernels.  Nothing is
asserted.
"""

import argparse
import logging
import os
import pathlib
import sys
import tempfile
import time

try:
    import softgl  # noqa: F401
except ImportError:   # run from a checkout without installing
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
    import softgl  # noqa: F401  (before Numba: it picks the SIMD width)

from softgl.animate import animate  # noqa: E402
from softgl.distributed import render_animation  # noqa: E402
from softgl.scenes.cold_place import ColdPlace  # noqa: E402
from softgl.scenes.pipeline import Renderer  # noqa: E402


def _size(text):
    w, h = text.lower().split("x")
    return int(w), int(h)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--size", type=_size, default=(640, 360), metavar="WxH")
    p.add_argument("--frames", type=int, default=8)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    from distributed import LocalCluster

    w, h = args.size
    n, fps = args.frames, 24.0
    scene = ColdPlace(width=w, height=h)
    threads = max(1, (os.cpu_count() or 1) // args.workers)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        Renderer(scene).render(0.0)          # this process's kernels, untimed
        t0 = time.perf_counter()
        animate(scene, os.path.join(tmp, "serial"), frames=n, fps=fps, progress=False)
        rows.append(("serial", 1, time.perf_counter() - t0))

        t0 = time.perf_counter()
        render_animation(scene, os.path.join(tmp, "local"), frames=n, fps=fps,
                         workers=args.workers, progress=False)
        rows.append((f"workers={args.workers} (start incl.)", args.workers, time.perf_counter() - t0))

        t0 = time.perf_counter()
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, scheduler_kwargs={"dashboard_address": ":0"},
                               silence_logs=logging.CRITICAL)
        start_s = time.perf_counter() - t0
        try:
            kw = dict(fps=fps, dask_address=cluster.scheduler_address, progress=False,
                      numba_threads=threads)
            render_animation(scene, os.path.join(tmp, "warm"), frames=2 * args.workers, **kw)
            t0 = time.perf_counter()
            render_animation(scene, os.path.join(tmp, "cluster"), frames=n, **kw)
            rows.append((f"cluster ({args.workers} warm workers)", args.workers, time.perf_counter() - t0))
        finally:
            cluster.close()

    print(f"{n} frames at {w}x{h}, {os.cpu_count()} cores, {threads} Numba thread(s) per worker; "
          f"LocalCluster start {start_s:.1f} s")
    print(f"{'mode':<30} {'processes':>9} {'wall s':>8} {'frames/min':>11}")
    for name, procs, secs in rows:
        print(f"{name:<30} {procs:>9} {secs:>8.2f} {60.0 * n / secs:>11.1f}")


if __name__ == "__main__":
    main()
