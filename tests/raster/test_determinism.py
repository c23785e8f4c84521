"""Images are bit-identical for 1 and 2 threads (tiles own their pixels).

Each run is a fresh interpreter with ``NUMBA_NUM_THREADS`` set, so the
parallel kernels are also loaded from the on-disk cache under a different
thread count than they may have been compiled with.
"""

import hashlib
import os
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent("""
    import hashlib
    import numpy as np
    from numba import njit
    from softgl.framebuffer import Framebuffer
    from softgl.raster import VisibilityBuffer, rasterize, draw, interpolate, triangle_setup
    from softgl.texture import Texture2D, texture

    @njit
    def shade(v, x, y, uniforms):
        r, g, b, a = texture(uniforms[0], v[0], v[1])
        return (r, g, b, np.float32(0.5))

    rng = np.random.default_rng(5)
    n = 400
    w = rng.uniform(0.3, 3.0, 3 * n)
    pos = np.concatenate([rng.uniform(-1.3, 1.3, (3 * n, 2)) * w[:, None],
                          (rng.uniform(-1.2, 1.2, 3 * n) * w)[:, None], w[:, None]], 1).astype(np.float32)
    idx = np.arange(3 * n, dtype=np.int32).reshape(n, 3)
    uv = rng.uniform(-1, 2, (3 * n, 2)).astype(np.float32)
    tex = Texture2D(rng.uniform(0, 1, (16, 16, 3)).astype(np.float32), mipmaps=True)
    vis = VisibilityBuffer(300, 200)
    rasterize(vis, pos, idx)
    vary = interpolate(vis, triangle_setup(pos, idx, 300, 200), idx, uv)
    fb = Framebuffer(300, 200)
    draw(fb, pos, uv, idx, shade, (tex.data,), blend="alpha")
    h = hashlib.sha256()
    for a in (vis.tri_id, vis.depth, vary, fb.color, fb.depth):
        h.update(np.ascontiguousarray(a).tobytes())
    print(h.hexdigest())
""")


def _run(threads):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True,
                         timeout=600, check=True)
    return out.stdout.strip().splitlines()[-1]


def test_one_and_two_threads_give_identical_images():
    one = _run(1)
    two = _run(2)
    assert len(one) == len(hashlib.sha256().hexdigest())
    assert one == two
