// Assignment 4: the scattering integral by nested sums (Nishita et al. 1993).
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
    // BEGIN SOLUTION
    // TODO: the phase function above. For g near -1 the denominator is tiny near
    //       cos_theta = -1: write it so that it does not cancel there.
    // stub: return 0.0;
    // 1 + g^2 - 2 g cos = (1 + g)^2 - 2 g (1 + cos) = (1 - g)^2 + 2 g (1 - cos):
    // the form whose terms share a sign does not cancel.
    float denominator = g <= 0.0 ? (1.0 + g) * (1.0 + g) - 2.0 * g * (1.0 + cos_theta)
                                 : (1.0 - g) * (1.0 - g) + 2.0 * g * (1.0 - cos_theta);
    return 1.5 * (1.0 - g * g) / (2.0 + g * g) * (1.0 + cos_theta * cos_theta)
         / pow(denominator, 1.5);
    // END SOLUTION
}

// rho(h) = exp(-h / H0): air density relative to sea level at altitude h (fraction of T).
float density(float h) {
    // BEGIN SOLUTION
    // TODO: the exponential density profile (u_scale_height is H0).
    // stub: return 0.0;
    return exp(-h / u_scale_height);
    // END SOLUTION
}

// D(a b) = integral_a^b rho ds, ds in units of T, by the midpoint rule with `samples` samples.
float optical_depth_slow(vec3 a, vec3 b, int samples) {
    // BEGIN SOLUTION
    // TODO: sum rho at the midpoints of `samples` equal steps from a to b, times the step
    //       length in units of T (atmosphere_thickness()).
    // stub: return 0.0;
    vec3 step = (b - a) / float(samples);
    float sum = 0.0;
    for (int i = 0; i < samples; ++i) {
        sum += density(altitude(a + (float(i) + 0.5) * step));
    }
    return sum * length(step) / atmosphere_thickness();
    // END SOLUTION
}

// D(P Pc): optical depth from p towards the sun to the top of the atmosphere.
float optical_depth_to_sun_slow(vec3 p, vec3 sun_dir, int samples) {
    // BEGIN SOLUTION
    // TODO: find where the sun ray leaves the atmosphere (ray_sphere with u_atmosphere_radius)
    //       and integrate up to there.
    // stub: return 0.0;
    float to_top = max(ray_sphere(p, sun_dir, u_atmosphere_radius).y, 0.0);
    return optical_depth_slow(p, p + to_top * sun_dir, samples);
    // END SOLUTION
}

// Iv for the view segment eye + t dir, t in [t_start, t_end] (world units), by the midpoint
// rule: view_samples outer samples P, each with light_samples inner samples towards the sun
// and back to Pa = eye + t_start dir. Also returns view_transmittance = exp(-t(Pa Pb)).
// The outer step ds is in units of T, like every step of an optical depth: the world step
// (t_end - t_start) / view_samples divided by atmosphere_thickness().
vec3 in_scattering_slow(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                        int view_samples, int light_samples, out vec3 view_transmittance) {
    // BEGIN SOLUTION
    // TODO: the nested sums. Skip samples the planet shadows (sun_blocked). Then multiply by
    //       ESun and by K_R F(theta, 0) + K_M F(theta, g) (rayleigh_coefficient(),
    //       mie_coefficient()), with cos(theta) = dot(sun_dir, -dir).
    // stub: view_transmittance = vec3(1.0);
    // stub: return vec3(0.0);
    vec3 pa = eye + t_start * dir;
    float step = (t_end - t_start) / float(view_samples);
    vec3 extinction = extinction_coefficient();
    vec3 sum = vec3(0.0);
    for (int i = 0; i < view_samples; ++i) {
        vec3 p = eye + (t_start + (float(i) + 0.5) * step) * dir;
        if (sun_blocked(p, sun_dir)) {
            continue;
        }
        float depth = optical_depth_to_sun_slow(p, sun_dir, light_samples)
                    + optical_depth_slow(pa, p, light_samples);
        sum += density(altitude(p)) * exp(-extinction * depth);
    }
    sum *= step / atmosphere_thickness();
    view_transmittance = transmittance(optical_depth_slow(pa, eye + t_end * dir, light_samples));
    float cos_theta = dot(sun_dir, -dir);
    vec3 scattering = rayleigh_coefficient() * phase(cos_theta, 0.0)
                    + mie_coefficient() * phase(cos_theta, u_mie_g);
    return u_sun_intensity * scattering * sum;
    // END SOLUTION
}
