"""A mesh read from a file, drawn by a GLSL vertex + fragment program that softgl compiles.

    python examples/mesh_file.py [out.png] [mesh.obj|.ply|.stl|.glb]

Without a mesh file it writes a torus as an OBJ (positions, normals and
texture coordinates) next to the image and reads that back.  Needs
trimesh: pip install 'softgl[mesh]'.
"""

import math
import os
import sys

import numpy as np

import softgl
from softgl import transform

VERTEX = """#version 330
uniform mat4 u_model;
uniform mat4 u_view_proj;
in vec3 a_pos;
in vec3 a_normal;
in vec2 a_uv;
out vec3 v_normal;
out vec2 v_uv;
void main() {
    v_normal = mat3(u_model) * a_normal;
    v_uv = a_uv;
    gl_Position = u_view_proj * u_model * vec4(a_pos, 1.0);
}
"""

FRAGMENT = """#version 330
uniform vec3 u_light;
in vec3 v_normal;
in vec2 v_uv;
out vec4 color;

// A checkerboard in texture space, its edges smoothed over one pixel.
float checker(vec2 uv, float cells) {
    vec2 f = fract(uv * cells) - 0.5;
    vec2 w = fwidth(uv * cells);
    vec2 s = smoothstep(-w, w, f) * 2.0 - 1.0;
    return 0.5 - 0.5 * s.x * s.y;
}

void main() {
    vec3 n = normalize(v_normal);
    float diffuse = max(dot(n, normalize(u_light)), 0.0);
    vec3 base = mix(vec3(0.85, 0.35, 0.2), vec3(0.95, 0.9, 0.8), checker(v_uv, 8.0));
    color = vec4(base * (0.2 + 0.8 * diffuse), 1.0);
}
"""


def write_torus_obj(path, rings=48, sides=24, big=1.0, small=0.4):
    """A torus as OBJ text: one vertex per (ring, side) with its normal and uv, quads."""
    lines = ["# a torus written by examples/mesh_file.py"]
    for i in range(rings + 1):          # the seam's vertices twice, for the uvs
        a = 2 * math.pi * i / rings
        for j in range(sides + 1):
            b = 2 * math.pi * j / sides
            n = (math.cos(a) * math.cos(b), math.sin(b), math.sin(a) * math.cos(b))
            c = (big * math.cos(a), 0.0, big * math.sin(a))
            lines.append("v %.6f %.6f %.6f" % tuple(c[k] + small * n[k] for k in range(3)))
            lines.append("vn %.6f %.6f %.6f" % n)
            lines.append("vt %.6f %.6f" % (i / rings, j / sides))
    for i in range(rings):
        for j in range(sides):
            k = [1 + (i + di) * (sides + 1) + (j + dj) for di, dj in ((0, 0), (0, 1), (1, 1), (1, 0))]
            lines.append("f " + " ".join(f"{v}/{v}/{v}" for v in k))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path


def inputs(mesh, size):
    """The program's attributes and uniforms for ``mesh`` seen at ``size`` (matrices as
    (column, row) arrays, GLSL's layout)."""
    lo, hi = mesh.bounds
    centre, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2
    tilt, turn = math.radians(35.0), math.radians(20.0)
    rx = np.array([[1, 0, 0, 0], [0, math.cos(tilt), -math.sin(tilt), 0],
                   [0, math.sin(tilt), math.cos(tilt), 0], [0, 0, 0, 1]])
    ry = np.array([[math.cos(turn), 0, math.sin(turn), 0], [0, 1, 0, 0],
                   [-math.sin(turn), 0, math.cos(turn), 0], [0, 0, 0, 1]])
    fit = np.diag([1 / radius, 1 / radius, 1 / radius, 1.0])
    fit[:3, 3] = -centre / radius
    model = ry @ rx @ fit                       # centred, unit size, tilted towards the eye
    view = transform.look_at((0.0, 0.6, 2.6), (0.0, 0.0, 0.0))
    proj = transform.perspective(45.0, size[0] / size[1], 0.1, 10.0)
    attributes = {"a_pos": mesh.positions, "a_normal": mesh.normals,
                  "a_uv": mesh.uvs if mesh.uvs is not None
                  else np.zeros((mesh.positions.shape[0], 2), np.float32)}
    uniforms = {"u_model": np.ascontiguousarray(model.T, np.float32),
                "u_view_proj": np.ascontiguousarray((proj @ view).T, np.float32),
                "u_light": (0.4, 0.8, 0.5)}
    return attributes, uniforms


def main(argv):
    out = argv[1] if len(argv) > 1 else os.path.join("renders", "mesh_file.png")
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    path = argv[2] if len(argv) > 2 else write_torus_obj(os.path.splitext(out)[0] + ".obj")
    mesh = softgl.load_mesh(path)
    print(f"{path}: {mesh}")
    size = (400, 300)
    program = softgl.compile_glsl(FRAGMENT, VERTEX, filename="checker.frag",
                                  vertex_filename="mesh.vert", backend="soa")
    attributes, uniforms = inputs(mesh, size)
    img = program.draw(size, attributes, mesh.indices, uniforms=uniforms, cull_back=True,
                       clear=(0.08, 0.1, 0.14, 1.0))
    print(softgl.save_image(out, img[..., :3]))


if __name__ == "__main__":
    main(sys.argv)
