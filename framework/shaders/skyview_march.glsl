// The ray march that fills the framework's sky-view tables (skyview_build.frag): assignment 5's
// sum (in_scattering_lut: N midpoint samples, the sun's optical depths from the D(h, mu) table,
// the planet's shadow), written for a table texel, whose ray is fixed and whose pass every
// frame pays for each operation of each of its N samples.
//
// Along the segment p(t) = a + t d, t in [0, L], everything a sample needs is a polynomial in
// t from constants of the ray: |p|^2 = |a|^2 + t (2 a.d + t) and p.s = a.s + t d.s (s the
// sun's direction). So a sample takes one square root, one table read (the sun's depth), the
// density's exponential and one per channel; the view's depth is summed on the way (below).
// J is the sum without the factor ESun (K_R F_R + K_M F_M) that the lookup multiplies by
// (scattered_sunlight.glsl): the table holds J, so nothing is multiplied in here to be divided
// out again.
#include "atmosphere.glsl"
#include "optical_depth_table.glsl"

// D(h, mu) read at altitude h and cosine mu, as optical_depth_table() reads it, with the
// texel-centre scale and offset given.
float skyview_march_depth(float h, float mu, vec2 scale, vec2 offset) {
    return texture(u_optical_depth_table, clamp(vec2(h, 0.5 * mu + 0.5), 0.0, 1.0) * scale + offset).r;
}

// J (rgb) and the optical depth D (a) of the segment a + t d, t in [0, len], d a unit
// direction, a in the air; towards_ground: the ray goes on into the planet, so that D is read
// looking back along -d (the subtraction trick of optical_depth_between_lut, whose table path
// stays in the air); from_top: a is where the ray enters the air from space, so that the
// table's path from the segment's far end (a looking out, or the top looking out where the
// ray leaves) holds no air, and D is one read.
//
// The view's depth from a to each sample is the march's own sum of rho ds, not a table read:
// the midpoint rule over the steps before the sample, and the half step up to it as
// rho_i (ds / 2) (1 + (h_i - h_{i-1}) / (4 H0)), the first terms of the exact integral of an
// exponential density whose logarithm falls by (h_i - h_{i-1}) / H0 a step (h_{-1} the
// altitude half a step before a), never below 0: where the density grows more than e^4 times
// in a step (the altitude falls by more than 4 H0 a step, which no march of N samples resolves;
// assignment 5's is as far off there, tests/test_skyview_space.py) the half step adds nothing
// rather than a negative depth. The table's subtraction loses the small depth near a where
// both its reads are large (a ray grazing the limb from space), and costs a read a sample.
// Measured at 256x256 against the float64 reference, N = 16, over the displayed pixels, on
// tables of 128x108 and from space 96x144 (by the reads / by this sum): from_space 0.142% /
// 0.121%, far_away 0.295% / 0.277%, noon_horizon 0.192% / 0.165%, sunset 0.071% / 0.067%,
// twilight 0.777% / 0.754%; without the half step's slope term sunset was 0.106%.
vec4 skyview_march(vec3 a, vec3 d, float len, vec3 sun_dir, int samples, bool towards_ground,
                   bool from_top) {
    vec2 size = vec2(textureSize(u_optical_depth_table, 0));
    vec2 scale = (size - 1.0) / size;
    vec2 offset = 0.5 / size;
    float thickness = atmosphere_thickness();
    // Their reciprocals, so that a sample multiplies: llvmpipe divides at several times the cost.
    float per_thickness = 1.0 / thickness;
    float per_scale_height = 1.0 / u_scale_height;
    float step = len / float(samples);
    float ds = step * per_thickness;                  // the step in units of T
    float a_a = dot(a, a);
    float a_d2 = 2.0 * dot(a, d);
    float a_s = dot(a, sun_dir);
    float d_s = dot(d, sun_dir);
    vec3 extinction = extinction_coefficient();
    float radius_squared = u_planet_radius * u_planet_radius;
    float t_before = -0.5 * step;
    float h_before = (sqrt(a_a + t_before * (a_d2 + t_before)) - u_planet_radius) * per_thickness;
    float depth_before = 0.0;                         // rho ds summed over the samples before
    vec3 sum = vec3(0.0);
    for (int i = 0; i < samples; ++i) {
        float t = (float(i) + 0.5) * step;
        float r2 = a_a + t * (a_d2 + t);
        float inverse_r = inversesqrt(r2);
        float h = (r2 * inverse_r - u_planet_radius) * per_thickness;
        float rho = exp(-h * per_scale_height);
        float view_depth = depth_before + 0.5 * rho * ds * max(1.0 + (h - h_before) * (0.25 * per_scale_height), 0.0);
        depth_before += rho * ds;
        h_before = h;
        float along_sun = a_s + t * d_s;
        // In the planet's cylindrical shadow (sun_blocked): behind the planet and nearer the
        // sun's axis than Ri.
        bool shadowed = along_sun < 0.0 && r2 - along_sun * along_sun < radius_squared;
        float sun_depth = skyview_march_depth(h, along_sun * inverse_r, scale, offset);
        sum += shadowed ? vec3(0.0) : rho * exp(-extinction * (sun_depth + view_depth));
    }
    // D of the whole segment from the table, read along back * d from the end whose table path
    // runs through the segment (b for a ray into the ground, else a), less the path from the
    // other end, which holds no air from the top.
    float back = towards_ground ? -1.0 : 1.0;
    vec3 b = a + len * d;
    vec3 near = towards_ground ? b : a;
    vec3 far = towards_ground ? a : b;
    float r_near = length(near);
    float depth = skyview_march_depth((r_near - u_planet_radius) * per_thickness, back * dot(near, d) / r_near, scale, offset);
    if (!from_top) {
        float r_far = length(far);
        depth -= skyview_march_depth((r_far - u_planet_radius) * per_thickness, back * dot(far, d) / r_far, scale, offset);
    }
    return vec4(sum * ds, max(depth, 0.0));
}
