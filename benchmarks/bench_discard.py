"""Time an alpha-tested (discarding) GLSL mesh, compiled by softgl, beside llvmpipe drawing it.

    python benchmarks/bench_discard.py [--size 1280x720] [--repeat 5] [--leaves 150] [--no-gl]

One draw of one mesh, as a foliage pass would send it: a wall (two
triangles that fill the screen) first, then ``--leaves`` alpha-tested
quads, each about a quarter of the screen, whose fragment shader discards
the pixels outside a leaf shape.  Two layouts of the same mesh:

* ``hidden``: the leaves lie behind the wall, so every one of their
  fragments fails the depth test;
* ``in front``: the leaves lie before the wall, so they are shaded and
  their holes show the wall.

A program that can discard is shaded fragment by fragment in submission
order (``forward_mesh``, docs/compiler.md); its early depth test per tile
skips a piece whose nearest depth cannot pass anywhere in the tile, so
the hidden leaves should cost little.  Printed: the best of ``--repeat``
draws after one warm-up (compilation excluded) for softgl's SoA backend
(``Program.draw``, the default threads) and llvmpipe (clear, draw and
glFinish, :meth:`softgl.reference.gl.GLReference.time_mesh`), in ms, and
llvmpipe's time over softgl's; and whether the hidden layout's image is
the wall's alone, bit for bit (it must be).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from softgl import compile_glsl  # noqa: E402

VERT = """#version 330
in vec3 a_pos;
in vec2 a_uv;
in float a_leaf;
out vec2 v_uv;
flat out int v_leaf;
void main() {
    v_uv = a_uv;
    v_leaf = int(a_leaf);
    gl_Position = vec4(a_pos, 1.0);
}
"""

# a leaf: the inside of two overlapping discs, veined; the wall is a plain gradient
FRAG = """#version 330
in vec2 v_uv;
flat in int v_leaf;
out vec4 color;
void main() {
    if (v_leaf == 0) {
        color = vec4(0.2 + 0.3 * v_uv.y, 0.15, 0.1, 1.0);
        return;
    }
    vec2 p = v_uv * 2.0 - 1.0;
    float a = length(p - vec2(0.45, 0.0));
    float b = length(p + vec2(0.45, 0.0));
    if (max(a, b) > 1.05) discard;
    float vein = abs(p.y) < 0.03 ? 0.6 : 1.0;
    color = vec4(0.1, (0.35 + 0.4 * v_uv.x) * vein, 0.12, 1.0);
}
"""


def mesh(leaves, leaf_z, seed=1):
    """The wall at z = 0, then ``leaves`` quads at depth ``leaf_z`` (clip space, w = 1)."""
    rng = np.random.default_rng(seed)
    pos = [(-1, -1, 0.0), (1, -1, 0.0), (1, 1, 0.0), (-1, 1, 0.0)]
    uv = [(0, 0), (1, 0), (1, 1), (0, 1)]
    leaf = [0.0] * 4
    for k in range(leaves):
        cx, cy = rng.uniform(-1.0, 1.0, 2)
        s = rng.uniform(0.35, 0.6)
        z = leaf_z + 0.001 * k * np.sign(leaf_z)
        pos += [(cx - s, cy - s, z), (cx + s, cy - s, z), (cx + s, cy + s, z), (cx - s, cy + s, z)]
        uv += [(0, 0), (1, 0), (1, 1), (0, 1)]
        leaf += [1.0] * 4
    idx = [(b, b + 1, b + 2) for b in range(0, len(pos), 4)] + \
          [(b, b + 2, b + 3) for b in range(0, len(pos), 4)]
    idx.sort(key=lambda t: t[0])                    # quad by quad, in submission order
    return ({"a_pos": np.array(pos, np.float32), "a_uv": np.array(uv, np.float32),
             "a_leaf": np.array(leaf, np.float32)[:, None]}, np.array(idx, np.int32))


def best_ms(fn, repeat):
    fn()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return 1e3 * best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1280x720", help="WxH (default 1280x720)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--leaves", type=int, default=150)
    ap.add_argument("--no-gl", action="store_true", help="skip llvmpipe")
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.size.lower().split("x"))
    prog = compile_glsl(FRAG, VERT, filename="leaves.frag", backend="soa")
    gl = None
    if not args.no_gl:
        from softgl.reference import GLUnavailable, open_reference

        try:
            gl = open_reference()
        except GLUnavailable as exc:
            print(f"llvmpipe unavailable ({exc}); softgl only")
    print(f"{args.leaves} alpha-tested leaves and a wall in one draw, {size[0]}x{size[1]}, "
          f"best of {args.repeat}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    print(f"{'layout':12s}{'softgl ms':>12s}{'llvmpipe ms':>14s}{'llvmpipe/softgl':>18s}")
    for name, z in (("hidden", 0.5), ("in front", -0.5)):
        attrs, idx = mesh(args.leaves, z)
        ours = best_ms(lambda: prog.draw(size, attrs, idx), args.repeat)
        row = f"{name:12s}{ours:12.1f}"
        if gl is not None:
            ref = 1e3 * gl.time_mesh(VERT, FRAG, size, attrs, idx, repeats=args.repeat)
            row += f"{ref:14.1f}{ref / ours:17.2f}x"
        print(row)
        if name == "hidden":
            wall_attrs, wall_idx = mesh(0, z)
            same = np.array_equal(prog.draw(size, attrs, idx), prog.draw(size, wall_attrs, wall_idx))
    print(f"hidden leaves leave the wall's image: {'yes' if same else 'NO'}")
    if gl is not None:
        gl.release()


if __name__ == "__main__":
    main()
