#version 330 core
// Builds the sky-view table (skyview_table.glsl) for the camera at u_eye, one texel per
// fragment: the ray march of assignment 5 (in_scattering_lut, N = u_view_samples, optical
// depths from the table, the planet's shadow) along the texel's direction, from the camera to
// the top of the atmosphere or to the ground, divided by its phase factor.
#include "atmosphere.glsl"
#include "scattering_lut.glsl"
#include "scattered_sunlight.glsl"
#include "skyview_table.glsl"

out vec4 table_value;

void main() {
    vec2 size = u_skyview_size;
    float u = texel_to_unit(gl_FragCoord.x / size.x, size.x);
    float v = gl_FragCoord.y / size.y;
    float half_rows = 0.5 * size.y;
    float r = length(u_eye);
    float horizon = u_horizon_zenith_angle;
    bool meets_ground = v < 0.5;
    float theta = meets_ground
        ? horizon + (PI - horizon) * pow(texel_to_unit(1.0 - 2.0 * v, half_rows), 2.0)
        : horizon * (1.0 - pow(texel_to_unit(2.0 * v - 1.0, half_rows), 2.0));
    float cos_phi = 1.0 - 2.0 * u * u;
    float sin_phi = sqrt(max(1.0 - cos_phi * cos_phi, 0.0));
    mat3 frame = u_skyview_frame;
    vec3 dir = normalize(cos(theta) * frame[0]
                         + sin(theta) * (cos_phi * frame[1] + sin_phi * frame[2]));

    // The segment as render.frag finds it; the lower half's horizon row is the limit of the
    // rays that meet the ground (the tangent point), the upper half's that of those that do not.
    vec2 air = ray_sphere(u_eye, dir, u_atmosphere_radius);
    float t_start = max(air.x, 0.0);
    float t_end = max(air.y, t_start);
    if (meets_ground) {
        float t_ground = ground_distance(u_eye, dir);
        t_end = t_ground >= 0.0 ? t_ground : sqrt(max(r * r - u_planet_radius * u_planet_radius, 0.0));
    }
    vec3 view_transmittance;
    vec3 radiance = in_scattering_lut(u_eye, dir, t_start, t_end, u_sun_dir, u_view_samples,
                                      view_transmittance);
    table_value = vec4(integral_of_radiance(radiance, dir, u_sun_dir), 1.0);
}
