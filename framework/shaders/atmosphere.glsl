// The scene's uniforms and the model's units (README, "The model").
//
// Lengths are world units. The altitude h of a point is a fraction of the atmosphere's
// thickness T = Ro - Ri: h = 0 at sea level, 1 at the top. Optical depths D are integrals of
// the density along a path with ds measured in units of T; the optical depth at wavelength
// lambda is t = 4 pi K(lambda) D, and the fraction of light that survives the path is
// exp(-t), the transmittance.

uniform vec3  u_eye;                 // camera position, world units
uniform vec3  u_forward;             // unit view direction
uniform vec3  u_up;                  // camera up, not necessarily orthogonal to u_forward
uniform float u_fov_y;               // vertical field of view, degrees
uniform vec2  u_resolution;          // image size, pixels

uniform vec3  u_sun_dir;             // unit vector towards the sun (parallel sunlight)
uniform float u_sun_intensity;       // ESun

uniform float u_planet_radius;       // Ri, world units
uniform float u_atmosphere_radius;   // Ro, world units
uniform float u_scale_height;        // H0, fraction of T (O'Neil: 0.25)
uniform vec3  u_wavelength;          // red, green, blue wavelengths, micrometres
uniform float u_rayleigh;            // Kr: K_R(lambda) = Kr / lambda^4
uniform float u_mie;                 // Km: K_M, the same at every wavelength
uniform float u_mie_g;               // Mie asymmetry g, O'Neil's sign convention

// Coefficients c0..c4 of the closed form's scale(cos) = H0 exp(c0 + x (c1 + x (c2 + x (c3 + x c4)))),
// x = 1 - cos: O'Neil's fit (-0.00287, 0.459, 3.83, -6.80, 5.25) unless the method asks for a
// fit to the scene's own atmosphere (framework/scale_fit.py).
uniform float u_scale_fit[5];

uniform int   u_view_samples;        // N, samples along the view ray
uniform int   u_light_samples;       // M, samples along each inner (sun or view) path

const float PI = 3.14159265358979;

// T = Ro - Ri, the unit of optical depth paths, world units.
float atmosphere_thickness() {
    return u_atmosphere_radius - u_planet_radius;
}

// h = (|p| - Ri) / T: 0 at sea level, 1 at the top of the atmosphere.
float altitude(vec3 p) {
    return (length(p) - u_planet_radius) / atmosphere_thickness();
}

// K_R(lambda) = Kr / lambda^4 per colour channel (why the sky is blue).
vec3 rayleigh_coefficient() {
    return u_rayleigh / pow(u_wavelength, vec3(4.0));
}

// K_M; zero, and its phase function never evaluated, in scenes without Mie scattering.
float mie_coefficient() {
#ifdef HAS_MIE
    return u_mie;
#else
    return 0.0;
#endif
}

// 4 pi (K_R + K_M): optical depth per unit of D, per colour channel.
vec3 extinction_coefficient() {
    return 4.0 * PI * (rayleigh_coefficient() + vec3(mie_coefficient()));
}

// exp(-t(lambda)) for a path of optical depth D (units of T).
vec3 transmittance(float optical_depth) {
    return exp(-extinction_coefficient() * optical_depth);
}
