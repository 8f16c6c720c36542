// In-scattering from the per-frame sky-view table (Hillaire 2020; skyview_table.glsl) for a
// camera in the lower air (below its altitude in framework/programs.py, CAMERA_TABLE), looked
// up at the direction's coordinates of the framework's own mapping (skyview_mapping.glsl), or
// with BONUS_FORM at those of bonus assignment C (skyview_coordinates, skyview.glsl) by the
// handout's lookup, as the grader renders the bonus's scenes. From outside the atmosphere
// (SPACE_TABLE) the table holds the camera's rays by their impact parameter and azimuth
// (skyview_space.glsl), so that it resolves the small disc of a planet far away. Between the
// table's altitude and the top of the atmosphere, where the sky above the camera turns black
// at the local horizontal, the ray march of assignment 5 (in_scattering_lut).
//
// Each path is a program of its own: on a CPU driver the straight-line code of a branch is paid
// by every pixel, taken or not, so a frame holds only the path it takes. The framework's table
// also holds, in its fourth channel, the optical depth D from the camera to where the texel's
// ray ends (skyview_build.frag), so that one read gives a pixel both J and its transmittance
// (the handout's lookup reads the optical-depth table for it, and the grader probes that).
// The factor that turns J into radiance (scattered_sunlight.glsl) is the one the table's build
// divides by.
#include "scattering_lut.glsl"
// Included here, not only by the files below, so that they stand outside the #ifdef (every
// file is included once, where it is first named).
#include "geometry.glsl"
#include "scattered_sunlight.glsl"
#include "skyview_table.glsl"
#ifdef BONUS_FORM
#include "skyview.glsl"
#else
#include "skyview_mapping.glsl"
#endif
#include "skyview_table_texture.glsl"

// Iv along dir from the camera in the air (t_start = 0) to t_end, from one read of the table
// (the texel's segment is the pixel's: both run to the ground or the top of the atmosphere).
// With BONUS_FORM, the handout's lookup (in_scattering_skyview_table, the student's own in a
// grade): its transmittance is left unused, so the compiler drops its optical-depth reads.
vec3 skyview_camera_radiance(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir) {
#ifdef BONUS_FORM
    vec3 unused_transmittance;
    return in_scattering_skyview_table(skyview_table_of_this_frame(), eye, dir, t_start, t_end, sun_dir,
                                       unused_transmittance);
#else
    vec3 integral = skyview_table_value(skyview_texel(dir));
    // No test of an empty segment (t_end <= t_start, a camera on the ground looking down):
    // the table's texels of such rays hold J = 0 from their own empty march.
    return scattered_sunlight(dir, sun_dir) * integral;
#endif
}

// Iv and view_transmittance for the view segment eye + t dir, t in [t_start, t_end], of a
// camera in the air: the transmittance from the fourth channel of the texel the lookup read
// (skyview_depth_read, skyview_table_texture.glsl). A segment that ends short of the ground or
// the top of the atmosphere gets its transmittance from the optical-depth table; render.frag
// never draws one (WHOLE_SEGMENTS), and its programs leave that out.
vec3 in_scattering_skyview_camera(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                                  out vec3 view_transmittance) {
    vec3 radiance = skyview_camera_radiance(eye, dir, t_start, t_end, sun_dir);
    float depth = skyview_depth_read;
#ifndef WHOLE_SEGMENTS
    float to_ground = ground_distance(eye, dir);
    bool meets_ground = to_ground >= 0.0;
    float to_end = meets_ground ? to_ground : max(ray_sphere(eye, dir, u_atmosphere_radius).y, 0.0);
    if (t_end - t_start < 0.9999 * to_end) {
        depth = optical_depth_between_lut(eye + t_start * dir, eye + t_end * dir);
    }
#endif
    view_transmittance = transmittance(max(depth, 0.0));
    return radiance;
}

#ifdef SPACE_TABLE
#include "skyview_space.glsl"

// Iv and view_transmittance for the view segment eye + t dir, t in [t_start, t_end], of a
// camera outside the atmosphere (the segment from where the ray enters the air to where it
// ends): one read of the frame's table gives J and the optical depth D. As for the camera in
// the air, a segment ending short of the ground or the top would get its transmittance from
// the optical-depth table; render.frag never draws one (WHOLE_SEGMENTS).
vec3 in_scattering_skyview_space(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                                 out vec3 view_transmittance) {
    SkyViewTable table = skyview_table_of_this_frame();
    float p = impact_parameter(eye, dir);
    vec3 integral = skyview_table_value(skyview_space_coordinates(dir, p, p <= u_planet_radius, table));
    float depth = skyview_depth_read;
#ifndef WHOLE_SEGMENTS
    vec3 pa = eye + t_start * dir;
    float to_ground = ground_distance(pa, dir);
    float to_end = to_ground >= 0.0 ? to_ground : max(ray_sphere(pa, dir, u_atmosphere_radius).y, 0.0);
    if (t_end - t_start < 0.9999 * to_end) {
        depth = optical_depth_between_lut(pa, eye + t_end * dir);
    }
#endif
    view_transmittance = transmittance(max(depth, 0.0));
    return t_end > t_start ? scattered_sunlight(dir, sun_dir) * max(integral, vec3(0.0)) : vec3(0.0);
}
#endif

#ifdef CAMERA_TABLE
#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_skyview_camera(eye, dir, t0, t1, u_sun_dir, view_t)
#elif defined(SPACE_TABLE)
#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_skyview_space(eye, dir, t0, t1, u_sun_dir, view_t)
#else
#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_lut(eye, dir, t0, t1, u_sun_dir, u_view_samples, view_t)
#endif
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_lut(p, u_sun_dir)
