// Bonus assignment B: a closed form of the optical depth for every ray in the air.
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
    // BEGIN SOLUTION
    // TODO: H0 rho(h) Ch(X, mu) with rho at radius r (mind that r need not be a point of the
    //       air: r_c can be below Ri) and Ch from erfcx() as above. Straight up sin(theta) = 0
    //       and y is infinite: there Ch = 1 / mu.
    // stub: return 0.0;
    float scale_height = u_scale_height * atmosphere_thickness();      // Hs, world units
    float half_x = sqrt(0.5 * r / scale_height);                       // sqrt(X / 2)
    float across = sqrt(max(1.0 - mu * mu, 0.0));                      // sin(theta)
    float chapman = across > 0.0 ? sqrt(PI) * half_x * erfcx(half_x * mu / across) / across : 1.0 / mu;
    return u_scale_height * exp(-(r - u_planet_radius) / scale_height) * chapman;
    // END SOLUTION
}

// D(p -> top) along the unit vector dir (units of T), for any ray from p in the air that does
// not meet the planet: upward, horizontal or downward.
float optical_depth_chapman(vec3 p, vec3 dir) {
    // BEGIN SOLUTION
    // TODO: the two cases above: mu = dot(p, dir) / |p|, r_c = |p| sin(theta), and the depth
    //       beyond the top subtracted in both; clamp at 0 (the two terms nearly cancel at the top).
    // stub: return 0.0;
    float r = length(p);
    float mu = dot(p, dir) / r;
    float closest = r * sqrt(max(1.0 - mu * mu, 0.0));              // r_c
    float exit_ratio = min(closest / u_atmosphere_radius, 1.0);     // sin(theta) where it leaves
    float beyond_top = chapman_depth(u_atmosphere_radius, sqrt(1.0 - exit_ratio * exit_ratio));
    float here = chapman_depth(r, abs(mu));
    float depth = mu >= 0.0 ? here : 2.0 * chapman_depth(closest, 0.0) - here;
    return max(depth - beyond_top, 0.0);
    // END SOLUTION
}

// D(a b) between two points in the air, by the subtraction trick along the direction whose
// path to the top stays in the air, clamped at 0.
float optical_depth_between_chapman(vec3 a, vec3 b) {
    // BEGIN SOLUTION
    // TODO: as in assignments 5 and 6, with optical_depth_chapman. Guard a == b.
    // stub: return 0.0;
    vec3 offset = b - a;
    float distance = length(offset);
    if (distance <= 0.0) {
        return 0.0;
    }
    vec3 u = offset / distance;
    float depth = ground_distance(a, u) < 0.0
        ? optical_depth_chapman(a, u) - optical_depth_chapman(b, u)
        : optical_depth_chapman(b, -u) - optical_depth_chapman(a, -u);
    return max(depth, 0.0);
    // END SOLUTION
}

// Iv and view_transmittance as in_scattering_slow, with view_samples outer nodes on the sunlit
// pieces of the view segment and both depths of each node in closed form.
vec3 in_scattering_chapman(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                           int view_samples, out vec3 view_transmittance) {
    // BEGIN SOLUTION
    // TODO: the lit pieces of the segment from Pa = eye + t_start dir (shadow_interval, then
    //       lit_pieces() and lit_node() as in bonus A); at each node P sum its weight times
    //       rho(P) exp(-(4 pi K)(D(P -> sun) + D(Pa P))), D(P -> sun) by optical_depth_chapman
    //       (a lit node's sun ray misses the planet) and D(Pa P) by the subtraction trick; turn
    //       the sum into radiance with scattered_sunlight().
    // stub: view_transmittance = vec3(1.0);
    // stub: return vec3(0.0);
    vec3 pa = eye + t_start * dir;
    float length_ = t_end - t_start;
    LitPieces lit = lit_pieces(t_start, length_, shadow_interval(pa, dir, length_, sun_dir), view_samples);
    // D(Pa P) along the direction whose path to the top stays in the air, the same for
    // every node of the ray, so that Pa's depth is computed once.
    bool towards_ground = ground_distance(pa, dir) >= 0.0;
    vec3 away = towards_ground ? -dir : dir;
    float depth_at_camera = optical_depth_chapman(pa, away);
    vec3 extinction = extinction_coefficient();
    vec3 sum = vec3(0.0);
    for (int i = 0; i < view_samples; ++i) {
        vec2 node = lit_node(lit, i);                      // distance along the ray, weight
        vec3 p = eye + node.x * dir;
        float depth_here = optical_depth_chapman(p, away);
        float view_depth = towards_ground ? depth_here - depth_at_camera : depth_at_camera - depth_here;
        float depth = optical_depth_chapman(p, sun_dir) + max(view_depth, 0.0);
        sum += node.y * density(altitude(p)) * exp(-extinction * depth);
    }
    view_transmittance = transmittance(optical_depth_between_chapman(pa, eye + t_end * dir));
    return scattered_sunlight(dir, sun_dir) * sum / atmosphere_thickness();
    // END SOLUTION
}
