#version 330
// Snow post-process (paper section 4): a full-screen pass over the colour
// attachment of the framebuffer the rest of the scene was rendered into.
// Every pixel starts from its scene texel and adds the soft discs of all
// particles; each particle is a signed-distance circle whose edge fades
// out with a smoothstep, so the flakes look semi-translucent.
//
// The loop body is the paper's, formula for formula, with one change: the
// paper's random function rnd(x) hashed a float (rnd(cos(j)), rnd(j)).
// That result depends on the last bit of cos(j) and of the hash's
// sin(x) * 43758.5453, which differ between GL implementations and CPUs.
// Here rnd hashes the integer particle index with a per-use salt
// (uint arithmetic, exact everywhere), so
//     paper rnd(cos(j))  ->  rnd(i, SALT_SPEED)
//     paper rnd(j)       ->  rnd(i, SALT_X)
// Both are uniform in [0, 1), independent per particle and per use, as
// the paper's were meant to be.
//
// Circles are measured in uv space, as in the paper: on a non-square
// screen they are ellipses stretched along the longer side.

uniform vec2 u_resolution;   // (rx, ry): the target size in pixels
uniform float u_time;        // seconds
uniform sampler2D u_scene;   // the scene's framebuffer texture
uniform int u_count;         // number of particles (paper: 200)
uniform float u_intensity;   // brightness added at a flake's centre (paper: 0.65)

out vec4 frag_color;

const uint SALT_SPEED = 0x51ED270Bu;   // salt of the paper's rnd(cos(j))
const uint SALT_X     = 0xA3C59AC3u;   // salt of the paper's rnd(j)

// A 32-bit integer hash: one step of a PCG-style linear congruential
// generator, then a data-dependent xorshift-multiply output permutation.
// A bijection on uint; every operation is exact modulo 2^32.
uint pcg_hash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Uniform random number in [0, 1) for particle i and one use (salt): the
// top 24 bits of the hash, which a float holds exactly.
float rnd(int i, uint salt) {
    return float(pcg_hash(uint(i) ^ salt) >> 8u) * (1.0 / 16777216.0);
}

vec2 uv;   // this pixel in [0, 1]^2, shared with drawCircle as in the paper

// Circle SDF with a soft edge: 1 at the centre, falling smoothly to
// exactly 0 at distance `radius` and beyond.
float drawCircle(vec2 center, float radius) {
    return 1.0 - smoothstep(0.0, radius, length(uv - center));
}

void main() {
    uv = gl_FragCoord.xy / u_resolution;
    // The scene's framebuffer texture, read at this pixel's own texel.
    frag_color = texture(u_scene, uv);

    for (int i = 0; i < u_count; i++) {
        float j = float(i);
        // How fast the particle falls (and how big it is).
        float speed = 0.01 + rnd(i, SALT_SPEED) * (0.7 + 0.5 * cos(j / (float(210) * 0.25)));
        // x: a random column, leaning with height and swaying slowly in time
        // (not wrapped: flakes may sit partly or wholly off screen);
        // y: falls at `speed` and wraps from the bottom back to the top.
        vec2 center = vec2((0.25 - uv.y) * 0.1 + rnd(i, SALT_X) + 0.1 * cos((u_time * 0.05) + sin(j)),
                           mod(sin(j) - speed * (u_time * 0.1 * (0.1 + 0.2)), 1.0));
        frag_color += vec4(u_intensity * drawCircle(center, 0.002 + speed * 0.012));
    }
}
