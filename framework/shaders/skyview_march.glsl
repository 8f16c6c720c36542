// The ray march that fills the framework's sky-view tables (skyview_build.frag): assignment 5's
// sum (in_scattering_lut, N midpoint samples, optical depths from the D(h, mu) table, the
// planet's shadow), written for a table texel, whose ray is fixed and whose pass every frame
// pays for each operation of each of its N samples.
//
// Along the segment p(t) = a + t d, t in [0, L], everything a sample needs is a polynomial in
// t from constants of the ray: |p|^2 = |a|^2 + t (2 a.d + t), p.s = a.s + t d.s (s the sun's
// direction), and the same for the direction along which the view's depths are read. So a
// sample takes one square root, the two table reads at the same altitude, and one exponential
// per channel: rho(h) exp(-k D) = exp(-h / H0 - k D). J is the sum without the factor
// ESun (K_R F_R + K_M F_M) that the lookup multiplies by (scattered_sunlight.glsl): the table
// holds J, so nothing is multiplied in here to be divided out again.
#include "atmosphere.glsl"
#include "optical_depth_table.glsl"

// D(h, mu) read at altitude h and cosine mu, as optical_depth_table() reads it, with the
// texel-centre scale and offset given.
float skyview_march_depth(float h, float mu, vec2 scale, vec2 offset) {
    return texture(u_optical_depth_table, clamp(vec2(h, 0.5 * mu + 0.5), 0.0, 1.0) * scale + offset).r;
}

// J (rgb) and the optical depth D (a) of the segment a + t d, t in [0, len], d a unit
// direction, a in the air; towards_ground: the ray goes on into the planet, so that the view's
// depths are read looking back along -d (the subtraction trick, whose table path stays in
// the air). view_depth_by_sum: the depth from a to each sample is the march's own sum of
// rho ds up to it (the midpoint rule on the samples' densities) instead of a table read: for
// a ray grazing the limb from space both reads of the subtraction are large and their
// difference loses the small depth near the entry (measured at 256x256 against the float64
// reference: from_space's p99 1.27% by the reads, 0.73% by the sum, the mean 0.137% and
// 0.142%); it also saves a read a sample. For a camera in the air the reads stay (sunset
// 0.071% by the reads, 0.106% by the sum).
vec4 skyview_march(vec3 a, vec3 d, float len, vec3 sun_dir, int samples, bool towards_ground,
                   bool view_depth_by_sum) {
    vec2 size = vec2(textureSize(u_optical_depth_table, 0));
    vec2 scale = (size - 1.0) / size;
    vec2 offset = 0.5 / size;
    float step = len / float(samples);
    float a_a = dot(a, a);
    float a_d2 = 2.0 * dot(a, d);
    float a_s = dot(a, sun_dir);
    float d_s = dot(d, sun_dir);
    float back = towards_ground ? -1.0 : 1.0;       // the view's depths are read along back * d
    float a_v = back * dot(a, d);
    float r_a = sqrt(a_a);
    float thickness = atmosphere_thickness();
    float depth_at_a = skyview_march_depth((r_a - u_planet_radius) / thickness, a_v / r_a, scale, offset);
    vec3 extinction = extinction_coefficient();
    float radius_squared = u_planet_radius * u_planet_radius;
    vec3 sum = vec3(0.0);
    float depth_so_far = 0.0;             // rho ds summed over the samples before this one
    float ds = step / thickness;          // the step in units of T
    for (int i = 0; i < samples; ++i) {
        float t = (float(i) + 0.5) * step;
        float r2 = a_a + t * (a_d2 + t);
        float inverse_r = inversesqrt(r2);
        float h = (r2 * inverse_r - u_planet_radius) / thickness;
        float along_sun = a_s + t * d_s;
        // In the planet's cylindrical shadow (sun_blocked): behind the planet and nearer the
        // sun's axis than Ri.
        bool shadowed = along_sun < 0.0 && r2 - along_sun * along_sun < radius_squared;
        float view_depth;
        vec3 lit;
        if (view_depth_by_sum) {
            float rho = exp(-h / u_scale_height);
            view_depth = depth_so_far + 0.5 * rho * ds;
            depth_so_far += rho * ds;
            lit = rho * exp(-extinction * (skyview_march_depth(h, along_sun * inverse_r, scale, offset) + view_depth));
        } else {
            float depth_here = skyview_march_depth(h, (a_v + back * t) * inverse_r, scale, offset);
            view_depth = max(towards_ground ? depth_here - depth_at_a : depth_at_a - depth_here, 0.0);
            float sun_depth = skyview_march_depth(h, along_sun * inverse_r, scale, offset);
            lit = exp(-h / u_scale_height - extinction * (sun_depth + view_depth));
        }
        sum += shadowed ? vec3(0.0) : lit;
    }
    // D of the whole segment: the end's read along the same direction.
    vec3 b = a + len * d;
    float r_b = length(b);
    float depth_at_b = skyview_march_depth((r_b - u_planet_radius) / thickness, back * dot(b, d) / r_b, scale, offset);
    float depth = max(towards_ground ? depth_at_b - depth_at_a : depth_at_a - depth_at_b, 0.0);
    return vec4(sum * ds, depth);
}
