// The framework's own mapping between the sky-view table's texels and view directions, for a
// camera in the lower air (framework/skyview.py, CAMERA_TABLE): bonus assignment C's layout
// (skyview_table.glsl's frame; the rays that meet the ground in the lower half of the rows,
// those that leave the atmosphere in the upper half, each half's first row at the horizon),
// with coordinates that take no inverse trigonometric function, no division and one square
// root: on a CPU driver every pixel pays for each operation (about 0.08 ms a vector operation
// at 512x512 on llvmpipe), and bonus C's textbook mapping takes four times as many. Bonus C's
// mapping stays the handout's, and the grader renders it (framework/programs.py, BONUS_FORM).
//
// Longitude is the direction's component towards the sun's side, s = dot(dir, frame[1]) in
// [-1, 1]: u = (1 - s) / 2, the sun's side first. Latitude is the cosine of the zenith angle,
// c = dot(dir, frame[0]), split at the horizon's, c_h = cos(Z):
//   upper half (c > c_h):  x = sqrt((c - c_h) / (1 - c_h))      (1 at the zenith)
//   lower half (c < c_h):  x = sqrt((c_h - c) / (1 + c_h))      (1 at the nadir)
// x is 0 at the horizon, and the square root crowds the rows beside it, where J changes
// fastest, as bonus C's x does. The sky is symmetric about the sun's vertical plane, so J
// depends on the component across it, dot(dir, frame[2]), only through its square,
// 1 - c^2 - s^2: J is a smooth function of (s, c) on the whole disc s^2 + c^2 <= 1, the
// zenith included (where bonus C's azimuth is undefined), and a row's texels beyond the disc
// repeat the ray at its edge (skyview_texel_direction). Both coordinates go onto texel centres
// (texel_centres.glsl) through the frame's constants (framework/skyview.py, mapping_uniforms),
// folded so that a pixel computes u = dot(dir, u_skyview_longitude.xyz) + u_skyview_longitude.w,
// a = k c + m (the upper half's x^2, negative below the horizon), x^2 = a, or ratio a below,
// and v = 1/2 +- (first + scale x).
//
// Which half a direction's texel is in comes from a's sign, not from the ray's intersection
// with the ground: for a camera above the ground a ray meets it exactly where its zenith angle
// is past the horizon's (c < c_h), and the test is one comparison of what the rows need
// anyway. Measured on llvmpipe at 512x512 (one thread's CPU time, round robin), the half by
// ground_distance() and each half's four row constants cost 0.59-0.62 ms more of twilight's
// 7.9 ms scene pass and 0.36-0.41 ms of noon_horizon's and sunset's 12.9 ms; the half by
// ground_distance() alone 0.24-0.36 ms on twilight (framework/bench/profile.py, the lookup's
// section). The cosine is also the nearer to the float64 geometry: float32's ground_distance()
// can miss the ground beside the horizon (tests/test_skyview_mapping.py).
#include "skyview_table.glsl"

// The frame's up column, frame[0], as a vector of its own.
uniform vec3 u_skyview_up;
// u = dot(dir, xyz) + w: frame[1] scaled onto the columns' centres, and their offset.
uniform vec4 u_skyview_longitude;
// (k, m, first, scale): a = k c + m, and v = 1/2 +- (first + scale x).
uniform vec4 u_skyview_rows;
// x^2 = ratio a below the horizon: ratio = -(1 - c_h) / (1 + c_h).
uniform float u_skyview_ground_ratio;

// Texture coordinates of the unit view direction dir in the frame's table, in the half of the
// rays that meet the ground where c < c_h.
vec2 skyview_texel(vec3 dir) {
    float a = u_skyview_rows.x * dot(dir, u_skyview_up) + u_skyview_rows.y;
    bool meets_ground = a < 0.0;
    // a and ratio a are both at least 0 on their side of the horizon.
    float x = sqrt(a * (meets_ground ? u_skyview_ground_ratio : 1.0));
    return vec2(dot(dir, u_skyview_longitude.xyz) + u_skyview_longitude.w,
                0.5 + (meets_ground ? -1.0 : 1.0) * (u_skyview_rows.z + u_skyview_rows.w * x));
}

// The unit direction at texture coordinates `coordinates` of the frame's table, the inverse of
// skyview_texel on the side of the sun's vertical plane towards frame[2]; a texel beyond the
// disc s^2 + c^2 <= 1 gets the ray at the disc's edge, in the sun's plane.
vec3 skyview_texel_direction(vec2 coordinates, mat3 frame) {
    bool meets_ground = coordinates.y < 0.5;
    vec4 rows = u_skyview_rows;
    vec4 longitude = u_skyview_longitude;
    float x = (abs(coordinates.y - 0.5) - rows.z) / rows.w;
    float a = x * x / (meets_ground ? u_skyview_ground_ratio : 1.0);
    float c = clamp((a - rows.y) / rows.x, -1.0, 1.0);
    float horizontal = sqrt(max(1.0 - c * c, 0.0));
    // s from u: u = (1 - s) / 2 onto the columns' centres, which longitude.xyz holds scaled.
    float s = clamp((coordinates.x - longitude.w) / dot(longitude.xyz, frame[1]), -horizontal, horizontal);
    float across = sqrt(max((horizontal - s) * (horizontal + s), 0.0));
    return normalize(c * frame[0] + s * frame[1] + across * frame[2]);
}
