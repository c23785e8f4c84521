"""Time the rasterizer next to llvmpipe drawing the same geometry.

    python benchmarks/bench_raster.py [--size 1280x720] [--repeat 7] [--no-gl]

Scenes, all at the same size in the same run:

(a) terrain: a 256 x 256 vertex height-field grid (130,050 triangles) seen
    in perspective from above the ground, depth test on;
(b) 1,000 large random triangles over the screen, depth test on;
(c) a full-screen pass with a trivial fragment function.

For softgl each line is the best wall time of ``repeat`` runs after a
warm-up (compile excluded): ``rasterize`` into a visibility buffer (clear
included; setup, binning and the tile kernel), the same plus a trivial
shading pass over the visibility buffer (the deferred path the scene
uses), and the forward ``draw`` with a trivial fragment function.
llvmpipe is timed on clear + draw + glFinish with a trivial shader,
resources made once, no readback (:meth:`GLReference.time_mesh`).
Printed: ms, triangles/s, shaded pixels/s (the pixels covered in the final
image, each shaded once by the deferred path; llvmpipe's early depth test
shades about as many), and the llvmpipe/softgl time ratio (> 1 means
softgl is faster).  Nothing is asserted.
"""

import argparse
import os
import pathlib
import sys
import time

import numpy as np

try:
    import softgl  # noqa: F401
except ImportError:   # run from a checkout without installing
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
    import softgl  # noqa: F401  (before Numba: it picks the SIMD width)

from numba import njit, prange  # noqa: E402

from softgl import transform  # noqa: E402
from softgl.framebuffer import Framebuffer  # noqa: E402
from softgl.raster import VisibilityBuffer, draw, rasterize, shade_fullscreen  # noqa: E402

VS = """#version 330
in vec4 in_pos;
void main() { gl_Position = in_pos; }
"""
FS = """#version 330
out vec4 frag;
void main() { frag = vec4(0.2, 0.5, 0.8, 1.0); }
"""
FULLSCREEN_FS = """#version 330
out vec4 frag;
void main() { frag = vec4(gl_FragCoord.xy * 0.001, 0.5, 1.0); }
"""


@njit(nogil=True)
def flat_fragment(v, x, y, uniforms):
    return (np.float32(0.2), np.float32(0.5), np.float32(0.8), np.float32(1.0))


@njit(nogil=True)
def coord_fragment(x, y, uniforms):
    return (x * np.float32(0.001), y * np.float32(0.001), np.float32(0.5), np.float32(1.0))


@njit(parallel=True, nogil=True)
def shade_flat(tri_id, color):
    """The trivial deferred shading pass: a constant colour where something was drawn."""
    for r in prange(tri_id.shape[0]):
        for c in range(tri_id.shape[1]):
            if tri_id[r, c] >= 0:
                color[r, c, 0] = 0.2
                color[r, c, 1] = 0.5
                color[r, c, 2] = 0.8
                color[r, c, 3] = 1.0


def best_seconds(fn, repeat):
    fn()  # warm-up: compile and first touch
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def terrain(width, height, n=256):
    """A rolling height field seen from a camera above it, clip positions (N, 4)."""
    s = np.linspace(-1.0, 1.0, n)
    gx, gz = np.meshgrid(s * 50.0, s * 50.0)
    gy = (2.0 * np.sin(gx * 0.21) * np.cos(gz * 0.17) + 0.8 * np.sin(gx * 0.9 + gz * 0.5)
          + 0.3 * np.cos(gx * 2.3 - gz * 1.7))
    p = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], 1)
    view = transform.look_at((0.0, 9.0, 48.0), (0.0, 0.0, 10.0))
    proj = transform.perspective(55.0, width / height, 0.1, 200.0)
    pos = transform.to_clip(proj @ view, p)
    i = np.arange(n - 1)
    a = (i[:, None] * n + i[None, :]).ravel()
    quads = np.stack([a, a + 1, a + n, a + 1, a + n + 1, a + n], 1).reshape(-1, 3)
    return pos, quads.astype(np.int32)


def large_triangles(count=1000, seed=1):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-1.2, 1.2, (count * 3, 2))
    z = np.repeat(rng.uniform(-0.9, 0.9, count), 3)[:, None] + rng.uniform(-0.05, 0.05, (count * 3, 1))
    pos = np.concatenate([xy, z, np.ones((count * 3, 1))], 1).astype(np.float32)
    return pos, np.arange(count * 3, dtype=np.int32).reshape(count, 3)


def report(name, seconds, tris, pixels, gl_seconds=None):
    line = f"  {name:<34s} {1e3 * seconds:9.2f} ms"
    if tris:
        line += f"  {tris / seconds / 1e6:8.2f} Mtri/s"
    else:
        line += " " * 16
    line += f"  {pixels / seconds / 1e6:9.1f} Mpix/s"
    if gl_seconds is not None:
        line += f"   llvmpipe/softgl {gl_seconds / seconds:6.2f}x"
    print(line)


def bench_mesh(label, pos, idx, width, height, repeat, gl):
    vis = VisibilityBuffer(width, height)
    fb = Framebuffer(width, height)
    ntri = idx.shape[0]

    def run_vis():
        vis.clear()
        rasterize(vis, pos, idx)

    def run_deferred():
        vis.clear()
        rasterize(vis, pos, idx)
        shade_flat(vis.tri_id, fb.color)

    def run_forward():
        fb.clear()
        draw(fb, pos, None, idx, flat_fragment, ())

    run_vis()
    covered = int((vis.tri_id >= 0).sum())
    gl_s = None
    print(f"{label}: {ntri} triangles, {covered} covered pixels of {width * height}")
    if gl is not None:
        gl_s = gl.time_mesh(VS, FS, (width, height), {"in_pos": pos}, idx, repeats=repeat)
        report("llvmpipe (trivial shader)", gl_s, ntri, covered)
    report("softgl rasterize (visibility)", best_seconds(run_vis, repeat), ntri, covered, gl_s)
    report("softgl rasterize + flat shade", best_seconds(run_deferred, repeat), ntri, covered, gl_s)
    report("softgl draw (forward, flat)", best_seconds(run_forward, repeat), ntri, covered, gl_s)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--no-gl", action="store_true", help="skip llvmpipe")
    args = ap.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))
    gl = None
    if not args.no_gl:
        try:
            from softgl.reference import open_reference
            gl = open_reference()
            print("reference:", gl.renderer)
        except Exception as exc:  # no GL on this machine: softgl numbers only
            print("no llvmpipe reference:", exc)
    import numba
    print(f"size {width}x{height}, numba threads {numba.get_num_threads()}, "
          f"NUMBA_CPU_FEATURES={os.environ.get('NUMBA_CPU_FEATURES', '(default)')}")

    pos, idx = terrain(width, height)
    bench_mesh("(a) terrain grid 256x256", pos, idx, width, height, args.repeat, gl)
    pos, idx = large_triangles()
    bench_mesh("(b) 1000 large triangles", pos, idx, width, height, args.repeat, gl)

    fb = Framebuffer(width, height)
    print(f"(c) full-screen pass: {width * height} pixels")
    gl_s = None
    if gl is not None:
        from softgl.reference.gl import FULLSCREEN_VERTEX
        gl_s = gl.time_mesh(FULLSCREEN_VERTEX, FULLSCREEN_FS, (width, height), {}, None,
                            repeats=args.repeat, depth_test=False, vertices=3)
        report("llvmpipe (trivial shader)", gl_s, 0, width * height)
    report("softgl shade_fullscreen", best_seconds(lambda: shade_fullscreen(fb, coord_fragment, ()),
                                                   args.repeat), 0, width * height, gl_s)
    if gl is not None:
        gl.release()


if __name__ == "__main__":
    main()
