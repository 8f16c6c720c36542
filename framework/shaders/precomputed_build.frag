#version 330 core
// Builds the single-scattering table J(r, mu, mu_s, nu) (precomputed_table.glsl) into a 2D
// atlas, one texel per fragment: x = nu slice * mu_s_size + mu_s texel, y = r texel * mu_size
// + mu texel, which read back row by row is the 3D texture's layout.
//
// Each texel is the ray march of assignment 5 (in_scattering_lut: the sum along the ray with
// the optical depths towards the sun and back from the D(h, mu) table, the planet's shadow
// tested per sample) for the texel's ray with u_build_samples samples, divided by its phase
// factor ESun (K_R F(theta, 0) + K_M F(theta, g)); the fourth channel is the ray's optical
// depth D from the table (optical_depth_between_lut).
#include "atmosphere.glsl"
#include "scattering_lut.glsl"
#include "scattered_sunlight.glsl"
#include "precomputed_table.glsl"

uniform int u_build_samples;          // samples along each table ray

layout(location = 0) out vec4 table_value;

// The ray's cosine mu and its length from radius r for the mu texture coordinate u_mu
// (the inverse of table_r_mu_coordinates).
vec2 texel_mu_and_length(float r, float u_mu) {
    float H = horizon_length();
    float rho = distance_to_horizon(r);
    float half_size = 0.5 * float(u_table_mu_size);
    if (u_mu < 0.5) {
        float d_min = r - u_planet_radius;
        float d = d_min + (rho - d_min) * texel_to_unit(1.0 - 2.0 * u_mu, half_size);
        float mu = d <= 0.0 ? -1.0 : clamp(-(rho * rho + d * d) / (2.0 * r * d), -1.0, 1.0);
        return vec2(mu, d);
    }
    float d_min = u_atmosphere_radius - r;
    float d = d_min + (rho + H - d_min) * texel_to_unit(2.0 * u_mu - 1.0, half_size);
    float mu = d <= 0.0 ? 1.0 : clamp((H * H - rho * rho - d * d) / (2.0 * r * d), -1.0, 1.0);
    return vec2(mu, d);
}

// mu_s for the texture coordinate u_mu_s (the inverse of table_mu_s_coordinate).
float texel_mu_s(float u_mu_s) {
    float d_min = u_atmosphere_radius - u_planet_radius;
    float d_max = horizon_length();
    float A = mu_s_scale();
    float x = texel_to_unit(u_mu_s, float(u_table_mu_s_size));
    float a = (A - x * A) / (1.0 + x * A);
    float d = d_min + min(a, A) * (d_max - d_min);
    return d <= 0.0 ? 1.0 : clamp((d_max * d_max - d * d) / (2.0 * u_planet_radius * d), -1.0, 1.0);
}

void main() {
    int mu_s_texel = int(gl_FragCoord.x) % u_table_mu_s_size;
    int nu_slice = int(gl_FragCoord.x) / u_table_mu_s_size;
    int mu_texel = int(gl_FragCoord.y) % u_table_mu_size;
    int r_texel = int(gl_FragCoord.y) / u_table_mu_size;

    float H = horizon_length();
    float rho = H * texel_to_unit((float(r_texel) + 0.5) / float(u_table_r_size), float(u_table_r_size));
    float r = sqrt(rho * rho + u_planet_radius * u_planet_radius);
    vec2 mu_and_length = texel_mu_and_length(r, (float(mu_texel) + 0.5) / float(u_table_mu_size));
    float mu = mu_and_length.x;
    float mu_s = texel_mu_s((float(mu_s_texel) + 0.5) / float(u_table_mu_s_size));
    float nu = -1.0 + 2.0 * float(nu_slice) / float(u_table_nu_size - 1);

    // The ray in the x-y plane from (0, r, 0); the sun at cosine mu_s with the vertical and,
    // as near as the two cosines allow, at cosine nu with the ray.
    float sin_mu = sqrt(max(1.0 - mu * mu, 0.0));
    float sin_mu_s = sqrt(max(1.0 - mu_s * mu_s, 0.0));
    nu = clamp(nu, mu * mu_s - sin_mu * sin_mu_s, mu * mu_s + sin_mu * sin_mu_s);
    vec3 start = vec3(0.0, r, 0.0);
    vec3 dir = vec3(sin_mu, mu, 0.0);
    float sun_x = sin_mu > 0.0 ? clamp((nu - mu * mu_s) / sin_mu, -1.0, 1.0) : 0.0;
    vec3 sun_dir = vec3(sun_x, mu_s, sqrt(max(1.0 - sun_x * sun_x - mu_s * mu_s, 0.0)));

    vec3 view_transmittance;
    vec3 radiance = in_scattering_lut(start, dir, 0.0, mu_and_length.y, sun_dir, u_build_samples,
                                      view_transmittance);
    float depth = optical_depth_between_lut(start, start + mu_and_length.y * dir);
    table_value = vec4(integral_of_radiance(radiance, dir, sun_dir), depth);
}
