"""``softgl bench --glsl FILE``: a compiled GLSL shader's times beside llvmpipe's.

The shader is rendered full-screen by each of softgl's compiled forms and
by Mesa's llvmpipe running the same source, in one process:

* ``compiled scalar``: ``compile_glsl(src)``, one pixel per call;
* ``compiled soa exact``: ``backend="soa"``, 16 lanes (four 2x2 quads) per
  call, the same float32 operations as the scalar backend;
* ``compiled soa fast``: ``precision="fast"`` (sin, cos, exp2, pow ... as
  the inline polynomials of :mod:`softgl.glsl.fastmath`);
* ``hand port``: for the paper's aurora (``FILE`` = ``aurora``), its hand
  port :func:`softgl.shaders.aurora.render_sky`;
* ``llvmpipe``: the same GLSL into an RGBA32F target, read-back included
  (skipped, with a line saying why, when there is no GL context).

Each renderer runs once untimed (Numba compiles or loads its kernels then;
that first run's time is printed, with glslang plus code generation as
"compile"), then ``repeat`` rounds in which every renderer runs once, in
turn, so a change in the machine's load reaches them all alike.  The table
gives the median and the fastest wall time, the ratios of the medians to
llvmpipe and to the hand port, and each image's agreement with llvmpipe
(PSNR over RGBA and the largest absolute difference).

``FILE`` = ``scene`` times the whole frame of :class:`~softgl.scenes.ColdPlace`
pass by pass three ways: llvmpipe running the four GLSL originals
(:mod:`softgl.reference.scene`), softgl running the same originals through
its compiler (``shaders="glsl"``, :mod:`softgl.scenes.glsl_frame`) and the
hand-ported pipeline.  Round ``k`` renders every renderer at time
``T + k / 100`` (a moving camera, so no renderer reuses a still camera's
terrain).

A shader file's style is told from its source (:mod:`softgl.compiler.styles`):
Shadertoy's or The Book of Shaders' uniforms at ``time``; unbound
``iChannel`` samplers read black.
"""

from __future__ import annotations

import os
import pathlib
import statistics
import time

import numpy as np

#: The ``FILE`` that names the paper's aurora skybox (with its hand port).
AURORA = "aurora"
#: The ``FILE`` that names the whole frame of the paper's scene, pass by pass.
SCENE = "scene"

_BACKENDS = (("compiled scalar", "scalar", "exact"), ("compiled soa exact", "soa", "exact"),
             ("compiled soa fast", "soa", "fast"))


def _first(fn):
    t0 = time.perf_counter()
    img = fn()
    return img, time.perf_counter() - t0


def _rounds(fns, repeat):
    """Wall times of every renderer, ``repeat`` rounds of each once in turn."""
    times = [[] for _ in fns]
    for _ in range(repeat):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return times


def _agreement(img, ref):
    if ref is None:
        return "", ""
    d = np.asarray(img, np.float64) - ref
    mse = float(np.mean(d * d))
    psnr = "inf" if mse == 0 else f"{10 * np.log10(1.0 / mse):.1f}"
    return psnr, f"{float(np.max(np.abs(d))):.2e}"


class _Row:
    def __init__(self, name, run, compile_s=None, gl=False):
        self.name, self.run, self.compile_s, self.gl = name, run, compile_s, gl
        self.image, self.first_s = _first(run)


def run_glsl_bench(shader=AURORA, *, size=(1280, 720), repeat=5, time_s=3.0, threads=None,
                   scalar=True, gl=True, out=print):
    """Print the table for ``shader`` (a file path, or ``"aurora"``); return its rows.

    ``gl``: True opens (and closes) an llvmpipe context, False skips
    llvmpipe, or pass an open :class:`softgl.reference.GLReference`.

    Each row is a dict: ``name``, ``median_ms``, ``min_ms``, ``compile_s``,
    ``first_s``, ``psnr`` and ``max_abs`` (against llvmpipe; empty without it).
    """
    from .compiler import compile_glsl

    width, height = size
    if shader == AURORA:
        from .shaders import aurora

        src, filename = aurora.glsl(), "aurora.frag"
        u = aurora.AuroraUniforms.look_at((0.0, 2.0, 0.0), (1.0, 2.6, 3.0), 60.0,
                                          width / height, time=time_s)
        gl_u = u.gl_uniforms(width, height)
    else:
        path = pathlib.Path(shader)
        src, filename = path.read_text(), path.name
    owned = gl is True
    ref_gl = _open_gl(out) if owned else (gl or None)
    rows, ref = [], None
    for name, backend, precision in _BACKENDS[0 if scalar else 1:]:
        t0 = time.perf_counter()
        prog = compile_glsl(src, filename=filename, backend=backend, precision=precision)
        compile_s = time.perf_counter() - t0
        if shader == AURORA:
            values = {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v)
                      for k, v in gl_u.items() if k in prog.uniforms}

            def run(prog=prog, values=values):
                return prog.render(size, uniforms=values, threads=threads)
        else:
            from .compiler.styles import host_uniforms

            values = host_uniforms(prog.style, prog.uniforms, size=size, time=time_s,
                                   frame=int(time_s * 60))
            chans = {k: _black() for k in prog.samplers}

            def run(prog=prog, values=values, chans=chans):
                return prog.render(size, uniforms=values, textures=chans, threads=threads)
        if ref_gl is not None and ref is None:
            rows.insert(0, _gl_row(ref_gl, prog, size, values, chans={
                k: ref_gl.texture(np.zeros((1, 1, 4), np.float32)) for k in prog.samplers}))
            ref = np.asarray(rows[0].image, np.float64)
        rows.append(_Row(name, run, compile_s))
    if shader == AURORA:
        rows.append(_Row("hand port (aurora.render_sky)",
                         lambda: aurora.render_sky(width, height, u)))
    table = _table(f"{filename} {width}x{height}", rows, ref, repeat, threads,
                   hand=shader == AURORA, out=out)
    images = {r.name: r.image for r in rows}
    if "compiled scalar" in images:
        same = np.array_equal(images["compiled scalar"].view(np.uint32),
                              images["compiled soa exact"].view(np.uint32))
        out(f"soa exact bit-identical to scalar: {'yes' if same else 'NO'}")
    if owned and ref_gl is not None:
        ref_gl.release()
    return table


def _black():
    from .texture import Texture2D

    return Texture2D(np.zeros((1, 1, 4), np.float32), filter="linear")


def _gl_row(gl, prog, size, values, chans):
    from .compiler.reference import render_on_llvmpipe

    return _Row(f"llvmpipe ({gl.renderer})",
                lambda: render_on_llvmpipe(gl, prog, size, uniforms=values,
                                           textures=chans or None), gl=True)


def _open_gl(out):
    try:
        from .reference import GLUnavailable, open_reference
        return open_reference()
    except (ImportError, GLUnavailable) as exc:
        out(f"llvmpipe: skipped ({exc})")
        return None


def _table(title, rows, ref, repeat, threads, hand, out):
    load0 = os.getloadavg()
    times = _rounds([r.run for r in rows], repeat)
    load = os.getloadavg()
    med = [statistics.median(t) for t in times]
    gl_s = next((m for r, m in zip(rows, med) if r.gl), None)
    hand_s = med[-1] if hand else None
    nthreads = threads or min(os.cpu_count() or 1, 8)
    out(f"{title}, {repeat} rounds after one untimed run, compiled programs on {nthreads} "
        f"threads, {os.cpu_count()} cores, load average {load0[0]:.2f} before, "
        f"{load[0]:.2f} after")
    nw = max(40, *(len(r.name) for r in rows))
    out(f"{'renderer':{nw}s} {'median ms':>9s} {'min ms':>8s} {'vs gl':>7s} {'vs hand':>8s} "
        f"{'PSNR/gl':>8s} {'max|d|':>9s} {'compile s':>9s} {'1st run s':>9s}")
    result = []
    for r, m, t in zip(rows, med, times):
        psnr, maxd = ("", "") if r.gl else _agreement(r.image, ref)
        vs_gl = f"{gl_s / m:.2f}x" if gl_s else ""
        vs_hand = f"{hand_s / m:.2f}x" if hand_s else ""
        comp = "" if r.compile_s is None else f"{r.compile_s:.1f}"
        first = "" if r.gl else f"{r.first_s:.1f}"
        out(f"{r.name:{nw}s} {1e3 * m:9.1f} {1e3 * min(t):8.1f} {vs_gl:>7s} {vs_hand:>8s} "
            f"{psnr:>8s} {maxd:>9s} {comp:>9s} {first:>9s}")
        result.append({"name": r.name, "median_ms": 1e3 * m, "min_ms": 1e3 * min(t),
                       "compile_s": r.compile_s, "first_s": r.first_s, "psnr": psnr,
                       "max_abs": maxd})
    out("('vs gl' and 'vs hand': how many times faster than llvmpipe / the hand port, "
        "by the medians)")
    return result


_PASS_ROWS = ("raster", "reflection", "refraction", "terrain", "water", "sky", "snow", "frame")


def run_scene_bench(*, size=(1280, 720), repeat=5, time_s=3.0, gl=True, out=print):
    """Time the paper's frame pass by pass: llvmpipe, the compiled originals, the hand ports.

    Returns ``{"passes": {pass: {renderer: median ms}}, "compile_s": ..., "psnr_gl": ...,
    "psnr_ports": ...}``; ``gl`` as for :func:`run_glsl_bench`.
    """
    from .scenes import ColdPlace
    from .scenes.glsl_frame import GLSLRenderer, programs
    from .scenes.pipeline import Renderer

    width, height = size
    scene = ColdPlace(width=width, height=height)
    t0 = time.perf_counter()
    programs()
    compile_s = time.perf_counter() - t0
    renderers = []
    owned = gl is True
    ref_gl = _open_gl(out) if owned else (gl or None)
    if ref_gl is not None:
        from .reference.scene import GLColdPlace

        renderers.append((f"llvmpipe ({ref_gl.renderer})", GLColdPlace(ref_gl, scene)))
    renderers += [("compiled GLSL", GLSLRenderer(scene)), ("hand ports", Renderer(scene))]
    images, first = {}, {}
    for name, r in renderers:
        t1 = time.perf_counter()
        images[name] = r.render(time_s)
        first[name] = time.perf_counter() - t1
    load0 = os.getloadavg()
    times = {name: [] for name, _ in renderers}
    for k in range(repeat):
        for name, r in renderers:
            tm = {}
            r.render(time_s + (k + 1) / 100.0, timings=tm)
            times[name].append(tm)
    load = os.getloadavg()
    out(f"ColdPlace {width}x{height} at t = {time_s:g} + k/100, {repeat} rounds after one untimed "
        f"frame, {os.cpu_count()} cores, load average {load0[0]:.2f} before, {load[0]:.2f} after")
    names = [n for n, _ in renderers]
    gl_name = names[0] if ref_gl is not None else None
    cols = [("llvmpipe" if n == gl_name else n) for n in names]
    out(f"{'pass (median ms)':18s}" + "".join(f"{c:>15s}" for c in cols) +
        (f"{'compiled vs gl':>16s}" if gl_name else "") + f"{'compiled vs hand':>18s}")
    table = {}
    for p in _PASS_ROWS:
        row = {}
        for n in names:
            vals = [tm[p] for tm in times[n] if p in tm]
            if vals:
                row[n] = 1e3 * statistics.median(vals)
        if not row:
            continue
        table[p] = row
        cells = "".join(f"{row[n]:15.1f}" if n in row else f"{'':>15s}" for n in names)
        c = row.get("compiled GLSL")
        vs_gl = (f"{row[gl_name] / c:15.2f}x" if gl_name and c and gl_name in row
                 else f"{'':>16s}" if gl_name else "")
        vs_hand = f"{row['hand ports'] / c:17.2f}x" if c and "hand ports" in row else f"{'':>18s}"
        out(f"{p:18s}{cells}{vs_gl}{vs_hand}")
    ours = images["compiled GLSL"]
    psnr_gl = _agreement(ours, images[gl_name])[0] if gl_name else ""
    psnr_ports = _agreement(ours, images["hand ports"])[0]
    out("('raster' is the coverage pass the compiled frame and the hand ports share; llvmpipe "
        "rasterizes inside its passes.  'vs': how many times faster the compiled frame is, by "
        "the medians)")
    out(f"compiled programs: {compile_s:.1f} s to compile or load; first frames "
        + ", ".join(f"{c} {first[n]:.1f} s" for n, c in zip(names, cols)))
    out(f"compiled frame at t = {time_s:g}: PSNR {psnr_ports} dB against the hand ports"
        + (f", {psnr_gl} dB against llvmpipe" if gl_name else ""))
    if ref_gl is not None:
        renderers[0][1].release()
        if owned:
            ref_gl.release()
    return {"passes": table, "compile_s": compile_s, "psnr_gl": psnr_gl,
            "psnr_ports": psnr_ports}
