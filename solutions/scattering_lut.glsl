// Assignment 5: the scattering integral with optical depths read from a lookup table.
//
// Only the outer sum remains: at each sample P along the view ray, D(P Pc) towards the sun
// and D(Pa P) back to the camera are read from the table D(h, mu) (optical_depth_table.glsl)
// instead of being integrated. The table holds depths from a point to the TOP of the
// atmosphere, so a depth between two points is a difference of two lookups along the same
// line (the subtraction trick), looking along the direction whose table path stays in the air.
#include "scattering_slow.glsl"
#include "optical_depth_table.glsl"

// D(p -> top) along dir, from the table: h = altitude(p), mu = cosine between dir and the
// local vertical p / |p|.
float optical_depth_lut(vec3 p, vec3 dir) {
    // BEGIN SOLUTION
    // TODO: look the depth up with optical_depth_table(h, mu).
    // stub: return 0.0;
    return optical_depth_table(altitude(p), dot(normalize(p), dir));
    // END SOLUTION
}

// D(a b) between two points in the air, by the subtraction trick:
//   D(a b) = D(a -> top, u) - D(b -> top, u),  u = (b - a) / |b - a|,
// valid only when the line from a through b does not go on into the planet; then use the
// other direction: D(a b) = D(b -> top, -u) - D(a -> top, -u).
float optical_depth_between_lut(vec3 a, vec3 b) {
    // BEGIN SOLUTION
    // TODO: the subtraction trick, choosing the direction whose table path stays in the air
    //       (ground_distance says whether a ray hits the planet). Guard a == b.
    // stub: return 0.0;
    vec3 offset = b - a;
    float distance = length(offset);
    if (distance <= 0.0) {
        return 0.0;
    }
    vec3 u = offset / distance;
    float depth = ground_distance(a, u) < 0.0
        ? optical_depth_lut(a, u) - optical_depth_lut(b, u)
        : optical_depth_lut(b, -u) - optical_depth_lut(a, -u);
    return max(depth, 0.0);
    // END SOLUTION
}

// Iv and view_transmittance as in_scattering_slow, with view_samples outer samples and the
// optical depths from the table. Samples the planet shadows (sun_blocked) get no sunlight.
// The outer step ds is in units of T, as in in_scattering_slow.
vec3 in_scattering_lut(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                       int view_samples, out vec3 view_transmittance) {
    // BEGIN SOLUTION
    // TODO: the outer sum of in_scattering_slow with table lookups for both depths.
    // stub: view_transmittance = vec3(1.0);
    // stub: return vec3(0.0);
    vec3 pa = eye + t_start * dir;
    float step = (t_end - t_start) / float(view_samples);
    vec3 extinction = extinction_coefficient();
    // D(Pa P) by the subtraction trick along the whole ray: the direction whose table path
    // stays in the air is the same for every sample, so Pa's lookup is made once.
    bool towards_ground = ground_distance(pa, dir) >= 0.0;
    vec3 away = towards_ground ? -dir : dir;
    float depth_at_camera = optical_depth_lut(pa, away);
    vec3 sum = vec3(0.0);
    for (int i = 0; i < view_samples; ++i) {
        vec3 p = eye + (t_start + (float(i) + 0.5) * step) * dir;
        if (sun_blocked(p, sun_dir)) {
            continue;
        }
        float depth_here = optical_depth_lut(p, away);
        float view_depth = towards_ground ? depth_here - depth_at_camera : depth_at_camera - depth_here;
        float depth = optical_depth_lut(p, sun_dir) + max(view_depth, 0.0);
        sum += density(altitude(p)) * exp(-extinction * depth);
    }
    sum *= step / atmosphere_thickness();
    view_transmittance = transmittance(optical_depth_between_lut(pa, eye + t_end * dir));
    float cos_theta = dot(sun_dir, -dir);
    vec3 scattering = rayleigh_coefficient() * phase(cos_theta, 0.0)
                    + mie_coefficient() * phase(cos_theta, u_mie_g);
    return u_sun_intensity * scattering * sum;
    // END SOLUTION
}
