// The bench's floor (framework/bench/precomputed.py): render.frag with no in-scattering at all,
// the camera rays, the spheres and the terrain only, so that a method's frame time can be set
// beside the part of it that no scattering method can save.
#include "optical_depth_table.glsl"

vec3 no_in_scattering(out vec3 view_transmittance) {
    view_transmittance = vec3(1.0);
    return vec3(0.0);
}

#define IN_SCATTERING(eye, dir, t0, t1, view_t) no_in_scattering(view_t)
#define OPTICAL_DEPTH_TO_SUN(p) 0.0
