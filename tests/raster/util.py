"""Scene builders and coverage helpers shared by the raster tests."""

import numpy as np
from numba import njit

from softgl.framebuffer import Framebuffer
from softgl.raster import draw

W, H = 64, 48

# GLSL that draws flat triangles with their id in green and 1 in red
# (so an additive blend counts coverage in red).
ID_VS = """#version 330
in vec4 in_pos;
in float in_id;
flat out float v_id;
void main() { gl_Position = in_pos; v_id = in_id; }
"""
ID_FS = """#version 330
flat in float v_id;
out vec4 frag;
void main() { frag = vec4(1.0, v_id, 0.0, 1.0); }
"""


@njit
def count_fragment(v, x, y, uniforms):
    return (np.float32(1.0), np.float32(0.0), np.float32(0.0), np.float32(0.0))


def coverage_count(pos, idx, width=W, height=H, cull_back=False):
    """How many times the tiled rasterizer covers each pixel (additive forward draw)."""
    fb = Framebuffer(width, height, depth=False)
    draw(fb, pos, None, idx, count_fragment, (), blend="additive", depth_test=False,
         cull_back=cull_back)
    return fb.color[:, :, 0].astype(np.int64)


def window_to_clip(win, width=W, height=H, z=0.0, w=1.0):
    """(N, 2) GL window coordinates to (N, 4) float32 clip positions (z, w given)."""
    win = np.asarray(win, np.float64)
    w = np.broadcast_to(np.asarray(w, np.float64), (win.shape[0],))
    z = np.broadcast_to(np.asarray(z, np.float64), (win.shape[0],))
    x = (win[:, 0] / width * 2.0 - 1.0) * w
    y = (win[:, 1] / height * 2.0 - 1.0) * w
    return np.stack([x, y, z * w, w], 1).astype(np.float32)


def soup(n):
    """Indices of a triangle soup: triangle t is vertices 3t, 3t+1, 3t+2."""
    return np.arange(3 * n, dtype=np.int32).reshape(n, 3)


def gl_coverage(gl, pos, idx, width=W, height=H):
    """llvmpipe's coverage count and last-drawn triangle id per pixel (-1: none)."""
    ids = np.zeros((pos.shape[0], 1), np.float32)
    for t, tri in enumerate(idx):
        ids[tri] = t
    attrs = {"in_pos": pos, "in_id": ids}
    count = gl.render_mesh_blended(ID_VS, ID_FS, (width, height), attrs, idx, blend="additive")
    last = gl.render_mesh_blended(ID_VS, ID_FS, (width, height), attrs, idx, blend=None,
                                  clear=(0.0, -1.0, 0.0, 0.0))
    return count[:, :, 0].astype(np.int64), np.rint(last[:, :, 1]).astype(np.int64)


def random_clip_triangles(rng, n, spread=1.3, w_range=(1.0, 1.0), z_range=(-0.9, 0.9)):
    """n triangles with random clip coordinates (x, y within spread * w)."""
    w = rng.uniform(*w_range, 3 * n)
    xy = rng.uniform(-spread, spread, (3 * n, 2)) * w[:, None]
    z = rng.uniform(*z_range, 3 * n) * np.abs(w)
    return np.concatenate([xy, z[:, None], w[:, None]], 1).astype(np.float32), soup(n)
