#version 330 core
// Builds the sky-view table (skyview_table.glsl) for the camera at u_eye, one texel per
// fragment: along the direction of the texel's centre (skyview_texel_direction, the framework's
// mapping, skyview_mapping.glsl; with SPACE_TABLE, a camera outside the atmosphere,
// skyview_space.glsl's, each segment starting where its ray enters the air), from the camera
// to the top of the atmosphere or to the ground, the framework's march (skyview_march.glsl,
// N = u_view_samples): J, without its phase factor, and in the fourth channel the optical
// depth D of the same segment, the pixel's transmittance. With BONUS_FORM (bonus assignment
// C's mapping, skyview_direction, as the grader draws it) the march is assignment 5's
// (in_scattering_lut, and optical_depth_between_lut for D), its radiance divided by the factor
// the lookup multiplies by (scattered_sunlight.glsl).
#include "atmosphere.glsl"
#include "scattering_lut.glsl"
#include "scattered_sunlight.glsl"
#include "geometry.glsl"
// Included here, not only by the files below, so that it stands outside the #ifdef (every
// file is included once, where it is first named).
#include "skyview_table.glsl"
#ifdef SPACE_TABLE
#include "skyview_space.glsl"
#elif defined(BONUS_FORM)
#include "skyview.glsl"
#else
#include "skyview_mapping.glsl"
#endif
#include "skyview_table_texture.glsl"
#include "skyview_march.glsl"

layout(location = 0) out vec4 table_value;

void main() {
    SkyViewTable table = skyview_table_of_this_frame();
    vec2 coordinates = gl_FragCoord.xy / table.size;
    bool meets_ground = coordinates.y < 0.5;
#ifdef SPACE_TABLE
    float p;
    vec3 dir = skyview_space_direction(coordinates, u_eye, table, p);
    // The segment from the ray's impact parameter: the point nearest the centre lies
    // sqrt(|eye|^2 - p^2) along the ray, and a sphere of radius R >= p crosses the ray
    // sqrt(R^2 - p^2) either side of it (differences of squares as products). The ray enters
    // the air at the top; the lower half's rays (p < Ri) end on the ground, the others leave.
    float r = length(u_eye);
    float to_nearest = sqrt(max((r - p) * (r + p), 0.0));
    float in_air = sqrt(max((u_atmosphere_radius - p) * (u_atmosphere_radius + p), 0.0));
    float in_ground = sqrt(max((u_planet_radius - p) * (u_planet_radius + p), 0.0));
    float t_start = to_nearest - in_air;
    float t_end = to_nearest + (meets_ground ? -in_ground : in_air);
    table_value = skyview_march(u_eye + t_start * dir, dir, t_end - t_start, u_sun_dir, u_view_samples,
                                meets_ground, true);
#else
#ifdef BONUS_FORM
    vec3 dir = skyview_direction(coordinates, table);
#else
    vec3 dir = skyview_texel_direction(coordinates, table.frame);
#endif
    // The segment as render.frag finds it, from the camera; the lower half's horizon row is the
    // limit of the rays that meet the ground (the tangent point), the upper half's that of
    // those that do not.
    float r = length(u_eye);
    float to_tangent = sqrt(max(r * r - u_planet_radius * u_planet_radius, 0.0));
    vec2 air = ray_sphere(u_eye, dir, u_atmosphere_radius);
    float t_start = max(air.x, 0.0);
    float t_end = max(air.y, t_start);
    float t_ground = meets_ground ? ground_distance(u_eye, dir) : -1.0;
    if (meets_ground) {
        t_end = t_ground >= 0.0 ? t_ground : to_tangent;
    }
#ifdef BONUS_FORM
    vec3 view_transmittance;
    vec3 radiance = in_scattering_lut(u_eye, dir, t_start, t_end, u_sun_dir, u_view_samples,
                                      view_transmittance);
    float depth = optical_depth_between_lut(u_eye + t_start * dir, u_eye + t_end * dir);
    table_value = vec4(integral_of_radiance(radiance, dir, u_sun_dir), depth);
#else
    table_value = skyview_march(u_eye + t_start * dir, dir, t_end - t_start, u_sun_dir, u_view_samples,
                                t_ground >= 0.0, false);
#endif
#endif
}
