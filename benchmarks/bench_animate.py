"""Animation throughput: rendering alone against ``softgl animate`` writing PNGs, a GIF, an MP4.

    python benchmarks/bench_animate.py                       # 1280x720, 24 frames
    python benchmarks/bench_animate.py --size 640x360 --frames 12 --png-level 6

The same table as ``softgl bench --animate``: frames per second of the
renderer alone and of a whole ``animate`` run per output format (set-up,
8-bit conversion, encoding on the writer thread, the video read-back),
and the second as a fraction of the first.  Not a test: the figures
depend on the machine and on what else it runs.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from softgl.bench_animate import FORMATS, run_animate_bench  # noqa: E402


def _size(text):
    w, _, h = text.lower().partition("x")
    return int(w), int(h)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=_size, action="append", help="WxH (repeatable; default 1280x720)")
    p.add_argument("--frames", type=int, default=24)
    p.add_argument("--formats", default=",".join(FORMATS))
    p.add_argument("--png-level", type=int, default=None)
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args(argv)
    run_animate_bench(sizes=a.size or [(1280, 720)], frames=a.frames,
                      formats=tuple(f for f in a.formats.split(",") if f), png_level=a.png_level,
                      rounds=a.rounds)


if __name__ == "__main__":
    main()
