// In-scattering and transmittance from the precomputed single-scattering table (Bruneton and
// Neyret 2008; precomputed_table.glsl), which holds for each ray J and the optical depth D to
// where the ray ends (the top of the atmosphere or the ground).
//
// A view segment that ends where its ray ends is one lookup at its start. A segment that ends
// in the air, at pb, is the subtraction trick of the LUT once more:
//   J(pa -> pb) = J(pa -> end) - exp(-t(pa pb)) J(pb -> end),  D(pa pb) = D(pa -> end) - D(pb -> end),
// both looked up with the same kind of ray (meeting the ground or not), since pb continues
// pa's ray.
//
// The program is specialised per frame (framework/programs.py, CAMERA_TABLE): for a camera in
// the air every segment starts at the camera, and one read of the camera's slice of the table
// (drawn every frame) serves; from space every segment starts at the top of the atmosphere,
// and one read of the table's top slice serves. A segment ending in the air, which render.frag
// never draws (WHOLE_SEGMENTS), is left out of its programs: on a CPU driver the straight-line
// code of a branch is paid by every pixel, taken or not (and a loop that no pixel enters
// measured no cheaper: framework/bench/results/profile.md).
#include "scattering_lut.glsl"
#include "scattered_sunlight.glsl"
#include "precomputed_table.glsl"

// J (rgb) and D (a) for the ray from p along dir, from the full table (two reads).
vec4 scattering_table_at(vec3 p, vec3 dir, vec3 sun_dir, bool meets_ground) {
    float r = length(p);
    return scattering_table(r, dot(p, dir) / r, dot(p, sun_dir) / r, dot(dir, sun_dir), meets_ground);
}

// Iv from the ray's J and D between pa and where the ray ends (`whole`), for the segment that
// stops at pb: the part beyond pb is subtracted where the segment ends in the air. Writes the
// segment's transmittance.
vec3 segment_in_scattering(vec4 whole, vec3 pb, vec3 dir, vec3 sun_dir, bool meets_ground,
                           bool ends_in_air, out vec3 view_transmittance) {
    vec3 integral = whole.rgb;
    float depth = whole.a;
    vec4 beyond = vec4(0.0);
#ifndef WHOLE_SEGMENTS
    if (ends_in_air) {
        beyond = scattering_table_at(pb, dir, sun_dir, meets_ground);
    }
#endif
    view_transmittance = transmittance(max(depth - beyond.a, 0.0));
    integral -= view_transmittance * beyond.rgb;
    return scattered_sunlight(dir, sun_dir) * max(integral, vec3(0.0));
}

// How far the ray from p along dir runs before it ends (world units): to the ground where it
// meets it (meets_ground), else to the top of the atmosphere.
float distance_to_end(vec3 p, vec3 dir, out bool meets_ground) {
    float to_ground = ground_distance(p, dir);
    meets_ground = to_ground >= 0.0;
    return meets_ground ? to_ground : max(ray_sphere(p, dir, u_atmosphere_radius).y, 0.0);
}

// Whether the segment [t_start, t_end] of the ray from pa (at t_start), of length to_end to
// where it ends, stops short of that end.
bool ends_in_air(float t_start, float t_end, float to_end) {
    return t_end - t_start < 0.9999 * to_end;
}

// Iv and view_transmittance as in_scattering_slow, for the view segment eye + t dir,
// t in [t_start, t_end], from the full table: any segment in the air.
vec3 in_scattering_precomputed(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                               out vec3 view_transmittance) {
    vec3 pa = eye + t_start * dir;
    bool meets_ground;
    float to_end = distance_to_end(pa, dir, meets_ground);
    vec3 radiance = segment_in_scattering(scattering_table_at(pa, dir, sun_dir, meets_ground),
                                          eye + t_end * dir, dir, sun_dir, meets_ground,
                                          ends_in_air(t_start, t_end, to_end), view_transmittance);
    return t_end > t_start ? radiance : vec3(0.0);
}

// The same for a camera in the air (t_start = 0), from the camera's slice: one read.
vec3 in_scattering_precomputed_camera(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                                      out vec3 view_transmittance) {
    bool meets_ground;
    float to_end = distance_to_end(eye, dir, meets_ground);
    float r = length(eye);
    vec4 whole = camera_table(r, dot(eye, dir) / r, dot(dir, sun_dir), meets_ground);
    vec3 radiance = segment_in_scattering(whole, eye + t_end * dir, dir, sun_dir, meets_ground,
                                          ends_in_air(t_start, t_end, to_end), view_transmittance);
    return t_end > t_start ? radiance : vec3(0.0);
}

// The same for a camera in space: the segment starts where the ray enters the atmosphere
// (r = Ro), from the table's top slice: one read.
vec3 in_scattering_precomputed_top(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                                   out vec3 view_transmittance) {
    vec3 pa = eye + t_start * dir;
    bool meets_ground;
    float to_end = distance_to_end(pa, dir, meets_ground);
    float r = length(pa);
    vec4 whole = top_table(dot(pa, dir) / r, dot(pa, sun_dir) / r, dot(dir, sun_dir), meets_ground);
    vec3 radiance = segment_in_scattering(whole, eye + t_end * dir, dir, sun_dir, meets_ground,
                                          ends_in_air(t_start, t_end, to_end), view_transmittance);
    return t_end > t_start ? radiance : vec3(0.0);
}

#ifdef CAMERA_TABLE
#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_precomputed_camera(eye, dir, t0, t1, u_sun_dir, view_t)
#else
#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_precomputed_top(eye, dir, t0, t1, u_sun_dir, view_t)
#endif
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_lut(p, u_sun_dir)
