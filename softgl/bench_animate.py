"""``softgl bench --animate``: frames per second of rendering alone and of ``softgl animate``.

For each size the default scene is rendered ``frames`` times in one
process (the renderer reused, as ``animate`` reuses it): that is the
render-only rate.  Then :func:`softgl.animate.animate` writes the same
frames to a PNG folder, a GIF and an MP4 in a temporary folder, timed
whole (renderer set-up, 8-bit conversion, encoding, the video read-back),
and each rate is given as a fraction of the render-only one; rounds
alternate the kinds and each row is a median.  Kernels are compiled before
anything is timed.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time

FORMATS = ("png", "gif", "mp4")


def _scene(size):
    from .scenes import ColdPlace

    return ColdPlace(width=size[0], height=size[1])


def render_rate(size, frames, fps=24.0):
    """Frames per second of rendering alone (one renderer, its output buffer reused)."""
    from .animate import frame_times
    from .scenes.pipeline import Renderer

    times = frame_times(0.0, frames, fps)
    r = Renderer(_scene(size))
    frame = r.render(float(times[0]))              # compiled and warm
    t0 = time.perf_counter()
    for t in times:
        frame = r.render(float(t), out=frame)
    return frames / (time.perf_counter() - t0)


def animate_rate(size, frames, fmt, *, png_level=None, fps=24.0):
    """Frames per second of :func:`softgl.animate.animate` writing ``fmt``, and the bytes written."""
    from .animate import DEFAULT_PNG_LEVEL, animate

    level = DEFAULT_PNG_LEVEL if png_level is None else png_level
    root = tempfile.mkdtemp(prefix="softgl-bench-animate-")
    try:
        out = os.path.join(root, "frames" if fmt == "png" else f"clip.{fmt}")
        t0 = time.perf_counter()
        animate(_scene(size), out, frames=frames, fps=fps, progress=False, png_level=level)
        dt = time.perf_counter() - t0
        if os.path.isdir(out):
            size_b = sum(os.path.getsize(os.path.join(out, n)) for n in os.listdir(out))
        else:
            size_b = os.path.getsize(out)
        return frames / dt, size_b
    finally:
        shutil.rmtree(root, ignore_errors=True)


def run_animate_bench(sizes=((1280, 720),), frames=24, formats=FORMATS, png_level=None,
                      rounds=3, out=print):
    """Print one row per size and format; return the rows as dicts.

    Each round times rendering alone and then every format, one after
    another, so a slow spell of the machine touches all of them; each row
    gives the median over the rounds.
    """
    import statistics

    from .animate import DEFAULT_PNG_LEVEL

    level = DEFAULT_PNG_LEVEL if png_level is None else png_level
    _ = render_rate((64, 36), 2)                   # compile everything first
    for fmt in formats:
        animate_rate((64, 36), 2, fmt, png_level=level)
    out(f"softgl animate throughput, {frames} frames per run, PNG level {level}, "
        f"median of {rounds} rounds, {os.cpu_count()} CPUs")
    out(f"{'size':>10}  {'output':>7}  {'fps':>7}  {'of render':>9}  {'MB':>7}")
    rows = []
    for size in sizes:
        rates = {k: [] for k in ("render",) + tuple(formats)}
        nbytes = {}
        for _ in range(max(1, rounds)):
            rates["render"].append(render_rate(size, frames))
            for fmt in formats:
                rate, nbytes[fmt] = animate_rate(size, frames, fmt, png_level=level)
                rates[fmt].append(rate)
        base = statistics.median(rates["render"])
        label = f"{size[0]}x{size[1]}"
        out(f"{label:>10}  {'render':>7}  {base:7.2f}  {'100%':>9}  {'':>7}")
        rows.append(dict(size=label, output="render", fps=base, fraction=1.0, bytes=0))
        for fmt in formats:
            rate = statistics.median(rates[fmt])
            out(f"{label:>10}  {fmt:>7}  {rate:7.2f}  {rate / base:8.0%}  "
                f"{nbytes[fmt] / 1e6:7.1f}")
            rows.append(dict(size=label, output=fmt, fps=rate, fraction=rate / base,
                             bytes=nbytes[fmt]))
    return rows
