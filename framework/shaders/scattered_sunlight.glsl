// The factor that turns the in-scattering integral J = integral rho exp(-t(P Pc) - t(P Pa)) ds
// into radiance: Iv = ESun (K_R F(theta, 0) + K_M F(theta, g)) J. Rayleigh and Mie share the
// density, so the factor holds all the dependence on the scattering angle; the tables of the
// precomputed and sky-view methods store J and apply it per pixel.
//
// One definition for every program that includes this file, fed by constants of the
// atmosphere that the framework computes in float64 with the scene's uniforms
// (framework/uniforms.py, sunlight_factors): the pictures, the tables' builds that divide by
// the factor, and the grader's probes of the bonus files that call it, so that no file can
// tell one program from another by the factor's last bits. On a CPU driver every pixel pays
// for what it computes, and assignment 4's phase() (the textbook F(theta, g), which the
// solutions and the students' files keep) is a pow and a division per call and a branch on g
// whose both sides run. With 1 + g^2 - 2 g cos written without cancellation as
// near + slope (1 + side cos) (near = (1 + g)^2, slope = -2 g, side = 1 for g <= 0;
// (1 - g)^2, 2 g, -1 otherwise):
//   ESun (K_R F(theta, 0) + K_M F(theta, g)) = (1 + cos^2) (R + M (near + slope (1 + side cos))^(-3/2)),
// R = ESun K_R 3/4 (u_sunlight_rayleigh) and M = ESun K_M 3 (1 - g^2) / (2 (2 + g^2)) (u_sunlight_mie).
uniform vec3 u_sunlight_rayleigh;
uniform float u_sunlight_mie;
uniform vec3 u_mie_denominator;     // near, slope, side

// ESun (K_R F(theta, 0) + K_M F(theta, g)) for a ray along dir, cos(theta) = dot(sun_dir, -dir).
vec3 scattered_sunlight(vec3 dir, vec3 sun_dir) {
    float cos_theta = dot(sun_dir, -dir);
    vec3 d = u_mie_denominator;
    float r = inversesqrt(d.x + d.y * (1.0 + d.z * cos_theta));
    return (1.0 + cos_theta * cos_theta) * (u_sunlight_rayleigh + u_sunlight_mie * (r * r * r));
}

// J from a radiance Iv along dir; an atmosphere that scatters nothing has Iv = 0 and J = 0.
vec3 integral_of_radiance(vec3 radiance, vec3 dir, vec3 sun_dir) {
    return radiance / max(scattered_sunlight(dir, sun_dir), vec3(1e-30));
}
