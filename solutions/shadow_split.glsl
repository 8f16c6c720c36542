// Bonus assignment A: the slow integral split at the planet's shadow.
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
    // BEGIN SOLUTION
    // TODO: intersect the line with the cylinder |P - (P.s) s| < Ri (a quadratic in s, from
    //       the components of origin and dir across the sun axis; mind a line parallel to the
    //       axis, which is inside for every s or for none) and with the half-space P.s < 0
    //       (a linear condition in s), then clamp the interval to [0, length_].
    // stub: return vec2(length_);
    float o_sun = dot(origin, sun_dir);
    float d_sun = dot(dir, sun_dir);
    vec3 o_across = origin - o_sun * sun_dir;            // components across the sun axis
    vec3 d_across = dir - d_sun * sun_dir;
    float speed = length(d_across);                      // how fast the line moves across it
    float radius2 = u_planet_radius * u_planet_radius;
    // Cylinder |o_across + s d_across| < Ri: an interval of s, all or nothing when speed = 0.
    float cyl_in = 1e30;
    float cyl_out = -1e30;
    if (speed > 0.0) {
        vec3 across_unit = d_across / speed;
        float b = dot(o_across, across_unit);
        vec3 closest = o_across - b * across_unit;
        if (dot(closest, closest) < radius2) {
            vec2 roots = ray_sphere(o_across, across_unit, u_planet_radius);
            cyl_in = roots.x / speed;
            cyl_out = roots.y / speed;
        }
    } else if (dot(o_across, o_across) < radius2) {
        cyl_in = -1e30;
        cyl_out = 1e30;
    }
    // Night half-space o_sun + s d_sun < 0.
    float crossing = -o_sun / (d_sun != 0.0 ? d_sun : 1.0);
    float half_in = d_sun < 0.0 ? crossing : -1e30;
    float half_out = d_sun > 0.0 ? crossing : (d_sun == 0.0 && o_sun >= 0.0 ? -1e30 : 1e30);
    float s_in = clamp(max(cyl_in, half_in), 0.0, length_);
    float s_out = clamp(min(cyl_out, half_out), 0.0, length_);
    return s_in < s_out ? vec2(s_in, s_out) : vec2(length_);
    // END SOLUTION
}

// D(a b) = integral_a^b rho ds (ds in units of T) by the n-point rule of quadrature.glsl.
float optical_depth_split_rule(vec3 a, vec3 b, int n) {
    // BEGIN SOLUTION
    // TODO: as optical_depth_slow, with the nodes quadrature_node(i, n) on [0, 1] (their
    //       weights are all 1 / n).
    // stub: return 0.0;
    vec3 offset = b - a;
    float sum = 0.0;
    for (int i = 0; i < n; ++i) {
        sum += density(altitude(a + quadrature_node(i, n) * offset));
    }
    return sum * length(offset) / (float(n) * atmosphere_thickness());
    // END SOLUTION
}

// D(P Pc) from p towards the sun to the top of the atmosphere, with the same rule.
float optical_depth_to_sun_split(vec3 p, vec3 sun_dir, int n) {
    // BEGIN SOLUTION
    // TODO: as optical_depth_to_sun_slow, with optical_depth_split_rule.
    // stub: return 0.0;
    float to_top = max(ray_sphere(p, sun_dir, u_atmosphere_radius).y, 0.0);
    return optical_depth_split_rule(p, p + to_top * sun_dir, n);
    // END SOLUTION
}

// Iv and view_transmittance as in_scattering_slow, the outer sum over the sunlit pieces of the
// view segment only (view_samples nodes in all), the inner sums by optical_depth_split_rule.
vec3 in_scattering_slow_split(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                              int view_samples, int light_samples, out vec3 view_transmittance) {
    // BEGIN SOLUTION
    // TODO: find the shadow on the segment from Pa = eye + t_start dir, share the nodes between
    //       the lit pieces with lit_pieces() and lit_node() (lit_pieces.glsl: each node's
    //       distance along the ray and its weight), sum rho(P) exp(-(4 pi K)(D(P Pc) + D(Pa P)))
    //       times the weight, and turn the sum into radiance with scattered_sunlight(); no
    //       sample needs a shadow test any more.
    // stub: view_transmittance = vec3(1.0);
    // stub: return vec3(0.0);
    vec3 pa = eye + t_start * dir;
    float length_ = t_end - t_start;
    LitPieces lit = lit_pieces(t_start, length_, shadow_interval(pa, dir, length_, sun_dir), view_samples);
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
    return scattered_sunlight(dir, sun_dir) * sum / atmosphere_thickness();
    // END SOLUTION
}
