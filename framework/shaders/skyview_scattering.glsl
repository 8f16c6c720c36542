// In-scattering from the per-frame sky-view table (Hillaire 2020; skyview_table.glsl) for a
// camera in the lower air (below SKYVIEW_MAX_ALTITUDE, framework/skyview.py): the lookup of
// bonus assignment C (in_scattering_skyview_table, skyview.glsl). Higher, and from space,
// where one table of directions cannot hold rays that enter the air at different points, the
// ray march of assignment 5 (in_scattering_lut).
#include "scattering_lut.glsl"
#include "skyview.glsl"
#include "skyview_table_texture.glsl"

uniform int u_skyview_in_use;        // 1: the table was built for this camera; 0: ray march

vec3 in_scattering_skyview(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                           int view_samples, out vec3 view_transmittance) {
    if (u_skyview_in_use == 0) {
        return in_scattering_lut(eye, dir, t_start, t_end, sun_dir, view_samples, view_transmittance);
    }
    return in_scattering_skyview_table(skyview_table_of_this_frame(), eye, dir, t_start, t_end, sun_dir,
                                       view_transmittance);
}

#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_skyview(eye, dir, t0, t1, u_sun_dir, u_view_samples, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_lut(p, u_sun_dir)
