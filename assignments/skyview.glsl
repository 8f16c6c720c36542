// Bonus assignment C: the sky-view table (after Hillaire 2020).
// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write
// consts and functions instead (see 'What a submission may contain' in assignments/README.md).
//
// For a camera in the lower air every pixel's ray starts at the camera, so the sky's
// in-scattering integral J depends on the view direction alone: the framework renders a small
// table of J by direction every frame (skyview_build.frag, one ray march of assignment 5 per
// texel along skyview_direction of the texel's centre) and each pixel reads it once
// (skyview_scattering.glsl, with in_scattering_skyview_table). The table is SkyViewTable's
// size, 192 x 108 texels, in the camera's frame (skyview_table.glsl):
//
// Longitude is the azimuth phi of the view direction from the sun's vertical plane (the plane
// of frame[0], up, and frame[1], the horizontal direction towards the sun). The sky is
// symmetric about that plane, so phi in [0, pi] covers it: u = sin(phi / 2), a little denser
// towards the sun.
//
// Latitude is the view's zenith angle theta, split at the horizon's zenith angle Z: the rays
// that meet the ground (theta > Z) fill the lower half of the table, v < 0.5, with
// x = sqrt((theta - Z) / (pi - Z)), and the rays that leave the atmosphere the upper half,
// v > 0.5, with x = sqrt(1 - theta / Z). x = 0 at the horizon, where J changes fastest and the
// square root crowds the texels. Each half maps x in [0, 1] onto its own texel centres
// (texel_centres.glsl, over size.y / 2 rows), so the horizon's two sides are never
// interpolated with each other:
//     lower half: v = 0.5 - 0.5 unit_to_texel(x, size.y / 2)   (x = 1, the nadir: v = 0.5 / size.y)
//     upper half: v = 0.5 + 0.5 unit_to_texel(x, size.y / 2)   (x = 1, the zenith: v = 1 - 0.5 / size.y)
// and u maps onto the texel centres of the size.x columns the same way.
#include "geometry.glsl"                    // ground_distance
#include "skyview_table.glsl"               // SkyViewTable, skyview_table_value(), texel centres
#include "scattered_sunlight.glsl"          // ESun (K_R F(theta, 0) + K_M F(theta, g))
#include "scattering_lut.glsl"              // optical_depth_lut, optical_depth_between_lut

// Texture coordinates (u, v) of the view direction dir (a unit vector) in the table; meets_ground
// says which half of the table holds it (the ray meets the ground: theta > Z).
vec2 skyview_coordinates(vec3 dir, bool meets_ground, SkyViewTable table) {
    // TODO: the zenith angle theta from dot(dir, up); the azimuth's cosine from the horizontal
    //       part of dir in the frame (any azimuth for a vertical dir); u = sin(phi / 2) and x in
    //       the half that meets_ground names; both onto texel centres with unit_to_texel.
    return vec2(0.0);
}

// The view direction of texture coordinates (u, v) in the table, the inverse of
// skyview_coordinates on the side of the sun's vertical plane towards frame[2] (phi in
// [0, pi]); v < 0.5 is the half of the rays that meet the ground. The framework's builder
// marches the ray of each texel's centre along it.
vec3 skyview_direction(vec2 coordinates, SkyViewTable table) {
    // TODO: undo the texel centres with texel_to_unit (each half of v over its size.y / 2
    //       rows), then x back to theta and u back to phi (cos(phi) = 1 - 2 u^2), and the
    //       direction cos(theta) up + sin(theta) (cos(phi) frame[1] + sin(phi) frame[2]).
    return vec3(0.0);
}

// Iv along dir from the camera at eye (in the air, below the table's altitude) to t_end, from
// the table: Iv = ESun (K_R F(theta, 0) + K_M F(theta, g)) J(dir), J read at dir's coordinates
// with skyview_table_value(); view_transmittance = exp(-(4 pi K) D(Pa Pb)) from the
// optical-depth table, Pa = eye + t_start dir, Pb = eye + t_end dir.
vec3 in_scattering_skyview_table(SkyViewTable table, vec3 eye, vec3 dir, float t_start, float t_end,
                                 vec3 sun_dir, out vec3 view_transmittance) {
    // TODO: whether the ray meets the ground (ground_distance); the transmittance to the top
    //       of the atmosphere is one lookup (optical_depth_lut), to the ground two
    //       (optical_depth_between_lut); an empty segment has no in-scattering; then the
    //       table's J at skyview_coordinates times scattered_sunlight().
    view_transmittance = vec3(1.0);
    return vec3(0.0);
}
