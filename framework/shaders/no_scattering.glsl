// The bench's floor (framework/bench/profile.py, precomputed.py): render.frag with no
// in-scattering and no transmittance along the view, everything else kept: the camera rays,
// the spheres, the terrain and the sunlight at the surface (one optical-depth read), so that a
// method's frame time can be set beside the part of it that no scattering method can save.
// The segment's ends stay in the output (times 1e-30, nothing a display shows), so that the
// compiler cannot drop the camera and the spheres in a view of the sky alone.
#include "optical_depth_table.glsl"

vec3 no_in_scattering(float t_start, float t_end, out vec3 view_transmittance) {
    view_transmittance = vec3(1.0);
    return vec3(1e-30 * (t_end - t_start));
}

#define IN_SCATTERING(eye, dir, t0, t1, view_t) no_in_scattering(t0, t1, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_table(altitude(p), dot(normalize(p), u_sun_dir))
