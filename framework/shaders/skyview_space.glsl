// The sky-view table for a camera outside the atmosphere (framework/skyview.py, SPACE_TABLE):
// the framework's own mapping between the table's texels and the camera's rays, in the frame of
// skyview_table.glsl (columns: up = eye / |eye|, the horizontal direction towards the sun,
// up x that), for the table that bonus assignment C's mapping serves in the lower air.
//
// From outside, every ray that meets the air points into the cone around -up of half-angle
// asin(Ro / |eye|), a few degrees or less far away, which the zenith angles of bonus C spread
// over a handful of texels. Here a ray is fixed by its impact parameter p = |eye x dir|, the
// distance of its line from the planet's centre (world units, in [0, Ro]), and by its azimuth
// phi about the vertical, measured from the sun's side and folded into [0, pi] (the sky is
// symmetric about the plane of the sun and the camera). The columns follow the azimuth's
// diamond angle, from the direction's components towards the sun, s = dir.frame[1], and
// across, a = |dir.frame[2]|:
//   u = (1 - s / (|s| + a)) / 2,
// monotonic in phi with du/dphi between 1/4 and 1/2: within 2x of even spacing at one
// division a pixel, where bonus C's u = sin(phi / 2) crowds the sun's side and leaves the side
// away from it, where the terminator crosses the disc, 8 degrees a column at 192 columns.
// The lower half of the rows holds the rays that meet the ground (p <= Ri), the upper half the
// others (Ri < p <= Ro), each denser towards p = Ri, where the path through the air is longest
// (the limb):
//   lower: v = 0.5 - 0.5 x, x = sqrt(1 - p / Ri);   upper: v = 0.5 + 0.5 x, x = sqrt((p - Ri) / (Ro - Ri)),
// each of u and x onto the texel centres of its range (texel_centres.glsl).
#include "skyview_table.glsl"

// p = |eye x dir|: how far the line of the ray passes from the planet's centre (world units).
float impact_parameter(vec3 eye, vec3 dir) {
    return length(cross(eye, dir));
}

// The texture coordinates of the ray from the camera along dir, of impact parameter p, that
// meets the ground or not.
vec2 skyview_space_coordinates(vec3 dir, float p, bool meets_ground, SkyViewTable table) {
    float towards_sun = dot(dir, table.frame[1]);
    float across = abs(dot(dir, table.frame[2]));
    float u = 0.5 - 0.5 * towards_sun / max(abs(towards_sun) + across, 1e-30);
    float half_rows = 0.5 * table.size.y;
    float x = meets_ground ? sqrt(clamp(1.0 - p / u_planet_radius, 0.0, 1.0))
                           : sqrt(clamp((p - u_planet_radius) / atmosphere_thickness(), 0.0, 1.0));
    float side = meets_ground ? -0.5 : 0.5;
    return vec2(unit_to_texel(u, table.size.x), 0.5 + side * unit_to_texel(x, half_rows));
}

// The unit direction from the camera at eye (|eye| > Ro) of the ray at texture coordinates
// `coordinates` (the inverse of skyview_space_coordinates), and its impact parameter.
vec3 skyview_space_direction(vec2 coordinates, vec3 eye, SkyViewTable table, out float p) {
    float u = texel_to_unit(coordinates.x, table.size.x);
    float v = coordinates.y;
    float half_rows = 0.5 * table.size.y;
    float x = texel_to_unit(v < 0.5 ? 1.0 - 2.0 * v : 2.0 * v - 1.0, half_rows);
    p = v < 0.5 ? u_planet_radius * (1.0 - x * x) : u_planet_radius + atmosphere_thickness() * x * x;
    float sin_alpha = p / length(eye);                  // alpha: the angle from the centre's direction
    float cos_alpha = sqrt(max(1.0 - sin_alpha * sin_alpha, 0.0));
    // (towards the sun, across) on the diamond |towards| + across = 1, then onto the circle.
    float towards_sun = 1.0 - 2.0 * u;
    vec2 azimuth = normalize(vec2(towards_sun, 1.0 - abs(towards_sun)));
    mat3 frame = table.frame;
    return normalize(-cos_alpha * frame[0] + sin_alpha * (azimuth.x * frame[1] + azimuth.y * frame[2]));
}
