"""Time softgl's line segments (draw(..., mode="lines")) beside llvmpipe drawing the same ones.

    python benchmarks/bench_lines.py [--size 1280x720] [--repeat 5] [--no-gl] [--samples N]

Two line draws, each with a colour per vertex, depth-tested:

* ``wireframe``: the edges of a 96 x 54 grid mesh over the screen,
  rippled in depth, as ``line_strip``s joined into one ``lines`` draw
  (about 10,000 segments of 13 pixels);
* ``scatter``: 20,000 segments of random direction and about 40 pixels,
  at width 1 and at width 3.

Printed: the best of ``--repeat`` draws after one warm-up (compilation
excluded) for softgl (clear of colour and depth, then ``draw``, the
default threads) and llvmpipe (clear, draw and glFinish,
:meth:`softgl.reference.gl.GLReference.time_mesh`), in ms, and llvmpipe's
time over softgl's.  ``--samples N`` (2, 4 or 8) draws into a
``MultisampleFramebuffer`` of N samples instead (lines are then GL's
rectangles) and adds its resolve; llvmpipe stays single-sample.
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from softgl.framebuffer import Framebuffer  # noqa: E402  (softgl before numba: its vector width)
from softgl.raster import MultisampleFramebuffer, draw  # noqa: E402
from benchmarks.bench_discard import best_ms  # noqa: E402

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

VERT = """#version 330
in vec4 in_pos;
in vec4 in_color;
out vec4 v_color;
void main() { gl_Position = in_pos; v_color = in_color; }
"""
FRAG = """#version 330
in vec4 v_color;
out vec4 frag;
void main() { frag = v_color; }
"""


@njit
def vertex_color(v, x, y, uniforms):
    return (v[0], v[1], v[2], v[3])


def wireframe(nx=96, ny=54):
    """The edges of an nx x ny grid over the screen as (pos, color, 1-D index pairs)."""
    x, y = np.meshgrid(np.linspace(-0.95, 0.95, nx + 1), np.linspace(-0.95, 0.95, ny + 1))
    z = 0.3 * np.sin(6 * x) * np.cos(5 * y)
    pos = np.stack([x, y, z, np.ones_like(x)], -1).reshape(-1, 4).astype(np.float32)
    color = np.stack([(x + 1) / 2, (y + 1) / 2, z + 0.5, np.ones_like(x)],
                     -1).reshape(-1, 4).astype(np.float32)
    k = np.arange((ny + 1) * (nx + 1)).reshape(ny + 1, nx + 1)
    pairs = np.concatenate([np.stack([k[:, :-1], k[:, 1:]], -1).reshape(-1, 2),
                            np.stack([k[:-1, :], k[1:, :]], -1).reshape(-1, 2)])
    return pos, color, pairs.reshape(-1).astype(np.int32)


def scatter(size, n=20000, seed=0):
    rng = np.random.default_rng(seed)
    w, h = size
    a = rng.uniform([0, 0], [w, h], (n, 2))
    b = a + rng.normal(0.0, 28.0, (n, 2))
    win = np.concatenate([a, b])
    pos = np.zeros((2 * n, 4), np.float32)
    pos[:, :2] = win / [w, h] * 2 - 1
    pos[:, 2] = rng.uniform(-0.9, 0.9, 2 * n)
    pos[:, 3] = 1
    color = rng.uniform(0.0, 1.0, (2 * n, 4)).astype(np.float32)
    idx = np.stack([np.arange(n), np.arange(n) + n], 1).reshape(-1).astype(np.int32)
    return pos, color, idx


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1280x720", help="WxH (default 1280x720)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-gl", action="store_true", help="skip llvmpipe")
    ap.add_argument("--samples", type=int, default=1, help="softgl's samples per pixel")
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.size.lower().split("x"))
    gl = None
    if not args.no_gl:
        from softgl.reference import GLUnavailable, open_reference

        try:
            gl = open_reference()
        except GLUnavailable as exc:
            print(f"llvmpipe unavailable ({exc}); softgl only")
    print(f"line draws at {size[0]}x{size[1]}, {args.samples} sample(s) per pixel in softgl, "
          f"best of {args.repeat}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.2f}")
    print(f"{'case':24s} {'segments':>9s} {'softgl ms':>10s} {'llvmpipe ms':>12s} {'ratio':>6s}")
    fb = Framebuffer(*size) if args.samples == 1 else MultisampleFramebuffer(*size, args.samples)
    cases = [("wireframe", wireframe(), 1), ("scatter", scatter(size), 1),
             ("scatter, width 3", scatter(size), 3)]
    for name, (pos, color, idx), width in cases:
        def ours():
            fb.clear((0.0, 0.0, 0.0, 0.0))
            draw(fb, pos, color, idx, vertex_color, (), mode="lines", line_width=width)
            if args.samples > 1:
                fb.resolve()

        ms = best_ms(ours, args.repeat)
        row = f"{name:24s} {idx.shape[0] // 2:9d} {ms:10.1f}"
        if gl is not None:
            ref = 1e3 * gl.time_mesh(VERT, FRAG, size, {"in_pos": pos, "in_color": color}, idx,
                                     repeats=args.repeat, mode="lines", line_width=width)
            row += f" {ref:12.1f} {ref / ms:6.2f}"
        print(row)


if __name__ == "__main__":
    main()
