// In-scattering from the precomputed single-scattering table (Bruneton and Neyret 2008;
// precomputed_table.glsl), and transmittance from the optical-depth table of assignment 5.
//
// The table gives J for a ray from a point to where the ray ends (the top of the atmosphere
// or the ground), so a view segment that ends there is one lookup at its start. A segment
// that ends in the air, at pb, is the subtraction trick of the LUT once more, now for the
// in-scattering rather than the optical depth:
//   J(pa -> pb) = J(pa -> end) - exp(-t(pa pb)) J(pb -> end),
// both looked up with the same kind of ray (meeting the ground or not), since pb continues
// pa's ray.
#include "scattering_lut.glsl"
#include "scattered_sunlight.glsl"
#include "precomputed_table.glsl"

// J looked up for the ray from p along dir (radius, the cosines with the vertical, nu).
vec3 scattering_table_at(vec3 p, vec3 dir, vec3 sun_dir, bool meets_ground) {
    float r = length(p);
    return scattering_table(r, dot(p, dir) / r, dot(p, sun_dir) / r, dot(dir, sun_dir), meets_ground);
}

// Iv and view_transmittance as in_scattering_slow, for the view segment eye + t dir,
// t in [t_start, t_end], from the tables.
vec3 in_scattering_precomputed(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                               out vec3 view_transmittance) {
    vec3 pa = eye + t_start * dir;
    vec3 pb = eye + t_end * dir;
    float to_ground = ground_distance(pa, dir);
    bool meets_ground = to_ground >= 0.0;
    float to_end = meets_ground ? to_ground : max(ray_sphere(pa, dir, u_atmosphere_radius).y, 0.0);
    bool ends_in_air = t_end - t_start < 0.9999 * to_end;
    // A segment to the top of the atmosphere is one optical-depth lookup; any other, two.
    view_transmittance = transmittance(meets_ground || ends_in_air ? optical_depth_between_lut(pa, pb)
                                                                   : optical_depth_lut(pa, dir));
    if (t_end <= t_start) {
        return vec3(0.0);
    }
    vec3 integral = scattering_table_at(pa, dir, sun_dir, meets_ground);
    if (ends_in_air) {
        integral -= view_transmittance * scattering_table_at(pb, dir, sun_dir, meets_ground);
    }
    return scattered_sunlight(dir, sun_dir) * max(integral, vec3(0.0));
}

#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_precomputed(eye, dir, t0, t1, u_sun_dir, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_lut(p, u_sun_dir)
