#version 330
// Terrain vertex stage (paper section 3): a grid displaced by a height map.
//
// Each vertex reads the height map at its own texel and averages the
// (2r+1) x (2r+1) neighbourhood around it, which smooths the rugged edges
// of the raw map.  The geometric normal comes from central differences of
// the averaged heights one texel to each side.

in vec2 in_uv;                 // grid coordinate in [0, 1]^2; v = 0 is the south edge

uniform mat4 u_view_proj;      // world -> clip
uniform sampler2D u_height;    // heights in [0, 1] (R channel), v = 0 the bottom row
uniform int u_radius;          // neighbourhood half-size r (1 gives 3x3)
uniform float u_size;          // world extent of the terrain square (x and z)
uniform float u_height_scale;  // world height of a map value of 1
uniform float u_height_offset; // world height of a map value of 0

out vec3 v_world;
out vec2 v_uv;
out vec3 v_normal;

// Mean of the (2r+1)^2 texels around `texel`, clamped at the map's edges.
float average_height(ivec2 texel, ivec2 size) {
    float sum = 0.0;
    for (int dy = -u_radius; dy <= u_radius; dy++) {
        for (int dx = -u_radius; dx <= u_radius; dx++) {
            ivec2 t = clamp(texel + ivec2(dx, dy), ivec2(0), size - 1);
            sum += texelFetch(u_height, t, 0).r;
        }
    }
    float n = float(2 * u_radius + 1);
    return sum / (n * n);
}

void main() {
    ivec2 size = textureSize(u_height, 0);
    ivec2 texel = ivec2(floor(in_uv * vec2(size - 1) + 0.5));
    float h = average_height(texel, size);
    float hx0 = average_height(texel - ivec2(1, 0), size);
    float hx1 = average_height(texel + ivec2(1, 0), size);
    float hz0 = average_height(texel - ivec2(0, 1), size);   // one texel south
    float hz1 = average_height(texel + ivec2(0, 1), size);   // one texel north

    // World position: u grows with +x, v grows towards -z (north).
    vec3 p = vec3((in_uv.x - 0.5) * u_size,
                  u_height_offset + u_height_scale * h,
                  (0.5 - in_uv.y) * u_size);

    // Slopes in world units; north is -z, so dh/dz = -(hz1 - hz0) / (2 step).
    vec2 step_world = u_size / vec2(size - 1);
    float dhdx = u_height_scale * (hx1 - hx0) / (2.0 * step_world.x);
    float dhdz = -u_height_scale * (hz1 - hz0) / (2.0 * step_world.y);
    v_normal = normalize(vec3(-dhdx, 1.0, -dhdz));

    v_world = p;
    v_uv = in_uv;
    gl_Position = u_view_proj * vec4(p, 1.0);
}
