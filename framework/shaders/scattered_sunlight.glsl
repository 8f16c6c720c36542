// The factor that turns the in-scattering integral J = integral rho exp(-t(P Pc) - t(P Pa)) ds
// into radiance: Iv = ESun (K_R F(theta, 0) + K_M F(theta, g)) J. Rayleigh and Mie share the
// density, so the factor holds all the dependence on the scattering angle; the tables of the
// precomputed and sky-view methods store J and apply it per pixel.
#include "scattering_slow.glsl"

// ESun (K_R F(theta, 0) + K_M F(theta, g)) for a ray along dir, cos(theta) = dot(sun_dir, -dir).
vec3 scattered_sunlight(vec3 dir, vec3 sun_dir) {
    float cos_theta = dot(sun_dir, -dir);
    return u_sun_intensity * (rayleigh_coefficient() * phase(cos_theta, 0.0)
                              + mie_coefficient() * phase(cos_theta, u_mie_g));
}

// J from a radiance Iv along dir; an atmosphere that scatters nothing has Iv = 0 and J = 0.
vec3 integral_of_radiance(vec3 radiance, vec3 dir, vec3 sun_dir) {
    return radiance / max(scattered_sunlight(dir, sun_dir), vec3(1e-30));
}
