// The outer sum over the sunlit parts of the view segment (shadow_split.glsl) with optical
// depths D(p -> top) from a closed-form or tabulated function, for the table and closed-form
// methods of the framework.
//
// Before including this file, define OPTICAL_DEPTH_TO_TOP(p, dir): D (units of T) from p
// along the unit vector dir to the top of the atmosphere, for rays that stay in the air.
// Depths between two points come from the subtraction trick (solutions/scattering_lut.glsl)
// along the direction whose path to the top stays in the air, the same for the whole ray.
#include "shadow_split.glsl"           // shadow_interval() (bonus assignment A)
#include "scattered_sunlight.glsl"
#include "lit_pieces.glsl"

// The lit pieces of the view segment [t_start, t_end] with n nodes. Without HAS_SHADOW
// (framework/programs.py: no point of the view can be in the planet's shadow) the shadow is
// not looked for, and the pieces are those of an empty shadow, bit for bit.
LitPieces view_lit_pieces(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir, int n) {
    float length_ = t_end - t_start;
#ifdef HAS_SHADOW
    vec2 shadow = shadow_interval(eye + t_start * dir, dir, length_, sun_dir);
#else
    vec2 shadow = vec2(length_);
#endif
    return lit_pieces(t_start, length_, shadow, n);
}

// Iv and view_transmittance as in_scattering_slow, with view_samples outer nodes on the lit
// pieces and the depths from OPTICAL_DEPTH_TO_TOP.
vec3 in_scattering_split_table(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                               int view_samples, out vec3 view_transmittance) {
    vec3 pa = eye + t_start * dir;
    vec3 pb = eye + t_end * dir;
    bool towards_ground = ground_distance(pa, dir) >= 0.0;
    vec3 away = towards_ground ? -dir : dir;
    float depth_at_camera = OPTICAL_DEPTH_TO_TOP(pa, away);
    LitPieces lit = view_lit_pieces(eye, dir, t_start, t_end, sun_dir, view_samples);
    vec3 extinction = extinction_coefficient();
    vec3 sum = vec3(0.0);
    for (int i = 0; i < view_samples; ++i) {
        vec2 node = lit_node(lit, i);                      // distance along the ray, weight
        vec3 p = eye + node.x * dir;
        float depth_here = OPTICAL_DEPTH_TO_TOP(p, away);
        float view_depth = towards_ground ? depth_here - depth_at_camera : depth_at_camera - depth_here;
        float depth = OPTICAL_DEPTH_TO_TOP(p, sun_dir) + max(view_depth, 0.0);
        sum += node.y * density(altitude(p)) * exp(-extinction * depth);
    }
    float depth_at_end = OPTICAL_DEPTH_TO_TOP(pb, away);
    float segment_depth = towards_ground ? depth_at_end - depth_at_camera : depth_at_camera - depth_at_end;
    view_transmittance = transmittance(max(segment_depth, 0.0));
    return scattered_sunlight(dir, sun_dir) * sum / atmosphere_thickness();
}

#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_split_table(eye, dir, t0, t1, u_sun_dir, u_view_samples, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) OPTICAL_DEPTH_TO_TOP(p, u_sun_dir)
