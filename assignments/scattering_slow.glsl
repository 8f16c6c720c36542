// Assignment 4: the scattering integral by nested sums (Nishita et al. 1993).
// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write
// consts and functions instead (see 'What a submission may contain' in assignments/README.md).
//
//   Iv(lambda) = ESun K(lambda) F(theta, g) integral_Pa^Pb rho(P) exp(-t(P Pc) - t(P Pa)) ds
//   t(PaPb, lambda) = 4 pi K(lambda) D(PaPb),   D(PaPb) = integral_Pa^Pb rho ds  (ds in units of T)
// Rayleigh (K_R = Kr / lambda^4, g = 0) and Mie (K_M = Km, g = u_mie_g) scattering share the
// density rho(h) = exp(-h / H0), so one optical depth D serves both (extinction_coefficient()).
// A sample in the planet's shadow (sun_blocked) receives no sunlight.
#include "geometry.glsl"

// F(theta, g) = 3 (1 - g^2) / (2 (2 + g^2)) * (1 + cos^2) / (1 + g^2 - 2 g cos)^(3/2)
// theta is the angle between the direction towards the sun and the direction from the
// sample towards the camera; g = 0 gives Rayleigh's 0.75 (1 + cos^2).
float phase(float cos_theta, float g) {
    // TODO: the phase function above. For g near -1 the denominator is tiny near
    //       cos_theta = -1: write it so that it does not cancel there.
    return 0.0;
}

// rho(h) = exp(-h / H0): air density relative to sea level at altitude h (fraction of T).
float density(float h) {
    // TODO: the exponential density profile (u_scale_height is H0).
    return 0.0;
}

// D(a b) = integral_a^b rho ds, ds in units of T, by the midpoint rule with `samples` samples.
float optical_depth_slow(vec3 a, vec3 b, int samples) {
    // TODO: sum rho at the midpoints of `samples` equal steps from a to b, times the step
    //       length in units of T (atmosphere_thickness()).
    return 0.0;
}

// D(P Pc): optical depth from p towards the sun to the top of the atmosphere.
float optical_depth_to_sun_slow(vec3 p, vec3 sun_dir, int samples) {
    // TODO: find where the sun ray leaves the atmosphere (ray_sphere with u_atmosphere_radius)
    //       and integrate up to there.
    return 0.0;
}

// Iv for the view segment eye + t dir, t in [t_start, t_end] (world units), by the midpoint
// rule: view_samples outer samples P, each with light_samples inner samples towards the sun
// and back to Pa = eye + t_start dir. Also returns view_transmittance = exp(-t(Pa Pb)).
// The outer step ds is in units of T, like every step of an optical depth: the world step
// (t_end - t_start) / view_samples divided by atmosphere_thickness().
vec3 in_scattering_slow(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                        int view_samples, int light_samples, out vec3 view_transmittance) {
    // TODO: the nested sums. Skip samples the planet shadows (sun_blocked). Then multiply by
    //       ESun and by K_R F(theta, 0) + K_M F(theta, g) (rayleigh_coefficient(),
    //       mie_coefficient()), with cos(theta) = dot(sun_dir, -dir).
    view_transmittance = vec3(1.0);
    return vec3(0.0);
}
