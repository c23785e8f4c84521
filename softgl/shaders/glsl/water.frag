#version 330
// Water fragment stage (paper section 2): reflection (eq. 1), refraction
// (eq. 2) and the Fresnel equations (3)-(5) mix reflected and refracted
// light by FR and 1 - FR.
//
// * Reflected light: a planar reflection target (the scene rendered from
//   the camera mirrored in the water plane) sampled in screen space, the
//   lookup offset by the normal's ripple, as three.js's Reflector does.
// * Refracted light: a depth-tinted water colour.  The refracted ray of
//   eq. 2 travels down to the lake bed (the terrain height under the
//   surface); the longer its path through the water, the more the bed
//   colour is absorbed towards the deep-water colour.

in vec3 v_world;

uniform float u_time;
uniform vec4 u_waves[4];
uniform vec4 u_wave_amp;
uniform vec2 u_resolution;
uniform vec3 u_eye;
uniform sampler2D u_reflection;   // mirrored-camera render, same size as the screen
uniform sampler2D u_height;       // the terrain height map (R), bilinear, clamp
uniform float u_terrain_size;
uniform float u_height_scale;
uniform float u_height_offset;
uniform float u_level;
uniform float u_eta1;             // index of refraction above the surface (air)
uniform float u_eta2;             // below it (water)
uniform float u_distortion;       // screen-space ripple offset of the reflection lookup
uniform vec3 u_bed_color;         // lit lake bed seen through clear water
uniform vec3 u_deep_color;        // colour of deep water
uniform vec3 u_absorption;        // per-channel absorption per world unit of path
uniform vec3 u_fog_color;
uniform float u_fog_density;

out vec4 frag_color;

// The analytic normal of the swell: N = normalize(-dy/dx, 1, -dy/dz).
vec3 swell_normal(vec2 xz, float t) {
    vec2 grad = vec2(0.0);
    for (int i = 0; i < 4; i++) {
        float phase = u_waves[i].z * dot(u_waves[i].xy, xz) + u_waves[i].w * t;
        float dphase = (i % 2 == 0) ? cos(phase) : -sin(phase);
        grad += u_wave_amp[i] * dphase * u_waves[i].z * u_waves[i].xy;
    }
    return normalize(vec3(-grad.x, 1.0, -grad.y));
}

// Eq. 2 (softgl.optics.refraction3): T = eta (I + cos_i N) - N sqrt(1 - eta^2 sin^2 theta_i),
// eta = eta1 / eta2, cos_i = -N.I; the zero vector past the critical angle.
vec3 refraction(vec3 I, vec3 N, float eta1, float eta2) {
    float eta = eta1 / eta2;
    float cos_i = -dot(N, I);
    float sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if (sin2_t > 1.0) return vec3(0.0);
    return eta * (I + cos_i * N) - N * sqrt(1.0 - sin2_t);
}

// Eqs. 3-5 (softgl.optics.fresnel_reflectance): FR = (FR_par + FR_perp) / 2 with
// cos_t from Snell's law; 1 past the critical angle.  Eq. 5 pairs eta1 with
// cos_i and eta2 with cos_t (Fresnel's s-polarised reflectance).
float fresnel_reflectance(float cos_i, float eta1, float eta2) {
    float c = clamp(cos_i, 0.0, 1.0);
    float eta = eta1 / eta2;
    float sin2_t = eta * eta * (1.0 - c * c);
    if (sin2_t >= 1.0) return 1.0;
    float cos_t = sqrt(1.0 - sin2_t);
    float r_par = (eta2 * c - eta1 * cos_t) / (eta2 * c + eta1 * cos_t);
    float r_perp = (eta1 * c - eta2 * cos_t) / (eta1 * c + eta2 * cos_t);
    return 0.5 * (r_par * r_par + r_perp * r_perp);
}

void main() {
    vec3 N = swell_normal(v_world.xz, u_time);
    vec3 I = normalize(v_world - u_eye);          // incidence vector, towards the surface

    vec3 T = refraction(I, N, u_eta1, u_eta2);
    float FR = fresnel_reflectance(-dot(N, I), u_eta1, u_eta2);

    // Reflected light: the mirrored scene in screen space, rippled by N.
    vec2 uv = gl_FragCoord.xy / u_resolution + N.xz * u_distortion;
    vec3 reflected = texture(u_reflection, uv).rgb;

    // Refracted light: absorbed along the refracted path to the lake bed.
    vec2 huv = vec2(v_world.x / u_terrain_size + 0.5, 0.5 - v_world.z / u_terrain_size);
    float bed = u_height_offset + u_height_scale * texture(u_height, huv).r;
    float depth = max(u_level - bed, 0.0);
    float path = depth / max(-T.y, 0.05);
    vec3 refracted = mix(u_deep_color, u_bed_color, exp(-u_absorption * path));

    vec3 color = FR * reflected + (1.0 - FR) * refracted;

    float dist = length(v_world - u_eye);
    float fog = 1.0 - exp(-u_fog_density * dist);
    frag_color = vec4(mix(color, u_fog_color, fog), 1.0);
}
