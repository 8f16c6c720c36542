// The slow integral with the view segment split at the planet's shadow: the handout's bonus
// assignment A (shadow_split.glsl), whose in_scattering_slow_split runs the nested sums of
// assignment 4 over the sunlit parts of the view segment only.
#include "shadow_split.glsl"

#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_slow_split(eye, dir, t0, t1, u_sun_dir, u_view_samples, u_light_samples, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_to_sun_split(p, u_sun_dir, u_light_samples)
