// The slow integral with the view segment split at the planet's shadow (shadow_split.glsl).
//
// The same nested sums as solutions/scattering_slow.glsl, but the outer sum runs over the
// sunlit parts of the view segment only, each with its own rule, so that no panel straddles
// the shadow's edge; the outer and inner sums use the same rule (quadrature_node).
#include "shadow_split.glsl"

// D(a b) = integral_a^b rho ds (ds in units of T) with the n-point rule of quadrature_node.
float optical_depth_split_rule(vec3 a, vec3 b, int n) {
    vec3 offset = b - a;
    float sum = 0.0;
    for (int i = 0; i < n; ++i) {
        sum += density(altitude(a + quadrature_node(i, n) * offset));
    }
    return sum * length(offset) / (float(n) * atmosphere_thickness());
}

// D(P Pc) from p towards the sun to the top of the atmosphere, with the same rule.
float optical_depth_to_sun_split(vec3 p, vec3 sun_dir, int n) {
    float to_top = max(ray_sphere(p, sun_dir, u_atmosphere_radius).y, 0.0);
    return optical_depth_split_rule(p, p + to_top * sun_dir, n);
}

// Iv and view_transmittance as in_scattering_slow, the outer sum over the lit pieces.
vec3 in_scattering_slow_split(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                              int view_samples, int light_samples, out vec3 view_transmittance) {
    vec3 pa = eye + t_start * dir;
    LitPieces lit = lit_pieces(eye, dir, t_start, t_end, sun_dir, view_samples);
    vec3 extinction = extinction_coefficient();
    vec3 sum = vec3(0.0);
    for (int i = 0; i < view_samples; ++i) {
        vec2 node = lit_node(lit, i);                      // distance along the ray, weight
        vec3 p = eye + node.x * dir;
        float depth = optical_depth_to_sun_split(p, sun_dir, light_samples)
                    + optical_depth_split_rule(pa, p, light_samples);
        sum += node.y * density(altitude(p)) * exp(-extinction * depth);
    }
    view_transmittance = transmittance(optical_depth_split_rule(pa, eye + t_end * dir, light_samples));
    return scattered_sunlight(dir, sun_dir, sum / atmosphere_thickness());
}

#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_slow_split(eye, dir, t0, t1, u_sun_dir, u_view_samples, u_light_samples, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_to_sun_split(p, u_sun_dir, u_light_samples)
