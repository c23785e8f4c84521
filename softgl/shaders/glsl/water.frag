#version 330
// Water fragment stage (paper section 2): reflection (eq. 1), refraction
// (eq. 2) and the Fresnel equations (3)-(5) mix the reflected and the
// refracted light by FR and 1 - FR.
//
// * Reflected light, along R = reflect(I, N) (eq. 1) with the swell's
//   normal N: where R meets the terrain on the eye's side of the water, the
//   planar reflection target (the terrain drawn from the camera mirrored in
//   the water's rest plane, alpha = coverage); where it does not, the sky,
//   evaluated along R itself (sky.glsl), i.e. the true reflection of the
//   aurora in the wavy surface.  The target is read where R points: the
//   point P + R * u_lookup_distance projected by the mirrored camera.  The
//   approximation that remains: the distance to what R meets is taken to be
//   u_lookup_distance, and the lookup strays at most u_max_offset (in uv)
//   from the fragment's own pixel.
// * Refracted light, along T (eq. 2): the refraction target (the terrain on
//   the far side of the water, the lake bed seen from above, drawn by the
//   camera with its near plane at the swell's crests) read where T meets the
//   bed: P + T * path projected by the camera, path the refracted ray's
//   length down to the bed (the bed's depth under P from the height map over
//   -T.y); the bed's colour is absorbed along that path towards the deep
//   water colour.
// * Seen from below the water (an eye under the rest plane) the roles turn
//   over: N and the indices are flipped, R goes down to the lake bed (the
//   reflection target then holds the terrain below the water) and T up into
//   the air: the terrain above it (refraction target) or the sky along T.

#include "sky.glsl"

in vec3 v_world;

uniform vec4 u_waves[4];
uniform vec4 u_wave_amp;
uniform vec2 u_resolution;
uniform vec3 u_eye;
uniform mat4 u_view_proj;          // the camera (its x, y and w rows place the refraction lookup)
uniform mat4 u_mirror_view_proj;   // the mirrored camera (places the reflection lookup)
uniform sampler2D u_reflection;    // terrain seen in the mirror, rgb premultiplied, a = coverage
uniform sampler2D u_refraction;    // terrain beyond the water, rgb premultiplied, a = coverage
uniform sampler2D u_height;        // the terrain height map (R), bilinear, clamp
uniform float u_terrain_size;
uniform float u_height_scale;
uniform float u_height_offset;
uniform float u_level;
uniform float u_eta1;              // index of refraction above the surface (air)
uniform float u_eta2;              // below it (water)
uniform float u_lookup_distance;   // assumed distance to what a reflected ray meets
uniform float u_max_offset;        // largest uv offset of a lookup from the own pixel
uniform float u_sky_on;            // 1: rays that miss the terrain see the sky; 0: black
uniform vec3 u_deep_color;         // colour of deep water
uniform vec3 u_absorption;         // per-channel absorption per world unit of path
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

// Eq. 1 (softgl.optics.reflect3): R = I - 2 (N.I) N.
vec3 reflection(vec3 I, vec3 N) {
    return I - 2.0 * dot(N, I) * N;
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

// Where a target drawn with view_proj shows the world point p, as a uv no
// further than u_max_offset from this fragment's own uv.
vec2 lookup(mat4 view_proj, vec3 p, vec2 frag_uv) {
    vec4 q = view_proj * vec4(p, 1.0);
    vec2 off = q.w > 1e-6 ? q.xy / q.w * 0.5 + 0.5 - frag_uv : vec2(0.0);
    return frag_uv + clamp(off, -u_max_offset, u_max_offset);
}

void main() {
    vec3 N = swell_normal(v_world.xz, u_time);
    vec3 I = normalize(v_world - u_eye);          // incidence vector, towards the surface
    bool under = u_eye.y < u_level;
    float eta1 = under ? u_eta2 : u_eta1;
    float eta2 = under ? u_eta1 : u_eta2;
    if (under) N = -N;

    vec3 R = reflection(I, N);
    vec3 T = refraction(I, N, eta1, eta2);
    float FR = fresnel_reflectance(-dot(N, I), eta1, eta2);

    // The refracted ray's path through the water, down to the lake bed.
    vec2 huv = vec2(v_world.x / u_terrain_size + 0.5, 0.5 - v_world.z / u_terrain_size);
    float bed = u_height_offset + u_height_scale * texture(u_height, huv).r;
    float depth = max(u_level - bed, 0.0);
    float path = depth / max(-T.y, 0.05);

    vec2 frag_uv = gl_FragCoord.xy / u_resolution;
    vec4 mirrored = texture(u_reflection,
                            lookup(u_mirror_view_proj, v_world + R * u_lookup_distance, frag_uv));
    vec4 beyond = texture(u_refraction,
                          lookup(u_view_proj, v_world + T * (under ? u_lookup_distance : path),
                                 frag_uv));
    // One sky direction per fragment: R from above, T (when it leaves the
    // water) from below; the other ray meets deep water.
    vec3 sky_dir = (under && T.y > 0.0) ? T : R;
    vec3 sky = u_sky_on > 0.5 ? sky_color(u_eye, normalize(sky_dir)) : vec3(0.0);

    vec3 reflected = mirrored.rgb + (1.0 - mirrored.a) * (under ? u_deep_color : sky);
    vec3 seen = beyond.rgb + (1.0 - beyond.a) * (under ? sky : u_deep_color);
    vec3 refracted = under ? seen : mix(u_deep_color, seen, exp(-u_absorption * path));

    vec3 color = FR * reflected + (1.0 - FR) * refracted;

    float dist = length(v_world - u_eye);
    float fog = 1.0 - exp(-u_fog_density * dist);
    frag_color = vec4(mix(color, u_fog_color, fog), 1.0);
}
