"""Time the aurora skybox: reference kernel, fast kernel and llvmpipe.

    python benchmarks/bench_aurora.py [--size 1280x720] [--repeat 5] [--time 3.0]

Prints the median wall time of each over ``--repeat`` runs after one
warm-up run (which also compiles or loads the kernels), all at the same
size in the same process, and their ratios.  llvmpipe renders the GLSL
original (``softgl/shaders/glsl/aurora.frag``) into an RGBA32F target and
its time includes reading the image back; it is skipped, with a note,
where no GL context can be opened.  The camera sits 3 units above the
ground looking a little above the horizon, so about 60% of the screen is
sky; the fast kernel marches only the pixels above the horizon.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from softgl.bench import median_ms  # noqa: E402
from softgl.shaders import aurora  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1280x720", help="WxH (default 1280x720)")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per kernel (default 5)")
    ap.add_argument("--time", type=float, default=3.0, help="u_time (default 3.0)")
    ap.add_argument("--no-reference", action="store_true", help="skip the slow reference kernel")
    args = ap.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))
    u = aurora.AuroraUniforms.look_at((0.0, 3.0, 0.0), (0.0, 7.0, -20.0), 60.0,
                                      width / height, time=args.time)

    results = {}
    if not args.no_reference:
        results["reference"] = median_ms(
            lambda k: aurora.render_sky(width, height, u, method="reference"), args.repeat)
    results["fast"] = median_ms(lambda k: aurora.render_sky(width, height, u), args.repeat)
    try:
        from softgl.reference import GLUnavailable, open_reference
        gl = open_reference()
    except GLUnavailable as exc:
        print(f"llvmpipe: skipped ({exc})")
    else:
        src = aurora.glsl()
        results[f"llvmpipe ({gl.renderer})"] = median_ms(
            lambda k: gl.render_fullscreen(src, (width, height),
                                         uniforms=u.gl_uniforms(width, height)), args.repeat)
        gl.release()

    import numba
    print(f"aurora {width}x{height}, median of {args.repeat} after warm-up, "
          f"{numba.get_num_threads()} threads, NUMBA_CPU_FEATURES="
          f"{os.environ.get('NUMBA_CPU_FEATURES', '(host default)')}")
    for name, ms in results.items():
        print(f"  {name:40s} {ms:9.1f} ms")
    fast = results["fast"]
    for name, ms in results.items():
        if name != "fast":
            print(f"  fast is {ms / fast:5.2f}x faster than {name}")


if __name__ == "__main__":
    main()
