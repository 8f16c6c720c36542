// A closed form of the optical depth for every ray in the air from the Chapman function,
// with the planet's shadow (shadow_split.glsl).
//
// In an exponential atmosphere without a top, the optical depth (units of T) from radius r
// along a ray with cosine mu >= 0 to the vertical is D_inf(r, mu) = H0 rho(h) Ch(X, mu),
// X = r / Hs, Hs = H0 T the scale height in world units. Expanding |P(s)| to second order in s,
// |P(s)| - r = mu s + (1 - mu^2) s^2 / (2 r), gives a Gaussian integral:
//   Ch(X, mu) = sqrt(pi X / 2) / sin(theta) * erfcx(y),   y = cot(theta) sqrt(X / 2),
// erfcx(y) = exp(y^2) erfc(y), theta the angle from the vertical; this is exact at the zenith
// (Ch = 1 / mu) and, against the float64 reference, within 0.3% at every angle for the
// course's atmosphere (0.05% for the real Earth's, 1.1% for H0 = 0.5, T / Ri = 0.05).
// erfcx(y) ~ t exp(P(t)), t = 1 / (1 + y / 2), with the coefficients of Numerical Recipes'
// erfcc (fractional error below 1.2e-7).
// The atmosphere's top at Ro is removed by subtracting the depth beyond where the ray leaves
// it, and a ray that heads down and misses the planet is split at its closest approach
// (radius r_c, where it is horizontal), as in the Chapman identity:
//   D(p -> top) = D_inf(r, mu) - D_inf(Ro, mu_exit)                               mu >= 0,
//   D(p -> top) = 2 D_inf(r_c, 0) - D_inf(r, -mu) - D_inf(Ro, mu_exit)           mu < 0,
// with r_c = r sin(theta) and mu_exit = sqrt(1 - (r_c / Ro)^2).
#include "atmosphere.glsl"
#include "geometry.glsl"

// D_inf(r, mu) for mu >= 0 (units of T), `across` = sin(theta) = r_c / r. Written with
// t = sin / (sin + mu sqrt(X / 2) / 2) so that nothing divides by sin(theta) at the zenith.
float chapman_depth(float r, float mu, float across) {
    float scale_height = u_scale_height * atmosphere_thickness();     // Hs, world units
    float half_x = sqrt(0.5 * r / scale_height);                      // sqrt(X / 2)
    float denominator = across + 0.5 * mu * half_x;
    float t = across / denominator;
    float p = -1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418
            + t * (-0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587
            + t * (-0.82215223 + t * 0.17087277))))))));
    float chapman = sqrt(PI) * half_x * exp(p) / denominator;
    return u_scale_height * exp(-(r - u_planet_radius) / scale_height) * chapman;
}

// D(p -> top) along the unit vector dir (units of T), for any ray that stays in the air.
float optical_depth_chapman(vec3 p, vec3 dir) {
    float r = length(p);
    float along = dot(p, dir);
    float closest = length(p - along * dir);                      // r_c = r sin(theta)
    float mu = along / r;
    float across = closest / r;
    float exit_ratio = min(closest / u_atmosphere_radius, 1.0);
    float mu_exit = sqrt(max(1.0 - exit_ratio * exit_ratio, 0.0));
    float beyond_top = chapman_depth(u_atmosphere_radius, mu_exit, exit_ratio);
    float here = chapman_depth(r, abs(mu), across);
    float depth = mu >= 0.0 ? here : 2.0 * chapman_depth(closest, 0.0, 1.0) - here;
    return max(depth - beyond_top, 0.0);
}

#define OPTICAL_DEPTH_TO_TOP(p, dir) optical_depth_chapman(p, dir)
#include "split_table_sum.glsl"
