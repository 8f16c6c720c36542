// The framework's own mapping between the sky-view table's texels and view directions, for a
// camera in the lower air (framework/skyview.py, CAMERA_TABLE): bonus assignment C's layout
// (skyview_table.glsl's frame; the rays that meet the ground in the lower half of the rows,
// those that leave the atmosphere in the upper half, each half's first row at the horizon),
// with coordinates that need no inverse trigonometric function, no division by the
// horizontal's length and one division in all, since on a CPU driver every pixel pays for
// them (bonus C's textbook mapping stays the handout's, and the grader renders it:
// framework/programs.py, BONUS_FORM).
//
// Longitude is the direction's component towards the sun's side, s = dot(dir, frame[1]) in
// [-1, 1]: u = (1 - s) / 2, the sun's side first. The sky is symmetric about the sun's vertical
// plane, so J depends on the component across it, dot(dir, frame[2]), only through its square,
// 1 - c^2 - s^2: J is a smooth function of (s, c) on the whole disc s^2 + c^2 <= 1, and a row's
// texels beyond the disc repeat the ray at its edge (skyview_texel_direction).
//
// Latitude: with c = cos(theta) = dot(dir, frame[0]), T = tan(theta / 2) = sqrt((1 - c) / (1 + c))
// and q = tan(Z / 2) at the horizon's zenith angle Z (a constant of the frame):
//   upper half (theta < Z):  x = sqrt(1 - T / q)    (tan(theta / 2) / tan(Z / 2), 0 at the zenith)
//   lower half (theta > Z):  x = sqrt(1 - q / T)    (tan((pi - theta) / 2) / tan((pi - Z) / 2))
// x is 0 at the horizon and 1 at the zenith or the nadir, and the square root crowds the rows
// beside the horizon, where J changes fastest, as bonus C's x does (each ratio falls linearly
// with theta's distance from Z there, by 1 / sin(Z) per radian, against bonus C's 1 / Z).
// Both go onto texel centres (texel_centres.glsl) by the frame's constants u_skyview_texels.
#include "skyview_table.glsl"

// q = tan(Z / 2) and 1 / q, from framework/skyview.py (mapping_uniforms) in float64.
uniform vec2 u_horizon_half_tangent;
// The texel centres of both axes as offset + scale: (offset, scale) of u as a function of s,
// and of v - 0.5 as one of x in either half (v = 0.5 +- (offset + scale x)).
uniform vec4 u_skyview_texels;
// The frame's first two columns (up, the horizontal direction towards the sun) as vectors of
// their own: on llvmpipe the two dot products with columns of the mat3 uniform measured about
// 1 ms more a frame at 512x512 than with vec3 uniforms.
uniform vec3 u_skyview_up;
uniform vec3 u_skyview_sunward;

// Texture coordinates of the unit view direction dir in the frame's table; meets_ground says
// which half holds it (the ray meets the ground).
vec2 skyview_texel(vec3 dir, bool meets_ground) {
    float c = dot(dir, u_skyview_up);
    float s = dot(dir, u_skyview_sunward);
    // The ratio squared, (T / q)^2 above the horizon, (q / T)^2 below, as one division; at
    // least 0 where float32 rounding puts |c| a little over 1 at the zenith or the nadir.
    float above = 1.0 - c;
    float below = u_horizon_half_tangent.x * u_horizon_half_tangent.x * (1.0 + c);
    float ratio = sqrt(max(meets_ground ? below / above : above / below, 0.0));
    float x = sqrt(max(1.0 - ratio, 0.0));
    vec4 t = u_skyview_texels;
    return vec2(t.x + t.y * s, 0.5 + (meets_ground ? -1.0 : 1.0) * (t.z + t.w * x));
}

// The unit direction at texture coordinates `coordinates` of the frame's table, the inverse of
// skyview_texel on the side of the sun's vertical plane towards frame[2]; a texel beyond the
// disc s^2 + c^2 <= 1 gets the ray at the disc's edge, in the sun's plane.
vec3 skyview_texel_direction(vec2 coordinates, mat3 frame) {
    vec4 t = u_skyview_texels;
    bool meets_ground = coordinates.y < 0.5;
    float x = (abs(coordinates.y - 0.5) - t.z) / t.w;
    // tan(theta / 2) (above) or tan((pi - theta) / 2) (below), and cos, sin of its double.
    float half_tangent = (1.0 - x * x) * (meets_ground ? u_horizon_half_tangent.y : u_horizon_half_tangent.x);
    float square = half_tangent * half_tangent;
    float c = (meets_ground ? -1.0 : 1.0) * (1.0 - square) / (1.0 + square);
    float horizontal = 2.0 * half_tangent / (1.0 + square);       // sin(theta)
    float s = clamp((coordinates.x - t.x) / t.y, -horizontal, horizontal);
    float across = sqrt(max((horizontal - s) * (horizontal + s), 0.0));
    return normalize(c * frame[0] + s * frame[1] + across * frame[2]);
}
