// Bonus assignment B: a closed form of the optical depth for every ray in the air.
// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write
// consts and functions instead (see 'What a submission may contain' in assignments/README.md).
//
// O'Neil's rho(h) scale(mu) (assignment 6) was fitted for rays up to 90 degrees from the
// vertical, for one atmosphere, and has no planet shadow. Here the depth comes from the
// Chapman function instead, which needs no fit. In an exponential atmosphere without a top,
// the depth from radius r along a ray at angle theta from the vertical (mu = cos theta >= 0)
// is, with |P(s)| - r = mu s + sin^2(theta) s^2 / (2 r) to second order in s (a Gaussian
// integral; X = r / Hs, Hs = H0 T the scale height in world units, D in units of T):
//   D_inf(r, mu) = H0 rho(h) Ch(X, mu),   Ch = sqrt(pi X / 2) erfcx(y) / sin(theta),
//   y = cot(theta) sqrt(X / 2),
// exact at the zenith (Ch = 1 / mu) and within 0.3% at every angle for the course's
// atmosphere. The real atmosphere's top at Ro is removed by subtracting the depth beyond
// it, along the same line from where it leaves (cosine mu_exit there); a ray that heads
// down and misses the planet is horizontal at its closest approach (radius r_c), and the
// Chapman identity makes its depth a sum of upward ones:
//   D(p -> top) = D_inf(r, mu) - D_inf(Ro, mu_exit)                            mu >= 0,
//   D(p -> top) = 2 D_inf(r_c, 0) - D_inf(r, -mu) - D_inf(Ro, mu_exit)         mu < 0,
//   r_c = r sin(theta),   mu_exit = sqrt(1 - (r_c / Ro)^2).
// The planet's shadow comes from bonus A: the outer sum runs over the sunlit pieces of the
// view segment, where every sample sees the sun through the air.
#include "geometry.glsl"
#include "scattering_slow.glsl"             // phase(), density()
#include "scattered_sunlight.glsl"          // ESun (K_R F(theta, 0) + K_M F(theta, g))
#include "shadow_split.glsl"                // shadow_interval() (bonus A)
#include "lit_pieces.glsl"                  // the n nodes of a rule over the lit pieces
#include "erfcx.glsl"                       // erfcx(y) = exp(y^2) erfc(y)

// D_inf(r, mu) (units of T): the depth from radius r along a ray with cosine mu >= 0 to the
// vertical, in the exponential atmosphere of scale height H0 T without a top.
float chapman_depth(float r, float mu) {
    // TODO: H0 rho(h) Ch(X, mu) with rho at radius r (mind that r need not be a point of the
    //       air: r_c can be below Ri) and Ch from erfcx() as above. Straight up sin(theta) = 0
    //       and y is infinite: there Ch = 1 / mu.
    return 0.0;
}

// D(p -> top) along the unit vector dir (units of T), for any ray from p in the air that does
// not meet the planet: upward, horizontal or downward.
float optical_depth_chapman(vec3 p, vec3 dir) {
    // TODO: the two cases above: mu = dot(p, dir) / |p|, r_c = |p| sin(theta), and the depth
    //       beyond the top subtracted in both; clamp at 0 (the two terms nearly cancel at the top).
    return 0.0;
}

// D(a b) between two points in the air, by the subtraction trick along the direction whose
// path to the top stays in the air, clamped at 0.
float optical_depth_between_chapman(vec3 a, vec3 b) {
    // TODO: as in assignments 5 and 6, with optical_depth_chapman. Guard a == b.
    return 0.0;
}

// Iv and view_transmittance as in_scattering_slow, with view_samples outer nodes on the sunlit
// pieces of the view segment and both depths of each node in closed form.
vec3 in_scattering_chapman(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                           int view_samples, out vec3 view_transmittance) {
    // TODO: the lit pieces of the segment from Pa = eye + t_start dir (shadow_interval, then
    //       lit_pieces() and lit_node() as in bonus A); at each node P sum its weight times
    //       rho(P) exp(-(4 pi K)(D(P -> sun) + D(Pa P))), D(P -> sun) by optical_depth_chapman
    //       (a lit node's sun ray misses the planet) and D(Pa P) by the subtraction trick; turn
    //       the sum into radiance with scattered_sunlight().
    view_transmittance = vec3(1.0);
    return vec3(0.0);
}
