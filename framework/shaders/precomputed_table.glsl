// The precomputed single-scattering table (after Bruneton and Neyret 2008, in the
// parameterisation of Bruneton's 2017 reimplementation), built by precomputed_build.frag.
//
// The table holds, per colour channel, the in-scattering integral without its phase factor,
//   J(r, mu, mu_s, nu) = integral_0^d rho(P) exp(-t(P Pc) - t(P x)) ds   (ds in units of T),
// for the ray from the point x at radius r (world units) whose direction makes the cosine mu
// with the local vertical, the sun at the cosine mu_s with that vertical and at the cosine nu
// with the ray; d is the distance to the top of the atmosphere, or to the ground for a ray
// that meets it. Samples in the planet's shadow contribute nothing (sun_blocked). Its fourth
// channel holds the optical depth D(r, mu) of the same ray from x to its end (units of T, the
// same in every mu_s and nu texel), so that the read that gives a view segment its J gives its
// transmittance too.
// Rayleigh and Mie share the density rho, so one J serves both:
//   Iv = ESun (K_R F(theta, 0) + K_M F(theta, g)) J,
// and the phase, sharp for g = -0.99, is applied per pixel instead of being tabulated.
//
// Layout: a 3D texture of (nu_size * mu_s_size, mu_size, r_size) texels; the 4th coordinate nu
// is folded into x as nu_size slices of mu_s_size texels, interpolated linearly between
// slices by hand. Each coordinate maps its range onto the texel centres of its axis, so the
// table's first and last texels sit exactly on the range's ends:
//   r:    x_r = sqrt(r^2 - Ri^2) / H, H = sqrt(Ro^2 - Ri^2) (the distance to the horizon),
//   mu:   the lower half of the mu axis holds rays that meet the ground, the upper half those
//         that do not, each by the distance d to where the ray ends, so that the two kinds of
//         ray are never interpolated with each other across the horizon,
//   mu_s: a function of the distance to the top from the ground along the sun direction that
//         spends texels near the horizon; mu_s below u_mu_s_min holds zero (no sunlight
//         reaches any point of such a ray, see framework/precomputed.py),
//   nu:   (nu + 1) / 2.
#include "texel_centres.glsl"

uniform int   u_table_r_size;        // texels along r
uniform int   u_table_mu_size;       // texels along mu (even: two halves)
uniform int   u_table_mu_s_size;     // texels along mu_s
uniform int   u_table_nu_size;       // slices along nu
uniform float u_mu_s_min;            // smallest sun cosine the table holds

// H = sqrt(Ro^2 - Ri^2): from the ground to the top along the horizon, world units.
float horizon_length() {
    return sqrt((u_atmosphere_radius - u_planet_radius) * (u_atmosphere_radius + u_planet_radius));
}

// rho = sqrt(r^2 - Ri^2): from radius r to the horizon (world units). Differences of squares
// are formed as products of the sum and the difference throughout: with the real Earth's
// radii in float32, r^2 - Ri^2 would keep about two significant digits near the ground.
float distance_to_horizon(float r) {
    return sqrt(max((r - u_planet_radius) * (r + u_planet_radius), 0.0));
}

// Distance from radius r along cosine mu to the top of the atmosphere (world units); for
// mu pointing into the planet, through it.
float distance_to_top(float r, float mu) {
    float discriminant = (r * mu) * (r * mu) - (r - u_atmosphere_radius) * (r + u_atmosphere_radius);
    return max(-r * mu + sqrt(max(discriminant, 0.0)), 0.0);
}

// The (u_r, u_mu) texture coordinates of (r, mu), for a ray that meets the ground or not.
vec2 table_r_mu_coordinates(float r, float mu, bool meets_ground) {
    float H = horizon_length();
    float rho = distance_to_horizon(r);
    float u_r = unit_to_texel(clamp(rho / H, 0.0, 1.0), float(u_table_r_size));
    float discriminant = (r * mu) * (r * mu) - rho * rho;
    float half_size = 0.5 * float(u_table_mu_size);
    float u_mu;
    if (meets_ground) {
        // d from r - Ri (straight down) to rho (the tangent to the ground);
        // disc = r^2 (mu^2 - 1) + Ri^2 = (r mu)^2 - rho^2.
        float d = -r * mu - sqrt(max(discriminant, 0.0));
        float d_min = r - u_planet_radius;
        float d_max = rho;
        float x = d_max > d_min ? (d - d_min) / (d_max - d_min) : 0.0;
        u_mu = 0.5 - 0.5 * unit_to_texel(clamp(x, 0.0, 1.0), half_size);
    } else {
        // d from Ro - r (straight up) to rho + H (the tangent to the ground, continued).
        float d = -r * mu + sqrt(max(discriminant + H * H, 0.0));
        float d_min = u_atmosphere_radius - r;
        float d_max = rho + H;
        float x = d_max > d_min ? (d - d_min) / (d_max - d_min) : 0.0;
        u_mu = 0.5 + 0.5 * unit_to_texel(clamp(x, 0.0, 1.0), half_size);
    }
    return vec2(u_r, u_mu);
}

// A = the mu_s coordinate's scale: the distance to the top from the ground at mu_s_min,
// relative to the range [Ro - Ri, H] of that distance over the sunlit sky.
float mu_s_scale() {
    float d_min = u_atmosphere_radius - u_planet_radius;
    float d_max = horizon_length();
    return (distance_to_top(u_planet_radius, u_mu_s_min) - d_min) / (d_max - d_min);
}

// The u_mu_s texture coordinate of mu_s (1 at the zenith, 0 at mu_s_min and below).
float table_mu_s_coordinate(float mu_s) {
    float d_min = u_atmosphere_radius - u_planet_radius;
    float d_max = horizon_length();
    float a = (distance_to_top(u_planet_radius, mu_s) - d_min) / (d_max - d_min);
    float A = mu_s_scale();
    return unit_to_texel(max(1.0 - a / A, 0.0) / (1.0 + a), float(u_table_mu_s_size));
}

uniform sampler3D u_scattering_table;

// The u_nu coordinate of nu: (nu + 1) / 2 onto the texel centres of the nu_size slices.
float table_nu_coordinate(float nu) {
    return unit_to_texel(clamp(0.5 * (nu + 1.0), 0.0, 1.0), float(u_table_nu_size));
}

// J (rgb) and D (a) at (r, mu, mu_s, nu) by trilinear interpolation in (mu_s, mu, r) and
// linear between nu slices: two reads.
vec4 scattering_table(float r, float mu, float mu_s, float nu, bool meets_ground) {
    vec2 r_mu = table_r_mu_coordinates(r, mu, meets_ground);
    float u_mu_s = table_mu_s_coordinate(mu_s);
    float slice = clamp(0.5 * (nu + 1.0), 0.0, 1.0) * float(u_table_nu_size - 1);
    float lower = min(floor(slice), float(u_table_nu_size - 2));
    float weight = slice - lower;
    float nu_size = float(u_table_nu_size);
    vec4 a = texture(u_scattering_table, vec3((lower + u_mu_s) / nu_size, r_mu.y, r_mu.x));
    vec4 b = texture(u_scattering_table, vec3((lower + 1.0 + u_mu_s) / nu_size, r_mu.y, r_mu.x));
    return mix(a, b, weight);
}

// The u_mu coordinate of table_r_mu_coordinates alone, with one square root: the distance d
// to where the ray ends is -r mu - sqrt(disc) for a ray that meets the ground and
// -r mu + sqrt(disc + H^2) for the others, disc = r^2 (mu^2 - 1) + Ri^2.
float table_mu_coordinate(float r, float mu, bool meets_ground) {
    float H = horizon_length();
    float rho = distance_to_horizon(r);
    float discriminant = (r * mu) * (r * mu) - rho * rho;
    float root = sqrt(max(discriminant + (meets_ground ? 0.0 : H * H), 0.0));
    float d = -r * mu + (meets_ground ? -root : root);
    float d_min = meets_ground ? r - u_planet_radius : u_atmosphere_radius - r;
    float d_max = meets_ground ? rho : rho + H;
    float x = d_max > d_min ? (d - d_min) / (d_max - d_min) : 0.0;
    float side = meets_ground ? -0.5 : 0.5;
    return 0.5 + side * unit_to_texel(clamp(x, 0.0, 1.0), 0.5 * float(u_table_mu_size));
}

// The table's slice at the top of the atmosphere, r = Ro (framework/precomputed.py cuts it out
// once per atmosphere): a 3D texture of (mu_s, nu, mu), so that one trilinear read serves a ray
// that enters the air from space.
uniform sampler3D u_top_table;

// J (rgb) and D (a) at (Ro, mu, mu_s, nu): one read.
vec4 top_table(float mu, float mu_s, float nu, bool meets_ground) {
    return texture(u_top_table, vec3(table_mu_s_coordinate(mu_s), table_nu_coordinate(nu),
                                     table_mu_coordinate(u_atmosphere_radius, mu, meets_ground)));
}

// The table's slice at the camera, r = |eye| and mu_s of the sun there, drawn every frame by
// precomputed_camera.frag: a 2D texture of (nu, mu), so that one bilinear read serves a ray
// from the camera; it interpolates as the full table does (the interpolation is separable).
uniform sampler2D u_camera_table;

// J (rgb) and D (a) from the camera at radius r along cosine mu, at cosine nu with the sun.
vec4 camera_table(float r, float mu, float nu, bool meets_ground) {
    return texture(u_camera_table, vec2(table_nu_coordinate(nu), table_mu_coordinate(r, mu, meets_ground)));
}
