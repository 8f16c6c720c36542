// Assignment 6: O'Neil's closed form of the optical depth (GPU Gems 2, 16.4.1).
// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write
// consts and functions instead (see 'What a submission may contain' in assignments/README.md).
//
// O'Neil fitted the optical depth from sea level to the top along a ray at angle theta from
// the vertical (H0 = 0.25, T / Ri = 0.025, theta in 0..90 degrees) with
//   scale(cos) = H0 exp(-0.00287 + x (0.459 + x (3.83 + x (-6.80 + x 5.25)))),  x = 1 - cos,
// and at altitude h the depth is about rho(h) scale(cos). The coefficients are passed in
// u_scale_fit (atmosphere.glsl): O'Neil's by default, or refitted for another atmosphere.
// Past 90 degrees the fit explodes (scale ~ 310 at x = 1.3): a sample whose sun is below its
// horizon is thus dimmed to almost nothing, the closed form's only, approximate, shadow.
#include "scattering_slow.glsl"

// scale(cos): O'Neil's fit of D(0 -> top) along a ray with cosine `cos_angle` to the vertical.
float scale(float cos_angle) {
    // TODO: the polynomial above with the coefficients u_scale_fit[0..4] and u_scale_height as H0.
    return 0.0;
}

// D(p -> top) along dir, in closed form: rho(altitude(p)) scale(mu), mu = dot(p / |p|, dir).
float optical_depth_closed_form(vec3 p, vec3 dir) {
    // TODO: density at p times scale of the angle to the vertical.
    return 0.0;
}

// D(a b) between two points in the air, by the subtraction trick (see scattering_lut.glsl),
// looking along the direction whose path to the top stays in the air, clamped at 0: the fit
// is not exact, so the difference of two fitted depths can come out negative. The same
// clamp applies to the depth back to Pa inside in_scattering_closed_form.
float optical_depth_between_closed_form(vec3 a, vec3 b) {
    // TODO: the subtraction trick with optical_depth_closed_form. Guard a == b.
    return 0.0;
}

// Iv and view_transmittance as in_scattering_slow, with view_samples outer samples and the
// closed-form optical depths. As in O'Neil's shaders there is no explicit shadow test.
vec3 in_scattering_closed_form(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                               int view_samples, out vec3 view_transmittance) {
    // TODO: the outer sum with closed-form depths towards the sun and back to Pa.
    view_transmittance = vec3(1.0);
    return vec3(0.0);
}
