"""Time the snow post-process: reference and fast kernels, and llvmpipe on the GLSL.

    python benchmarks/bench_snow.py [--size 1280x720] [--repeat 20]

Prints the median wall time per frame of each, warm-up excluded, all in
the same run on the same machine, with ratios.  The fast kernel is timed
three ways: returning a new array (the allocation's first-touch page
faults included), writing into a preallocated ``out`` (the scene copy
included), and in place (``out=scene``, no copy).  llvmpipe is timed on
the draw alone (program, scene texture and target created once, no
readback), ``ctx.finish()`` included.
"""

import argparse
import pathlib
import sys
import time

import numpy as np

try:
    import softgl  # noqa: F401
except ImportError:   # run from a checkout without installing
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
    import softgl  # noqa: F401  (before Numba: it picks the SIMD width)

from softgl.bench import median_ms  # noqa: E402
from softgl.shaders import glsl_source, snow  # noqa: E402


def scene_image(width, height):
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    u, v = (x + 0.5) / width, (y + 0.5) / height
    return np.stack([0.02 + 0.1 * u, 0.05 + 0.1 * v, 0.2 + 0.1 * v, np.ones_like(u)],
                    axis=-1).astype(np.float32)


def uniforms_for(k):
    return snow.SnowUniforms(time=10.0 + k / 60.0)


def time_llvmpipe(width, height, scene, repeat):
    from softgl.reference import GLUnavailable, open_reference

    try:
        gl = open_reference()
    except GLUnavailable as exc:
        print(f"llvmpipe: unavailable ({exc})")
        return None, None
    ctx = gl.ctx
    from softgl.reference.gl import FULLSCREEN_VERTEX

    prog = gl.program(FULLSCREEN_VERTEX, glsl_source("snow.frag"))
    tex = gl.texture(scene, filter="nearest")
    color = ctx.texture((width, height), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[color])
    vao = ctx.vertex_array(prog, [])
    fbo.use()
    ctx.viewport = (0, 0, width, height)
    tex.use(location=0)
    prog["u_scene"].value = 0

    def draw(k):
        for name, value in snow.gl_uniforms(uniforms_for(k), width, height).items():
            if name in prog:
                prog[name].value = value
        vao.render(mode=ctx.TRIANGLES, vertices=3)
        ctx.finish()

    try:
        return median_ms(draw, repeat), gl.renderer
    finally:
        for obj in (vao, fbo, color, tex, prog):
            obj.release()
        gl.release()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="1280x720", help="WxH (default 1280x720)")
    parser.add_argument("--repeat", type=int, default=20, help="timed frames for the fast kernel")
    parser.add_argument("--slow-repeat", type=int, default=5,
                        help="timed frames for the reference kernel and llvmpipe")
    args = parser.parse_args()
    width, height = (int(s) for s in args.size.lower().split("x"))
    scene = scene_image(width, height)

    t0 = time.perf_counter()
    snow.warm_up()
    print(f"snow {width}x{height}, {snow.SnowUniforms(0).count} particles "
          f"(compile or cache load {time.perf_counter() - t0:.2f} s)")

    out = np.empty_like(scene)
    work = scene.copy()
    t_ref = median_ms(lambda k: snow.apply_snow(scene, uniforms_for(k), method="reference", out=out),
                      args.slow_repeat)
    t_new = median_ms(lambda k: snow.apply_snow(scene, uniforms_for(k)), args.repeat, warmup=3)
    t_out = median_ms(lambda k: snow.apply_snow(scene, uniforms_for(k), out=out), args.repeat, warmup=3)
    t_inplace = median_ms(lambda k: snow.apply_snow(work, uniforms_for(k), out=work), args.repeat,
                          warmup=3)
    t_table = median_ms(lambda k: snow.snow_particles(width, height, uniforms_for(k)), args.repeat)
    t_gl, renderer = time_llvmpipe(width, height, scene, args.slow_repeat)

    rows = [
        ("reference kernel (all particles per pixel)", t_ref),
        ("fast kernel, new array", t_new),
        ("fast kernel, out= (scene copy included)", t_out),
        ("fast kernel, in place (no copy)", t_inplace),
        ("  of which particle table", t_table),
    ]
    if t_gl is not None:
        rows.append((f"llvmpipe GLSL ({renderer})", t_gl))
    for name, ms in rows:
        print(f"{name:<58s} {ms:10.3f} ms")
    print(f"reference / fast (out=):  {t_ref / t_out:8.1f}x")
    if t_gl is not None:
        print(f"llvmpipe / reference:     {t_gl / t_ref:8.1f}x")
        print(f"llvmpipe / fast (out=):   {t_gl / t_out:8.1f}x")
        print(f"llvmpipe / fast (new):    {t_gl / t_new:8.1f}x")


if __name__ == "__main__":
    main()
