"""A GLSL ES sketch at mediump: how it looks on a GPU that computes mediump in half precision.

    python examples/mediump.py [out.png]     # default: renders/mediump.png

Book of Shaders sketches start with ``precision mediump float;``.  A
desktop GPU ignores it; a phone GPU (and Mesa's llvmpipe, which lowers
mediump arithmetic to 16-bit floats) computes in half precision, where the
usual ``fract(sin(dot(p, ...)) * 43758.5453)`` hash falls apart.
``compile_glsl(..., precision="mediump")`` shows that without the phone:
the left half of the image is softgl's default (float32), the right half
mediump.  Where llvmpipe is installed, both are compared with it.
"""

import os
import sys

import numpy as np

import softgl
from softgl.image import save_image

SKETCH = """#version 300 es
precision mediump float;
uniform vec2 u_resolution;
uniform float u_time;
out vec4 fragColor;

float hash(vec2 p) { return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453); }

float noise(vec2 p) {
    vec2 i = floor(p), f = fract(p);
    vec2 u = f * f * (3.0 - 2.0 * f);
    return mix(mix(hash(i), hash(i + vec2(1.0, 0.0)), u.x),
               mix(hash(i + vec2(0.0, 1.0)), hash(i + vec2(1.0, 1.0)), u.x), u.y);
}

void main() {
    vec2 st = gl_FragCoord.xy / u_resolution;
    float n = 0.0, amp = 0.5;
    vec2 p = st * 4.0 + u_time * 0.1;
    for (int k = 0; k < 4; k++) { n += amp * noise(p); p *= 2.0; amp *= 0.5; }
    vec3 col = mix(vec3(0.1, 0.2, 0.4), vec3(1.0, 0.9, 0.7), smoothstep(0.3, 0.7, n));
    col *= 0.8 + 0.2 * sin(st.x * 20.0 + u_time);
    fragColor = vec4(col, 1.0);
}
"""

size = (320, 180)
u = {"u_resolution": size, "u_time": 1.7}
full = softgl.compile_glsl(SKETCH, filename="fbm.frag")
half = softgl.compile_glsl(SKETCH, filename="fbm.frag", precision="mediump")
a, b = full.render(size, uniforms=u)[..., :3], half.render(size, uniforms=u)[..., :3]
print(f"float32 vs mediump: largest difference {np.abs(a - b).max():.3f}")

try:                                   # llvmpipe, where it is installed
    from softgl.compiler.reference import render_on_llvmpipe
    from softgl.reference import open_reference

    gl = open_reference()
except Exception:
    gl = None
if gl is not None:
    ref = render_on_llvmpipe(gl, full, size, uniforms=u)[..., :3]
    for name, img in (("float32", a), ("mediump", b)):
        d = np.abs(img - ref).max(axis=2)
        print(f"{name} vs llvmpipe: {100 * (d == 0).mean():.1f}% of pixels equal, "
              f"{100 * (d <= 1 / 255).mean():.1f}% within 1/255")

img = a.copy()
img[:, size[0] // 2:] = b[:, size[0] // 2:]
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("renders", "mediump.png")
os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
print(save_image(out, img))
