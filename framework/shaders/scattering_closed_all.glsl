// A closed form of the optical depth for every ray in the air, with the planet's shadow.
//
// O'Neil's D(p -> top) = rho(h) scale(mu) holds for rays at most 90 degrees from the
// vertical (scale() was fitted there and explodes past it). A ray that heads down and misses
// the planet has its closest approach q (altitude h_q) at the horizontal; by the Chapman
// identity its depth is a difference of depths along upward rays:
//   D(p -> top, mu < 0) = D(p -> q) + D(q -> top, 0) = 2 D(q -> top, 0) - D(p -> top, -mu)
//                       = 2 rho(h_q) scale(0) - rho(h) scale(-mu).
// scale() takes the coefficients fitted to the scene's own H0 and T / Ri (framework/scale_fit.py,
// the uniforms give them for this method), and the planet's shadow is the closed-form split
// of shadow_split.glsl.
#include "scattering_closed_form.glsl"

// D(p -> top) along the unit vector dir (units of T), for any ray that stays in the air.
float optical_depth_closed_all(vec3 p, vec3 dir) {
    float along = dot(p, dir);
    float mu = along / length(p);
    float here = density(altitude(p));
    if (mu >= 0.0) {
        return here * scale(mu);
    }
    vec3 closest = p - along * dir;
    float h_closest = max(altitude(closest), 0.0);
    return max(2.0 * density(h_closest) * scale(0.0) - here * scale(-mu), 0.0);
}

#define OPTICAL_DEPTH_TO_TOP(p, dir) optical_depth_closed_all(p, dir)
#include "split_table_sum.glsl"
