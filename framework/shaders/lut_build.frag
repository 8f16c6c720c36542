#version 330 core
// Builds the optical-depth table (see optical_depth_table.glsl), one texel per fragment.
#include "atmosphere.glsl"
#include "ray_sphere.glsl"

uniform int u_table_samples;       // midpoint samples along each table path
layout(location = 0) out vec4 table_value;

void main() {
    vec2 size = u_resolution;
    float h = (gl_FragCoord.x - 0.5) / (size.x - 1.0);
    float mu = 2.0 * (gl_FragCoord.y - 0.5) / (size.y - 1.0) - 1.0;
    vec3 start = vec3(0.0, u_planet_radius + h * atmosphere_thickness(), 0.0);
    vec3 dir = vec3(sqrt(max(1.0 - mu * mu, 0.0)), mu, 0.0);
    float length_to_top = max(ray_sphere(start, dir, u_atmosphere_radius).y, 0.0);
    vec3 step = dir * (length_to_top / float(u_table_samples));
    float sum = 0.0;
    for (int i = 0; i < u_table_samples; ++i) {
        vec3 p = start + (float(i) + 0.5) * step;
        sum += exp(-max(altitude(p), 0.0) / u_scale_height);
    }
    table_value = vec4(sum * length(step) / atmosphere_thickness(), 0.0, 0.0, 1.0);
}
