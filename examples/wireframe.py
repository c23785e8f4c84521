"""A lit sphere with its edges drawn over it: triangles, then lines, in one depth buffer.

    python examples/wireframe.py [out.png]     # default: renders/wireframe.png

GL's hidden-line overlay: the faces are drawn with a polygon offset that
pushes their depths back a little, so the edges drawn after them
(``mode="lines"``, ``depth_func="lequal"``) win the depth test where they
lie on a visible face and lose it behind the sphere.  The equator is
drawn again as a line strip three pixels wide (its back half hidden).
"""

import os
import sys

import numpy as np
import softgl  # noqa: F401  (before Numba: softgl picks the SIMD width)
from numba import njit

from softgl import Camera, Framebuffer, draw, save_image
from softgl.glsl import clamp, dot3, normalize3

F32 = np.float32


def sphere(rings=10, segments=20):
    """Positions (unit normals too), counter-clockwise triangles and the unique edges."""
    theta = np.linspace(0.0, np.pi, rings + 1)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    pos = np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], -1).reshape(-1, 3)
    k = np.arange((rings + 1) * segments).reshape(rings + 1, segments)
    nxt = np.roll(k, -1, axis=1)
    quads = np.stack([k[:-1], k[1:], nxt[1:], nxt[:-1]], -1).reshape(-1, 4)
    tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]).astype(np.int32)
    edges = np.concatenate([np.stack([k[1:-1], nxt[1:-1]], -1).reshape(-1, 2),     # rings
                            np.stack([k[:-1], k[1:]], -1).reshape(-1, 2)])          # meridians
    return pos.astype(np.float32), tris, edges.reshape(-1).astype(np.int32), k[rings // 2]


@njit
def lit(v, x, y, u):
    n = normalize3((v[0], v[1], v[2]))
    d = F32(0.2) + F32(0.8) * clamp(dot3(n, u), F32(0.0), F32(1.0))
    return (F32(0.25) * d, F32(0.45) * d, F32(0.75) * d, F32(1.0))


@njit
def ink(v, x, y, u):
    return (u[0], u[1], u[2], F32(1.0))


def main(out=os.path.join("renders", "wireframe.png"), size=(400, 300)):
    w, h = size
    cam = Camera(eye=(0.9, 1.3, 3.2), target=(0.0, 0.0, 0.0), fov_y=40.0)
    pos, tris, edges, equator = sphere()
    clip = (np.c_[pos, np.ones(len(pos))] @ cam.view_projection(w / h).T).astype(np.float32)
    light = tuple(F32(c) for c in np.array([0.4, 0.8, 0.5]) / np.linalg.norm([0.4, 0.8, 0.5]))
    fb = Framebuffer(w, h)
    fb.clear((0.04, 0.04, 0.06, 1.0))
    draw(fb, clip, pos, tris, lit, light, cull="back", polygon_offset=(1.0, 1.0))
    draw(fb, clip, None, edges, ink, (F32(0.95), F32(0.9), F32(0.6)), mode="lines",
         depth_func="lequal")
    front = np.append(equator, equator[0]).astype(np.int32)
    draw(fb, clip, None, front, ink, (F32(1.0), F32(0.35), F32(0.2)), mode="line_strip",
         line_width=3, depth_func="lequal")
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    return save_image(out, fb.read()[..., :3])


if __name__ == "__main__":
    print(main(*sys.argv[1:2]))
