"""The full frame and each pass: softgl vs Mesa llvmpipe, side by side in one run.

    python benchmarks/bench_frame.py                 # all sections, a few minutes
    python benchmarks/bench_frame.py --quick         # 640x360 and 1280x720 only
    python benchmarks/bench_frame.py --sections passes,startup

Sections:
  passes    per-pass medians at 640x360, 1280x720, 1920x1080 (moving camera,
            and 1280x720 with a still camera), softgl and llvmpipe running the
            project's GLSL originals with the same geometry and uniforms
  threads   the 1280x720 frame with 1 and 2 threads on both sides (subprocesses:
            NUMBA_NUM_THREADS for softgl, LP_NUM_THREADS for llvmpipe)
  startup   time to the first frame in a fresh process, cold and warm JIT cache
  memory    peak resident memory of a process rendering 1280x720 to 3840x2160 frames
  scaling   cost against pixel count (320x180 to 3840x2160, with the exponent of
            a power-law fit) and against terrain triangle count, as a table and a
            plot (benchmarks/scaling.png, needs matplotlib)
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import softgl  # noqa: E402  (before anything imports Numba: it picks the SIMD width)

from softgl.bench import PASS_ORDER  # noqa: E402

PASSES = tuple(k for k in PASS_ORDER if k != "post")   # the paper's frame has no user passes
SIZES = ((640, 360), (1280, 720), (1920, 1080))


def _env(**extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (ROOT, env.get("PYTHONPATH")) if p)
    env.update({k: str(v) for k, v in extra.items()})
    return env


def measure(size, frames, still=False, gl=True, terrain_resolution=256):
    """Median seconds per pass for softgl and (optionally) llvmpipe."""
    from softgl.bench import time_renderer, time_renderers
    from softgl.camera import Camera
    from softgl.scenes import ColdPlace
    from softgl.scenes.pipeline import Renderer

    kw = {"camera": Camera(eye=(0.0, 1.7, 9.0), target=(0.0, 0.5, -4.0))} if still else {}
    scene = ColdPlace(width=size[0], height=size[1], terrain_resolution=terrain_resolution, **kw)
    times = [0.5 + 0.7 * i for i in range(frames)]
    renderer = Renderer(scene)
    frame = np.empty((size[1], size[0], 4), np.float32)   # one frame buffer, reused
    ours_render = lambda t, d: renderer.render(t, d, out=frame)  # noqa: E731
    if not gl:
        return time_renderer(ours_render, times), None
    from softgl.reference import open_reference
    from softgl.reference.scene import GLColdPlace

    ref = open_reference()
    g = GLColdPlace(ref, scene)
    # frames alternate between the two, so drift in the machine's speed hits both alike
    ours, theirs = time_renderers([ours_render, g.render], times)
    g.release()
    ref.release()
    return ours, theirs


def _row(label, ours, theirs):
    cells = [label]
    for k in PASSES:
        a = ours.get(k)
        b = theirs.get(k) if theirs else None
        if a is None:
            cells.append("-")
        elif b is None:
            cells.append(f"{a * 1e3:.1f}")
        else:
            cells.append(f"{a * 1e3:.1f} / {b * 1e3:.0f} ({b / a:.1f}x)")
    return cells


def _print_table(rows, header):
    widths = [max(len(r[i]) for r in rows + [header]) for i in range(len(header))]
    print("  ".join(h.ljust(w) for h, w in zip(header, widths)))
    print("  ".join("-" * w for w in widths))
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)))


def section_passes(frames, sizes):
    import numba

    print(f"\n## Per pass, ms: softgl / llvmpipe (llvmpipe time / softgl time), "
          f"median of {frames} frames, {numba.get_num_threads()} threads")
    print("(raster: softgl's coverage of terrain and water for the main view; llvmpipe "
          "rasterizes inside its passes, so that column is softgl only)")
    rows = []
    results = {}
    for size in sizes:
        ours, theirs = measure(size, frames)
        results[f"{size[0]}x{size[1]}"] = (ours, theirs)
        rows.append(_row(f"{size[0]}x{size[1]} moving", ours, theirs))
    ours, theirs = measure((1280, 720), frames, still=True)
    rows.append(_row("1280x720 still", ours, theirs))
    _print_table(rows, ["frame"] + list(PASSES))
    return results


def _child(code, env):
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       timeout=1800)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    return json.loads(r.stdout.strip().splitlines()[-1])


def section_threads(frames):
    print("\n## Threads: 1280x720 frame, ms (softgl / llvmpipe)")
    code = ("import json,sys; sys.argv=['x']; from benchmarks.bench_frame import measure; "
            f"o,t=measure((1280,720),{frames}); print(json.dumps([o['frame'],t['frame']]))")
    rows = []
    for n in (1, 2):
        ours, theirs = _child(code, _env(NUMBA_NUM_THREADS=n, LP_NUM_THREADS=n))
        rows.append([f"{n} thread{'s' if n > 1 else ''}", f"{ours * 1e3:.1f}", f"{theirs * 1e3:.0f}",
                     f"{theirs / ours:.1f}x"])
    _print_table(rows, ["threads", "softgl ms", "llvmpipe ms", "speed-up"])


def section_startup():
    print("\n## Time to first frame in a fresh process (1280x720, import included)")
    code = ("import time; t0=time.perf_counter(); import json, softgl; "
            "softgl.render_frame(t=1.0, size=(1280, 720)); print(json.dumps(time.perf_counter()-t0))")
    with tempfile.TemporaryDirectory() as cache:
        cold = _child(code, _env(NUMBA_CACHE_DIR=cache))
        warm = [_child(code, _env(NUMBA_CACHE_DIR=cache)) for _ in range(3)]
    _print_table([["cold cache (compiles every kernel)", f"{cold:.1f} s"],
                  ["warm cache (loads them), median of 3", f"{statistics.median(warm):.2f} s"]],
                 ["case", "time"])


# The child's own peak: VmHWM (the high-water mark of its address space).
# Not getrusage's ru_maxrss: on Linux a new process's ru_maxrss starts from
# the address space it was forked from, so a child of this benchmark read at
# least the benchmark's own peak (633 MiB for both sizes once the 1920x1080
# sections had run; 1171 MiB in a child of a 1.2 GB parent).
_PEAK_RSS_MIB = ("import re, resource\n"
                 "def peak_rss_mib():\n"
                 "    try:\n"
                 "        with open('/proc/self/status') as f:\n"
                 "            return int(re.search(r'VmHWM:\\s+(\\d+)', f.read()).group(1)) / 1024\n"
                 "    except (OSError, AttributeError):\n"
                 "        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024\n")


def section_memory():
    print("\n## Peak memory (peak RSS of a fresh process)")
    code = (_PEAK_RSS_MIB + "import json, softgl; from softgl.scenes import ColdPlace; "
            "from softgl.scenes.pipeline import Renderer; "
            "r = Renderer(ColdPlace(width={w}, height={h})); [r.render(0.5 * i) for i in range(3)]; "
            "print(json.dumps(peak_rss_mib()))")
    rows = []
    _child(code.format(w=64, h=36), _env())   # the kernels into the cache: compiling takes memory too
    for w, h in ((1280, 720), (1920, 1080), (2560, 1440), (3840, 2160)):
        mb = _child(code.format(w=w, h=h), _env())
        rows.append([f"{w}x{h}", f"{mb:.0f} MiB", f"{mb * 2 ** 20 / (w * h):.0f}"])
    _print_table(rows, ["size", "peak RSS", "bytes / pixel"])


def section_scaling(frames):
    print("\n## Scaling (softgl, ms per frame)")
    pix_rows, tri_rows = [], []
    pix = []
    for size in ((320, 180), (640, 360), (960, 540), (1280, 720), (1920, 1080), (2560, 1440),
                 (3840, 2160)):
        ours, _ = measure(size, frames, gl=False)
        n = size[0] * size[1]
        pix.append((n, ours["frame"]))
        pix_rows.append([f"{size[0]}x{size[1]}", f"{n}", f"{ours['frame'] * 1e3:.1f}",
                         f"{ours['frame'] * 1e9 / n:.1f}"])
    _print_table(pix_rows, ["size", "pixels", "frame ms", "ns / pixel"])
    # cost ~ pixels^k: the least-squares slope of log(time) on log(pixels), from 640x360 up
    # (below it the per-frame fixed costs, geometry and setup, are a large share)
    big = [(n, t) for n, t in pix if n >= 640 * 360]
    k = np.polyfit(np.log([n for n, _ in big]), np.log([t for _, t in big]), 1)[0]
    print(f"\nexponent of pixel count (640x360 to 3840x2160): {k:.2f}")
    tri = []
    for res in (64, 128, 256, 512):
        ours, _ = measure((1280, 720), frames, gl=False, terrain_resolution=res)
        n = 2 * (res - 1) ** 2
        tri.append((n, ours["raster"] + ours["terrain"] + ours["reflection"]))
        tri_rows.append([f"{res}x{res}", f"{n}", f"{ours['raster'] * 1e3:.1f}",
                         f"{ours['terrain'] * 1e3:.1f}", f"{ours['frame'] * 1e3:.1f}"])
    print()
    _print_table(tri_rows, ["terrain grid", "triangles", "raster ms", "terrain ms", "frame ms"])
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib not installed: no plot)")
        return
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
    ax[0].plot([p / 1e6 for p, _ in pix], [t * 1e3 for _, t in pix], "o-")
    ax[0].set_xlabel("megapixels")
    ax[0].set_ylabel("frame ms")
    ax[0].set_title("cost against pixel count")
    ax[1].plot([n / 1e3 for n, _ in tri], [t * 1e3 for _, t in tri], "o-")
    ax[1].set_xlabel("terrain triangles (thousands)")
    ax[1].set_ylabel("raster + terrain + reflection ms")
    ax[1].set_title("cost against triangle count (1280x720)")
    fig.tight_layout()
    out = os.path.join(ROOT, "benchmarks", "scaling.png")
    fig.savefig(out, dpi=100)
    print(f"plot: {out}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--quick", action="store_true", help="only the passes section at two sizes")
    p.add_argument("--sections", default="passes,threads,startup,memory,scaling")
    a = p.parse_args(argv)
    import platform

    import numba

    print(f"# softgl frame benchmark: {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, numba {numba.__version__}, vectors: {softgl.VECTOR_WIDTH}")
    if a.quick:
        section_passes(a.frames, SIZES[:2])
        return
    sections = a.sections.split(",")
    if "passes" in sections:
        section_passes(a.frames, SIZES)
    if "threads" in sections:
        section_threads(a.frames)
    if "startup" in sections:
        section_startup()
    if "memory" in sections:
        section_memory()
    if "scaling" in sections:
        section_scaling(max(3, a.frames // 2))


if __name__ == "__main__":
    main()
