#version 330
// Aurora borealis skybox: the GLSL original of softgl/shaders/aurora.py.
// The sky itself (the paper's march, the noise, the background) is in
// sky.glsl; this pass casts one view ray per fragment.
//
// Camera (softgl's conventions, identical on both sides):
//   ndc = gl_FragCoord.xy / u_resolution * 2 - 1
//   rd  = normalize(u_cam_fwd + ndc.x * u_aspect * u_tan_half_fov * u_cam_right
//                             + ndc.y * u_tan_half_fov * u_cam_up)

#include "sky.glsl"

uniform vec2 u_resolution;    // (W, H) in pixels
uniform vec3 u_ro;            // camera position in world units
uniform vec3 u_cam_right;     // orthonormal camera basis in world space
uniform vec3 u_cam_up;
uniform vec3 u_cam_fwd;
uniform float u_tan_half_fov; // tan(vertical field of view / 2)
uniform float u_aspect;       // W / H

out vec4 frag_color;

void main() {
    vec2 ndc = gl_FragCoord.xy / u_resolution * 2.0 - 1.0;
    vec3 rd = normalize(u_cam_fwd + ndc.x * u_aspect * u_tan_half_fov * u_cam_right
                                  + ndc.y * u_tan_half_fov * u_cam_up);
    frag_color = vec4(sky_color(u_ro, rd), 1.0);
}
