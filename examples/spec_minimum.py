"""A grid shader on the least accurate GPU the GLSL ES 3.00 spec allows, and its fix.

    python examples/spec_minimum.py [out.png]     # default: renders/spec_minimum.png

``mod(x, y)`` is ``x - y * floor(x / y)``, and the spec lets ``x / y`` be
2.5 ULP off.  Where ``x`` is a multiple of ``y`` the quotient is a whole
number, and a GPU whose division lands just below it floors to one less:
``mod(32.0, 16.0)`` is 16, not 0.  A grid drawn where the remainder is 0
loses lines on such a GPU, and on a desktop GPU or llvmpipe (which divide
exactly here) nothing shows it.  ``compile_glsl(..., precision=
"spec-minimum")`` computes every bounded operation at the edge of its bound
(up or down by a hash of its inputs, as a pure function), so the lines go
missing here too; the integer version of the same grid is exact on any
conformant GPU, and renders the same in both builds.  Top: the float grid,
exact (left) and at spec-minimum (right); bottom: the integer grid, the same.
"""

import os
import sys

import numpy as np

import softgl
from softgl.image import save_image

GRID = """#version 300 es
precision highp float;
uniform vec2 u_resolution;
out vec4 fragColor;

void main() {
    vec2 cell = mod(gl_FragCoord.xy - 0.5, 16.0);     // 0 .. 15 across each 16-pixel cell
    float line = max(step(cell.x, 0.0), step(cell.y, 0.0));
    vec2 st = gl_FragCoord.xy / u_resolution;
    vec3 col = mix(vec3(0.10, 0.15, 0.30), vec3(0.90, 0.60, 0.30), st.x);
    fragColor = vec4(mix(col, vec3(1.0), line), 1.0);
}
"""

# the same grid from integer pixel coordinates: % on ints is exact
FIXED = GRID.replace(
    "vec2 cell = mod(gl_FragCoord.xy - 0.5, 16.0);     // 0 .. 15 across each 16-pixel cell",
    "vec2 cell = vec2(ivec2(gl_FragCoord.xy) % 16);      // exact on every conformant GPU")

size = (256, 128)
u = {"u_resolution": size}
exact = softgl.compile_glsl(GRID, filename="grid.frag").render(size, uniforms=u)
worst = softgl.compile_glsl(GRID, filename="grid.frag", precision="spec-minimum")
w = worst.render(size, uniforms=u)


def lines(img):
    """Grid columns and rows drawn (white the whole way along)."""
    white = (img[..., :3] == 1.0).all(axis=2)
    return int(white.all(axis=0).sum()), int(white.all(axis=1).sum())


print("grid lines (columns, rows) drawn with mod(): exact %s, spec-minimum %s" %
      (lines(exact), lines(w)))
fixed_exact = softgl.compile_glsl(FIXED, filename="grid_int.frag").render(size, uniforms=u)
fixed = softgl.compile_glsl(FIXED, filename="grid_int.frag", precision="spec-minimum")
f = fixed.render(size, uniforms=u)
print("grid lines drawn with integer %%: exact %s, spec-minimum %s" %
      (lines(fixed_exact), lines(f)))
print("largest difference elsewhere, integer grid: %.2e (the colour ramp's division)" %
      np.abs(f - fixed_exact).max())
# the first missing column's remainder, through the functions the spec-minimum build calls
from softgl.compiler import worstcase  # noqa: E402

x = next(np.float32(k) for k in range(16, size[0], 16)
         if worstcase.mod(np.float32(k), np.float32(16.0), 0) != 0)
print("at x = %g: mod(x, 16.0) is %g exact, %g at spec-minimum (x / 16 = %.9g there)" %
      (x, x - 16 * np.floor(x / 16), worstcase.mod(x, np.float32(16.0), 0),
       worstcase.div(x, np.float32(16.0), 0)))

img = np.concatenate([np.concatenate([exact, w], axis=1),
                      np.concatenate([fixed_exact, f], axis=1)], axis=0)[..., :3]
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("renders", "spec_minimum.png")
os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
print(save_image(out, img))
