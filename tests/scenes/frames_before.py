"""Frames rendered before the frame became a list of pass objects, kept as digests.

``python tests/scenes/frames_before.py`` renders every case below and writes
``tests/golden/frame_digests.json``: a SHA-256 of each frame's float32 bits
and the sorted keys of its timings, with the host they were rendered on
(CPU, its features, the vector width and the numba and numpy versions; a
kernel's bits may differ on another CPU or compiler).  The file was written
by the pipeline of commit f7eeee1, the last before the refactor, and
``test_frames_before.py`` checks that today's renderers give the same bits.
Do not regenerate it for a refactor: a refactor must keep it.
"""

from __future__ import annotations

import hashlib
import json
import pathlib
import sys

import numpy as np

import softgl  # noqa: F401  (before numba: softgl chooses the vector width)
import numba  # noqa: E402
from softgl.texture import texture  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIGESTS = ROOT / "tests" / "golden" / "frame_digests.json"
SMALL = dict(width=48, height=27, terrain_resolution=32, water_resolution=8)


def host() -> str:
    import llvmlite.binding as llvm

    return (f"{llvm.get_host_cpu_name()} {llvm.get_host_cpu_features().flatten()} "
            f"vector width {softgl.VECTOR_WIDTH}; numba {numba.__version__}, numpy {np.__version__}")


def _still(t):
    from softgl.camera import Camera

    if 1.0 <= t < 2.0:
        return Camera(eye=(t - 1.0, 1.7 + 0.3 * (t - 1.0), 9.0 - (t - 1.0)), target=(0.0, 0.5, -4.0))
    return Camera(eye=(0.0, 1.7, 9.0), target=(0.0, 0.5, -4.0))


@numba.njit
def _grain(x, y, u):   # an @njit post pass
    frame, t, w, h = u
    r, g, b, a = texture(frame, x / w, y / h)
    k = np.float32(0.01) * np.float32((int(x * 7.0 + y * 13.0 + 60.0 * t) % 5) - 2)
    return r + k, g + k, b + k, a


def _scene(case):
    from softgl.camera import Camera
    from softgl.scenes import PASSES, ColdPlace

    kind, _, arg = case.partition(":")
    if kind == "default":
        return ColdPlace(**SMALL)
    if kind == "drop":
        return ColdPlace(**SMALL, passes=tuple(p for p in PASSES if p != arg))
    if kind == "only":
        return ColdPlace(**SMALL, passes=tuple(arg.split("+")) if arg else ())
    if kind == "still":
        return ColdPlace(**SMALL, camera=_still, passes=tuple(arg.split("+")) if arg else PASSES)
    if kind == "eye":
        eye = tuple(float(v) for v in arg.split(","))
        return ColdPlace(**SMALL, camera=Camera(eye=eye, target=(0.0, -0.3, -2.0)))
    if kind == "post":
        from softgl.scenes import PostPass

        return ColdPlace(**SMALL, post=[PostPass(_grain, uniforms=(np.float32(48.0), np.float32(27.0)))])
    if kind == "glsl":
        return ColdPlace(**SMALL, shaders="glsl")
    raise ValueError(case)


# case -> the times rendered one after another by one renderer
CASES = {
    "default": (0.0, 1.5),
    **{f"drop:{p}": (1.0,) for p in ("reflection", "refraction", "terrain", "water", "sky", "snow")},
    "only:": (1.0,),
    "only:terrain+water+snow": (1.0,),
    "only:terrain+sky": (1.0,),
    "still:": (0.1, 0.4, 0.7, 1.2, 1.5, 0.1, 0.4),
    "still:terrain+water+reflection+sky": (0.1, 0.4, 0.7),
    "eye:0.0,-0.3,1.0": (0.4,),
    "eye:16.0,2.0,0.0": (0.4,),
    "eye:0.0,0.09,4.0": (0.4,),
    "post": (0.5,),
    "glsl": (0.5,),
}
GL_CASES = {"default": (0.5,), "drop:snow": (0.5,), "still:": (0.1, 0.4)}


def digest(frame) -> str:
    return hashlib.sha256(np.ascontiguousarray(frame, np.float32).tobytes()).hexdigest()


def render_case(case, times):
    from softgl.scenes.pipeline import Renderer

    r = Renderer(_scene(case))
    out = []
    for t in times:
        timings = {}
        frame = r.render(t, timings)
        out.append((digest(frame), sorted(timings)))
    return out


def render_gl_case(gl, case, times):
    from softgl.reference.scene import GLColdPlace

    ref = GLColdPlace(gl, _scene(case))
    try:
        out = []
        for t in times:
            timings = {}
            frame = ref.render(t, timings)
            out.append((digest(frame), sorted(timings)))
        return out
    finally:
        ref.release()


def main() -> int:
    sys.path.insert(0, str(ROOT))
    from softgl.reference import open_reference

    gl = open_reference()
    record = {"host": host(),
              "softgl": {c: render_case(c, ts) for c, ts in CASES.items()},
              "llvmpipe": {c: render_gl_case(gl, c, ts) for c, ts in GL_CASES.items()}}
    DIGESTS.write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {DIGESTS}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
