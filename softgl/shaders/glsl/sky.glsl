// The aurora sky as functions: included by aurora.frag (the skybox) and by
// water.frag (the sky along a reflected or refracted ray).  softgl's GLSL
// loader (softgl.shaders.glsl_source) expands the #include line; the
// uniforms below belong to every program that includes this file.
//
// After Thomson et al., "Shader Programming: A Really Cold Place", section 5:
// a 20-step ray march from the ray origin along the view direction samples a
// 2-D triangle-wave noise on a thin layer of heights; the samples are coloured
// by their step index, averaged and accumulated with a decaying weight, and
// the result is composited over a dark blue background.
//
// The paper prints the march (aurora(), lines marked "paper") and the call
// triNoise2d(p, 0.06).  Its listing is the one of the public "Auroras" shader
// (nimitz, 2017), and triNoise2d here is that shader's triangle noise: its
// formula and constants, written anew.  What the paper does not print is
// softgl's choice and can be switched off (ColdPlace(preset="paper") turns
// every one off): the gain, the smoothstep composite, the horizon fade, the
// horizon-to-zenith gradient and the violet glow band.
//
// The scene is in world units with y up and a camera a few units above y = 0;
// the march's layer sits at y = 0.8 in "sky units", so the ray origin is the
// camera position scaled by SKY_SCALE (the layer is 0.8 / SKY_SCALE = 40 world
// units up, far above any camera of the scene, and moving the camera gives a
// little parallax).

uniform float u_time;         // seconds
uniform float u_sky_gain;     // brightness of the accumulated curtains (paper: 1)
uniform float u_sky_soft;     // 1: smoothstep(0, 1.5, aurora) before compositing; 0: as is
uniform float u_sky_fade;     // 1: fade the aurora in over the lowest degrees; 0: a hard horizon
uniform float u_sky_gradient; // 1: horizon-to-zenith gradient; 0: one dark blue
uniform float u_sky_glow;     // 1: a violet glow band above the horizon; 0: none

const float SKY_SCALE = 0.02;    // world units -> sky units for the ray origin
const float NOISE_SPEED = 0.06;  // triNoise2d's time factor (the paper's 0.06)

// Triangle wave of period 1, kept inside [0.01, 0.49]: the distance of x's
// fraction from one half.  Continuous, so rounding differences never jump.
float tri(float x) {
    return clamp(abs(fract(x) - 0.5), 0.01, 0.49);
}

// Two triangle waves of a point, the second fed by the first.
vec2 tri2(vec2 p) {
    return vec2(tri(p.x) + tri(p.y), tri(p.y + tri(p.x)));
}

// The 2-D rotation matrix with columns (c, s) and (-s, c); the noise applies
// it as "v *= rot(a)", a row vector times the matrix (v turned by -a).
mat2 rot(float a) {
    float c = cos(a);
    float s = sin(a);
    return mat2(c, s, -s, c);
}

// The fixed turn between octaves (about 17 degrees), applied negated.
const mat2 OCTAVE_TURN = mat2(0.95534, 0.29552, -0.29552, 0.95534);

// Triangle-wave noise: five octaves.  Each bends the domain p by a
// triangle-wave displacement of a second, faster-growing copy bp of it (turned
// with time, so the pattern drifts), rescales p slightly by the sum so far,
// and adds the distance to a wiggly family of ridge lines.  rz is small only
// near where the octaves' ridges meet: the clamped inverse power turns those
// places into thin bright filaments and leaves the rest dark.
float triNoise2d(vec2 p, float spd) {
    float z = 1.8;     // this octave's ridge amplitude (scaled before use)
    float z2 = 2.5;    // the displacement's divisor
    float rz = 0.0;
    p *= rot(p.x * 0.06);
    vec2 bp = p;
    for (int k = 0; k < 5; k++) {
        vec2 dg = tri2(bp * 1.85) * 0.75;
        dg *= rot(u_time * spd);
        p -= dg / z2;
        bp *= 1.3;
        z2 *= 0.45;
        z *= 0.42;
        p *= 1.21 + (rz - 1.0) * 0.02;
        rz += tri(p.x + tri(p.y)) * z;
        p *= -OCTAVE_TURN;
    }
    return clamp(1.0 / pow(rz * 29.0, 1.3), 0.0, 0.55);
}

// The paper's ray march (section 5, listing lines 1-10), as printed, then the
// gain (softgl's; 1 in the paper preset).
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
    return col * u_sky_gain;
}

// The paper's "background color (in this case a dark blue)"; softgl's default
// look lightens it towards the horizon and adds a faint violet band there.
vec3 background(vec3 rd) {
    vec3 horizon = vec3(0.050, 0.045, 0.130);
    vec3 zenith = vec3(0.004, 0.008, 0.035);
    vec3 sky = mix(horizon, zenith, smoothstep(-0.05, 0.6, rd.y) * u_sky_gradient);
    float band = smoothstep(-0.02, 0.08, rd.y) * (1.0 - smoothstep(0.08, 0.4, rd.y));
    return sky + vec3(0.10, 0.02, 0.14) * (band * u_sky_glow);
}

// The sky's colour along the unit direction rd, seen from world position
// eye: the background, and above the horizon the aurora composited over it
// by its own alpha.
vec3 sky_color(vec3 eye, vec3 rd) {
    vec3 col = background(rd);
    if (rd.y > 0.0) {
        float fade = u_sky_fade > 0.5 ? smoothstep(0.0, 0.1, rd.y) : 1.0;
        vec4 aur = aurora(eye * SKY_SCALE, rd);
        if (u_sky_soft > 0.5) aur = smoothstep(vec4(0.0), vec4(1.5), aur);
        aur *= fade;
        col = col * (1.0 - aur.a) + aur.rgb;
    }
    return col;
}
