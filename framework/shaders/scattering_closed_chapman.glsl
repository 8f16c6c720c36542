// The closed form for every ray: the handout's bonus assignment B (closed_form_all.glsl),
// whose in_scattering_chapman runs the outer sum over the sunlit parts of the view segment
// (bonus A's shadow_interval) with the optical depths from the Chapman function, for upward
// rays and, by the Chapman identity, for rays that head down and miss the planet.
#include "closed_form_all.glsl"

#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_chapman(eye, dir, t0, t1, u_sun_dir, u_view_samples, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_chapman(p, u_sun_dir)
