// The sky-view table (after Hillaire 2020): for the current camera position, the in-scattering
// integral J (without its phase factor, see scattered_sunlight.glsl) of every view direction,
// by latitude and longitude in the camera's local frame. Rebuilt every frame by
// skyview_build.frag; used only for a camera in the lower air (framework/skyview.py).
//
// Longitude is the azimuth phi of the view direction from the sun's vertical plane; the sky is
// symmetric about that plane, so phi in [0, pi] covers it: u = sin(phi / 2) (Hillaire's
// mapping, a little denser towards the sun). Latitude is the view's zenith angle theta, split at
// the horizon's zenith angle Z = pi - asin(Ri / r): the upper half of the table holds the rays
// that leave the atmosphere, x = sqrt(1 - theta / Z), the lower half those that meet the ground,
// x = sqrt((theta - Z) / (pi - Z)); x = 0 at the horizon, where the squares crowd the texels.
// Each half maps [0, 1] onto its own texel centres, so the horizon's two sides are never
// interpolated with each other.
#include "texel_centres.glsl"

uniform sampler2D u_skyview_table;
uniform vec2 u_skyview_size;         // texels: longitude x latitude (192 x 108)

// The camera's local frame, the same for every pixel of a frame (framework/skyview.py):
// columns up, the horizontal direction towards the sun, and up x that.
uniform mat3 u_skyview_frame;
uniform float u_horizon_zenith_angle;    // Z = pi - asin(Ri / |eye|), radians

// Texture coordinates of the direction dir from the camera.
vec2 skyview_coordinates(vec3 dir, bool meets_ground) {
    mat3 frame = u_skyview_frame;
    float cos_zenith = dot(dir, frame[0]);
    vec2 horizontal = vec2(dot(dir, frame[1]), dot(dir, frame[2]));
    float cos_phi = dot(horizontal, horizontal) > 1e-12 ? normalize(horizontal).x : 1.0;
    float u = sqrt(clamp(0.5 * (1.0 - cos_phi), 0.0, 1.0));
    float theta = acos(clamp(cos_zenith, -1.0, 1.0));
    float horizon = u_horizon_zenith_angle;
    float half_rows = 0.5 * u_skyview_size.y;
    float v;
    if (meets_ground) {
        float x = sqrt(clamp((theta - horizon) / max(PI - horizon, 1e-6), 0.0, 1.0));
        v = 0.5 - 0.5 * unit_to_texel(x, half_rows);
    } else {
        float x = sqrt(clamp(1.0 - theta / horizon, 0.0, 1.0));
        v = 0.5 + 0.5 * unit_to_texel(x, half_rows);
    }
    return vec2(unit_to_texel(u, u_skyview_size.x), v);
}

// J of the direction dir from the camera.
vec3 skyview_table(vec3 dir, bool meets_ground) {
    return texture(u_skyview_table, skyview_coordinates(dir, meets_ground)).rgb;
}
