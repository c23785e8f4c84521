#version 330
// Water vertex stage (paper section 2): a plane grid that rises, falls and
// swells with a combination of sines and cosines of position and time.

in vec2 in_xz;                 // grid position in world x, z

uniform mat4 u_view_proj;
uniform float u_time;
uniform float u_level;         // rest height of the water plane
uniform vec4 u_waves[4];       // per wave: direction x, direction z, wavenumber k, angular speed w
uniform vec4 u_wave_amp;       // amplitude of each wave

out vec3 v_world;

// Height of the swell above the rest level.  Even waves use sin, odd
// waves cos, each of the phase k * dot(d, xz) + w * t.
float swell(vec2 xz, float t) {
    float y = 0.0;
    for (int i = 0; i < 4; i++) {
        float phase = u_waves[i].z * dot(u_waves[i].xy, xz) + u_waves[i].w * t;
        y += u_wave_amp[i] * ((i % 2 == 0) ? sin(phase) : cos(phase));
    }
    return y;
}

void main() {
    vec3 p = vec3(in_xz.x, u_level + swell(in_xz, u_time), in_xz.y);
    v_world = p;
    gl_Position = u_view_proj * vec4(p, 1.0);
}
