// Assignment 5: the scattering integral with optical depths read from a lookup table.
// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write
// consts and functions instead (see 'What a submission may contain' in assignments/README.md).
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
    // TODO: look the depth up with optical_depth_table(h, mu).
    return 0.0;
}

// D(a b) between two points in the air, by the subtraction trick:
//   D(a b) = D(a -> top, u) - D(b -> top, u),  u = (b - a) / |b - a|,
// valid only when the line from a through b does not go on into the planet; then use the
// other direction: D(a b) = D(b -> top, -u) - D(a -> top, -u).
float optical_depth_between_lut(vec3 a, vec3 b) {
    // TODO: the subtraction trick, choosing the direction whose table path stays in the air
    //       (ground_distance says whether a ray hits the planet). Guard a == b.
    return 0.0;
}

// Iv and view_transmittance as in_scattering_slow, with view_samples outer samples and the
// optical depths from the table. Samples the planet shadows (sun_blocked) get no sunlight.
// The outer step ds is in units of T, as in in_scattering_slow.
vec3 in_scattering_lut(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                       int view_samples, out vec3 view_transmittance) {
    // TODO: the outer sum of in_scattering_slow with table lookups for both depths.
    view_transmittance = vec3(1.0);
    return vec3(0.0);
}
