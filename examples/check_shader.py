"""Finding a shader's undefined behaviour with softgl's sanitizer, and fixing it.

    python examples/check_shader.py [out.png]     # default: renders/check_shader.png

A lit sphere written the quick way has two bugs that a GPU hides or shows
as black speckles: ``sqrt(1.0 - d2)`` outside the disc, and
``pow(dot(r, v), 24.0)`` where the highlight's cosine is negative.
``Program.check`` names the line, the pixels and an example of each
(``softgl check FILE`` prints the same), ``Program.trace`` shows what
happened at the example pixel (``softgl debug FILE --pixel X,Y``), and the
fixed shader checks clean.
"""

import os
import sys

import numpy as np

import softgl
from softgl.image import save_image

BUGGY = """#version 330
uniform vec2 u_resolution;
uniform vec3 u_light;
out vec4 color;

vec3 shade(vec3 n, vec3 l, vec3 v) {
    vec3 r = reflect(-l, n);
    float diffuse = max(dot(n, l), 0.0);
    float spec = pow(dot(r, v), 24.0);
    return vec3(0.1, 0.25, 0.6) * diffuse + vec3(spec);
}

void main() {
    vec2 p = (2.0 * gl_FragCoord.xy - u_resolution) / u_resolution.y;
    float d2 = dot(p, p);
    vec3 n = vec3(p, sqrt(1.0 - d2));
    color = vec4(shade(normalize(n), normalize(u_light), vec3(0.0, 0.0, 1.0)), 1.0);
}
"""

FIXED = BUGGY.replace(
    "    float spec = pow(dot(r, v), 24.0);",
    "    float spec = pow(max(dot(r, v), 0.0), 24.0);").replace(
    "    vec3 n = vec3(p, sqrt(1.0 - d2));",
    "    if (d2 > 1.0) { color = vec4(0.02, 0.02, 0.05, 1.0); return; }\n"
    "    vec3 n = vec3(p, sqrt(1.0 - d2));")

size = (320, 180)
u = {"u_resolution": size, "u_light": (-0.5, 0.6, 0.8)}

buggy = softgl.compile_glsl(BUGGY, filename="sphere.frag")
report = buggy.check(size, uniforms=u)
print(report)
nan = np.isnan(buggy.render(size, uniforms=u)).any(axis=2)
print(f"NaN pixels in the buggy render: {int(nan.sum())}")
try:                                   # the same shader on Mesa's llvmpipe, where it is installed
    from softgl.compiler.reference import render_on_llvmpipe
    from softgl.reference import open_reference

    gl = open_reference()
except Exception:                      # no GL here: the rest of the example does not need it
    gl = None
if gl is not None:
    gl_nan = np.isnan(render_on_llvmpipe(gl, buggy, size, uniforms=u)).any(axis=2)
    # undefined results look different on each implementation: llvmpipe shows the
    # sqrt bug's pixels black, not NaN, so it hides where a phone GPU might not
    print(f"NaN pixels on llvmpipe: {int(gl_nan.sum())}, all of them NaN in softgl too: "
          f"{bool((gl_nan <= nan).all())}")

# what happened at the pow finding's example pixel: every assignment and call, in order
print(buggy.trace(report.findings[0].example, size, uniforms=u))

fixed = softgl.compile_glsl(FIXED, filename="sphere_fixed.frag")
again = fixed.check(size, uniforms=u)
print(again)
assert not report.clean and again.clean

img = fixed.render(size, uniforms=u)
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("renders", "check_shader.png")
os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
print(save_image(out, img[..., :3]))
