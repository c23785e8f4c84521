#version 330
// Aurora borealis skybox: the GLSL original of softgl/shaders/aurora.py.
//
// After Thomson et al., "Shader Programming: A Really Cold Place", section 5:
// a 20-step ray march from the ray origin along the view direction samples a
// 2-D triangle-wave noise on a thin layer of heights; the samples are coloured
// by their step index, averaged and accumulated with a decaying weight, and
// the result is composited over a dark blue gradient above the horizon.
//
// Camera (softgl's conventions, identical on both sides):
//   ndc = gl_FragCoord.xy / u_resolution * 2 - 1
//   rd  = normalize(u_cam_fwd + ndc.x * u_aspect * u_tan_half_fov * u_cam_right
//                             + ndc.y * u_tan_half_fov * u_cam_up)
// The scene is in world units with y up and a camera a few units above y = 0;
// the march's layer sits at y = 0.8 in "sky units", so the ray origin is the
// camera position scaled by SKY_SCALE (the layer is 0.8 / SKY_SCALE = 40 world
// units up, far above any camera of the scene, and moving the camera gives a
// little parallax).

uniform vec2 u_resolution;    // (W, H) in pixels
uniform float u_time;         // seconds
uniform vec3 u_ro;            // camera position in world units
uniform vec3 u_cam_right;     // orthonormal camera basis in world space
uniform vec3 u_cam_up;
uniform vec3 u_cam_fwd;
uniform float u_tan_half_fov; // tan(vertical field of view / 2)
uniform float u_aspect;       // W / H

out vec4 frag_color;

const float SKY_SCALE = 0.02;    // world units -> sky units for the ray origin
const float NOISE_SCALE = 2.5;   // sky units -> noise units
const float NOISE_SPEED = 0.06;  // triNoise2d's time factor (the paper's 0.06)
const float AURORA_GAIN = 1.8;   // brightness of the accumulated curtains

// Triangle wave of period 1: the distance from x to the nearest integer,
// 0 at integers and 0.5 half way between.  Continuous, so small rounding
// differences never jump.
float tri(float x) {
    return abs(x - floor(x + 0.5));
}

// A 2-D rotation by the angle a, as a column-major mat2 (columns (c, s) and
// (-s, c)): rot2(a) * v turns v counter-clockwise.
mat2 rot2(float a) {
    float c = cos(a);
    float s = sin(a);
    return mat2(c, s, -s, c);
}

// Between octaves the domain is turned by atan(3/4) (about 37 degrees) and
// scaled by 1.7, so the octaves' ridge lines cross instead of lining up.
const mat2 OCTAVE_STEP = mat2(0.8, 0.6, -0.6, 0.8) * 1.7;

// 2-D triangle-wave noise.  Five octaves; each one bends the domain by a
// triangle-wave displacement that is turned by a time-dependent angle (so
// the pattern folds and drifts slowly), then adds the triangle-wave distance
// to a wiggly family of ridge lines.  rz is small only near places where the
// ridges of all octaves nearly meet: the clamped inverse power turns those
// into thin bright filaments and leaves the rest dark.
float triNoise2d(vec2 p, float spd) {
    p *= NOISE_SCALE;
    float rz = 0.0;    // amplitude-weighted sum of ridge distances
    float amp = 1.0;   // this octave's ridge amplitude
    float bend = 1.0;  // this octave's displacement strength
    for (int k = 0; k < 5; k++) {
        float fk = float(k);
        // The displacement field, centred on zero (tri averages 0.25).
        vec2 d = vec2(tri(p.y * 0.9 + tri(p.x * 0.6)),
                      tri(p.x * 0.7 + tri(p.y * 0.5))) - 0.25;
        d = rot2(u_time * spd * (1.0 + 0.35 * fk) + fk) * d;
        p += d * bend;
        // Distance to the nearest ridge line p.x = n, the lines wiggled along p.y.
        rz += amp * tri(p.x + 0.5 * tri(p.y * 0.8));
        p = OCTAVE_STEP * p;
        amp *= 0.5;
        bend *= 0.7;
    }
    return clamp(1.0 / pow(rz * 16.0, 1.5), 0.0, 0.55);
}

// The paper's ray march (section 5, listing lines 1-10), as printed.
vec4 aurora(vec3 ro, vec3 rd) {
    vec4 col = vec4(0.0);
    vec4 avgCol = vec4(0.0);
    for (float i = 0.0; i < 20.0; i++) {
        // Step i hits the layer at height 0.8 + i^1.4 * 0.002; the divisor
        // rd.y * 2 + 0.4 stretches the march near the horizon less than a
        // true plane intersection would.
        float pt = ((0.8 + pow(i, 1.4) * 0.002) - ro.y) / (rd.y * 2.0 + 0.4);
        vec3 bpos = ro + pt * rd;
        vec2 p = bpos.zx;
        float rzt = triNoise2d(p, NOISE_SPEED);
        vec4 col2 = vec4(0.0, 0.0, 0.0, rzt);
        // Colour by depth into the layer: green low down, teal and purple higher.
        col2.rgb = (sin(1.0 - vec3(2.15, -0.5, 1.2) + i * 0.043) * 0.5 + 0.5) * rzt;
        avgCol = mix(avgCol, col2, 0.5);
        col += avgCol * exp2(-i * 0.065 - 2.5) * smoothstep(0.0, 5.0, i);
    }
    return col * AURORA_GAIN;
}

// Dark blue night sky, a little lighter at the horizon than at the zenith,
// with a faint violet glow in a band just above the horizon.
vec3 background(vec3 rd) {
    vec3 horizon = vec3(0.050, 0.045, 0.130);
    vec3 zenith = vec3(0.004, 0.008, 0.035);
    vec3 sky = mix(horizon, zenith, smoothstep(-0.05, 0.6, rd.y));
    float band = smoothstep(-0.02, 0.08, rd.y) * (1.0 - smoothstep(0.08, 0.4, rd.y));
    return sky + vec3(0.10, 0.02, 0.14) * band;
}

void main() {
    vec2 ndc = gl_FragCoord.xy / u_resolution * 2.0 - 1.0;
    vec3 rd = normalize(u_cam_fwd + ndc.x * u_aspect * u_tan_half_fov * u_cam_right
                                  + ndc.y * u_tan_half_fov * u_cam_up);
    vec3 ro = u_ro * SKY_SCALE;

    vec3 col = background(rd);
    // Aurora only above the horizon, faded in over the lowest few degrees.
    if (rd.y > 0.0) {
        float fade = smoothstep(0.0, 0.1, rd.y);
        vec4 aur = smoothstep(vec4(0.0), vec4(1.5), aurora(ro, rd)) * fade;
        col = col * (1.0 - aur.a) + aur.rgb;
    }
    frag_color = vec4(col, 1.0);
}
