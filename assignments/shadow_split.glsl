// Bonus assignment A: the slow integral split at the planet's shadow.
// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write
// consts and functions instead (see 'What a submission may contain' in assignments/README.md).
//
// Assignment 4 tests each sample for the planet's shadow (sun_blocked). Where the view ray
// enters or leaves the shadow the integrand jumps from a value to 0, and the midpoint rule
// across the jump loses an order of convergence: twilight is 0.55% off at N = 16 and still
// 0.35% at N = 64, and the image shows bands along the shadow's edge. Here the shadow's edges
// are found in closed form and the quadrature runs over the sunlit parts only.
//
// A point P gets no sunlight iff its sun ray meets the planet: P.s < 0 (night side) and
// |P - (P.s) s| < Ri (inside the cylinder of radius Ri about the sun axis), s the unit vector
// towards the sun. Both sets are convex, so a line meets their intersection in one interval:
// the cylinder from a quadratic in the distance along the line, the half-space from a linear
// condition.
#include "geometry.glsl"
#include "scattering_slow.glsl"             // phase(), density()
#include "scattered_sunlight.glsl"          // ESun (K_R F(theta, 0) + K_M F(theta, g))
#include "lit_pieces.glsl"                  // the n nodes of a rule over the lit pieces

// The shadowed part [s_in, s_out] of the segment origin + s dir, 0 <= s <= length_ (dir a unit
// vector), with 0 <= s_in <= s_out <= length_; an empty shadow is (length_, length_).
vec2 shadow_interval(vec3 origin, vec3 dir, float length_, vec3 sun_dir) {
    // TODO: intersect the line with the cylinder |P - (P.s) s| < Ri (a quadratic in s, from
    //       the components of origin and dir across the sun axis; mind a line parallel to the
    //       axis, which is inside for every s or for none) and with the half-space P.s < 0
    //       (a linear condition in s), then clamp the interval to [0, length_].
    return vec2(length_);
}

// D(a b) = integral_a^b rho ds (ds in units of T) by the n-point rule of quadrature.glsl.
float optical_depth_split_rule(vec3 a, vec3 b, int n) {
    // TODO: as optical_depth_slow, with the nodes quadrature_node(i, n) on [0, 1] (their
    //       weights are all 1 / n).
    return 0.0;
}

// D(P Pc) from p towards the sun to the top of the atmosphere, with the same rule.
float optical_depth_to_sun_split(vec3 p, vec3 sun_dir, int n) {
    // TODO: as optical_depth_to_sun_slow, with optical_depth_split_rule.
    return 0.0;
}

// Iv and view_transmittance as in_scattering_slow, the outer sum over the sunlit pieces of the
// view segment only (view_samples nodes in all), the inner sums by optical_depth_split_rule.
vec3 in_scattering_slow_split(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                              int view_samples, int light_samples, out vec3 view_transmittance) {
    // TODO: find the shadow on the segment from Pa = eye + t_start dir, share the nodes between
    //       the lit pieces with lit_pieces() and lit_node() (lit_pieces.glsl: each node's
    //       distance along the ray and its weight), sum rho(P) exp(-(4 pi K)(D(P Pc) + D(Pa P)))
    //       times the weight, and turn the sum into radiance with scattered_sunlight(); no
    //       sample needs a shadow test any more.
    view_transmittance = vec3(1.0);
    return vec3(0.0);
}
