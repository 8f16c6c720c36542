#version 330 core
// Builds the horizon-aware optical-depth table (optical_depth_horizon_table.glsl), one texel
// per fragment: D / rho(h) from the texel's (r, mu) to the top of the atmosphere.
#include "atmosphere.glsl"
#include "optical_depth_horizon_table.glsl"
#include "quadrature.glsl"

uniform int u_table_samples;       // quadrature nodes along each table path
layout(location = 0) out vec4 table_value;

void main() {
    vec2 x = (gl_FragCoord.xy - 0.5) / (u_resolution - 1.0);       // (x_r, x_mu) in [0, 1]
    float top = horizon_distance(u_atmosphere_radius);
    float rho = x.x * top;
    float r = sqrt(rho * rho + u_planet_radius * u_planet_radius);
    float d_min = u_atmosphere_radius - r;
    float d = d_min + x.y * (rho + top - d_min);
    // mu from d: d^2 + 2 r mu d + r^2 - Ro^2 = 0, with Ro^2 - r^2 = top^2 - rho^2.
    float mu = d > 0.0 ? clamp((top * top - rho * rho - d * d) / (2.0 * r * d), -1.0, 1.0) : 1.0;
    vec3 start = vec3(0.0, r, 0.0);
    vec3 dir = vec3(sqrt(max(1.0 - mu * mu, 0.0)), mu, 0.0);
    float h0 = (r - u_planet_radius) / atmosphere_thickness();
    float sum = 0.0;
    for (int i = 0; i < u_table_samples; ++i) {
        vec3 p = start + quadrature_node(i, u_table_samples) * d * dir;
        // density relative to the start's: exp(-(h - h0) / H0)
        sum += exp(-(max(altitude(p), 0.0) - h0) / u_scale_height);
    }
    table_value = vec4(sum * d / (float(u_table_samples) * atmosphere_thickness()), 0.0, 0.0, 1.0);
}
