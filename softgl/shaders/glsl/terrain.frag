#version 330
// Terrain fragment stage (paper section 3): normal-map bump mapping and
// the paper's clamp(dot(normal, light), 0, 1) lighting, "light" the unit
// vector towards the light's position; ambient and light colours for a cold
// night under auroras (the paper leaves them to "experiments"), and
// softgl's distance fog (u_fog_density = 0 turns it off).

in vec3 v_world;
in vec2 v_uv;
in vec3 v_normal;

uniform sampler2D u_normal_map;  // tangent-space normals encoded n * 0.5 + 0.5, repeat wrap
uniform float u_normal_tiling;   // normal-map repeats across the terrain
uniform float u_bump;            // 1 = the normal map's normal (the paper), 0 = geometric only
uniform vec3 u_light_pos;        // world position of the light
uniform vec3 u_light_color;
uniform vec3 u_ambient;
uniform vec3 u_albedo;           // snow
uniform vec3 u_eye;
uniform vec3 u_fog_color;
uniform float u_fog_density;     // 0 disables fog

out vec4 frag_color;

void main() {
    vec3 n_geom = normalize(v_normal);

    // Tangent frame on the height field: T follows +x (u), B follows -z (v).
    vec3 t = normalize(vec3(1.0, 0.0, 0.0) - n_geom * n_geom.x);
    vec3 b = cross(n_geom, t);

    vec3 n_map = texture(u_normal_map, v_uv * u_normal_tiling).rgb * 2.0 - 1.0;
    n_map = mix(vec3(0.0, 0.0, 1.0), n_map, u_bump);
    vec3 n = normalize(t * n_map.x + b * n_map.y + n_geom * n_map.z);

    vec3 light = normalize(u_light_pos - v_world);
    float diffuse = clamp(dot(n, light), 0.0, 1.0);
    vec3 color = u_albedo * (u_ambient + u_light_color * diffuse);

    float dist = length(v_world - u_eye);
    float fog = 1.0 - exp(-u_fog_density * dist);
    frag_color = vec4(mix(color, u_fog_color, fog), 1.0);
}
