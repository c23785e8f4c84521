"""``softgl bench``: per-pass timings of softgl and llvmpipe on the same frames.

Both renderers draw the same :class:`~softgl.scenes.ColdPlace` frames (same
size, geometry, uniforms, times) in the same process, alternating frame by
frame (so a change in the machine's speed during the run reaches both);
the first frame of each is a warm-up (compilation, uploads) and is not
counted.  The table shows the median over the timed frames.  softgl renders
into one reused frame buffer, as a real-time loop does.
"""

from __future__ import annotations

import statistics
import time

from .scenes.passes import TIMING_KEYS as PASS_ORDER


def time_renderer(render, times, warmup_t=0.0):
    """Median seconds per pass of ``render(t, timings)`` over ``times``, after one warm-up."""
    return time_renderers([render], times, warmup_t)[0]


def median_ms(fn, repeat, warmup=1):
    """Median wall milliseconds of ``fn(k)`` over ``repeat`` calls, after ``warmup`` untimed ones.

    ``k`` counts the calls, so a benchmark can vary its input per call.
    """
    for k in range(warmup):
        fn(k)
    times = []
    for k in range(repeat):
        t0 = time.perf_counter()
        fn(k)
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def time_renderers(renders, times, warmup_t=0.0):
    """Median seconds per pass for several renderers, interleaved frame by frame.

    Each time ``t`` is rendered by every renderer in turn before the next
    time, so a change in the machine's speed during the run (other load,
    clock changes) reaches all of them alike and their ratios stay fair.
    Returns one dict of median seconds per pass for each renderer.
    """
    for render in renders:
        render(warmup_t, {})
    runs = [[] for _ in renders]
    for t in times:
        for render, rr in zip(renders, runs):
            d = {}
            t0 = time.perf_counter()
            render(t, d)
            d.setdefault("frame", time.perf_counter() - t0)
            rr.append(d)
    out = []
    for rr in runs:
        keys = [k for k in PASS_ORDER if all(k in r for r in rr)]
        out.append({k: statistics.median(r[k] for r in rr) for k in keys})
    return out


def format_table(rows, columns, title=None):
    widths = [max(len(str(c)), *(len(str(r[i])) for r in rows)) for i, c in enumerate(columns)]
    lines = []
    if title:
        lines.append(title)
    lines.append("  ".join(str(c).rjust(w) if i else str(c).ljust(w) for i, (c, w) in enumerate(zip(columns, widths))))
    lines.append("  ".join("-" * w for w in widths))
    for r in rows:
        lines.append("  ".join(str(v).rjust(w) if i else str(v).ljust(w) for i, (v, w) in enumerate(zip(r, widths))))
    return "\n".join(lines)


def run_bench(size=(1280, 720), frames=5, gl=True, still=False, out=print):
    import numba
    import numpy as np

    from .camera import Camera
    from .scenes import ColdPlace
    from .scenes.pipeline import Renderer

    w, h = size
    kw = {"camera": Camera(eye=(0.0, 1.7, 9.0), target=(0.0, 0.5, -4.0))} if still else {}
    scene = ColdPlace(width=w, height=h, **kw)
    times = [0.5 + 0.7 * i for i in range(max(1, int(frames)))]
    renderer = Renderer(scene)
    frame = np.empty((h, w, 4), np.float32)   # one frame buffer, as a real-time loop keeps
    ours_render = lambda t, d: renderer.render(t, d, out=frame)  # noqa: E731
    theirs = None
    gl_name = "llvmpipe"
    glscene = ref = None
    if gl:
        from .reference import GLUnavailable, open_reference
        from .reference.scene import GLColdPlace

        try:
            ref = open_reference()
            gl_name = ref.renderer
            glscene = GLColdPlace(ref, scene)
        except GLUnavailable as exc:
            out(f"(no GL reference: {exc})")
    if glscene is not None:
        # softgl's and llvmpipe's frames alternate, so drift hits both alike
        ours, theirs = time_renderers([ours_render, glscene.render], times)
        glscene.release()
        ref.release()
    else:
        ours = time_renderer(ours_render, times)
    rows = []
    for k in ours:
        a = ours[k] * 1e3
        if theirs and k in theirs:
            b = theirs[k] * 1e3
            rows.append((k, f"{a:.1f}", f"{b:.1f}", f"{b / a:.1f}x" if a > 0 else "-"))
        else:
            rows.append((k, f"{a:.1f}", "-", "-"))
    from . import VECTOR_WIDTH

    title = (f"softgl bench: {w}x{h}, {'still' if still else 'moving'} camera, median of {len(times)} "
             f"frames, {numba.get_num_threads()} threads, vectors: {VECTOR_WIDTH}; "
             f"reference: {gl_name}")
    out(format_table(rows, ("pass", "softgl ms", "llvmpipe ms", "speed-up"), title))
    return ours, theirs
