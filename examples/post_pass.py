"""The paper's frame with a pass of your own: a GLSL vignette and film grain after the snow.

    python examples/post_pass.py [out.png]     # default: renders/post_pass.png
"""
import os
import sys

import softgl

POST = """#version 330
uniform sampler2D u_frame;     // the frame so far, after the snow
uniform vec2 u_resolution;
uniform float u_time, u_grain;
out vec4 color;
float hash(vec2 p) { return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453); }
void main() {
    vec2 uv = gl_FragCoord.xy / u_resolution, d = uv - 0.5;
    vec3 c = texture(u_frame, uv).rgb * (1.0 - 0.8 * dot(d, d));            // vignette
    c += u_grain * (hash(gl_FragCoord.xy + fract(u_time) * 97.0) - 0.5);     // grain
    color = vec4(c, 1.0);
}
"""
post = softgl.PostPass(POST, uniforms={"u_grain": 0.04}, filename="grain.frag")
scene = softgl.ColdPlace(width=480, height=270, post=[post])
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("renders", "post_pass.png")
os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
print(softgl.save_image(out, softgl.Renderer(scene).render(1.5)[..., :3]))
