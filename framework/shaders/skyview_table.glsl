// The sky-view table (after Hillaire 2020): for the current camera position, the in-scattering
// integral J (without its phase factor, see scattered_sunlight.glsl) of every view direction,
// by latitude and longitude in the camera's local frame. Rebuilt every frame by
// skyview_build.frag for a camera in the lower air (framework/skyview.py). In bonus
// assignment C's form the mapping between directions and texture coordinates, and the lookup,
// are the bonus's (skyview.glsl); the framework's own method maps by skyview_mapping.glsl, and
// from space by skyview_space.glsl. This file holds what both forms share.
#include "texel_centres.glsl"

// The table for the camera where it stands: its frame, the same for every pixel of a frame
// (framework/skyview.py), the zenith angle of the horizon seen from there, and its size.
struct SkyViewTable {
    mat3 frame;                  // columns: up, the horizontal direction towards the sun, up x that
    float horizon_zenith_angle;  // Z = pi - asin(Ri / |eye|), radians
    vec2 size;                   // texels: longitude x latitude (192 x 108 in bonus C's form; latitude even)
};

uniform mat3 u_skyview_frame;
uniform float u_horizon_zenith_angle;
uniform vec2 u_skyview_size;

// The table the framework built for this frame.
SkyViewTable skyview_table_of_this_frame() {
    return SkyViewTable(u_skyview_frame, u_horizon_zenith_angle, u_skyview_size);
}

// J at texture coordinates (u, v) of the table, linearly interpolated between texel centres.
// Defined by the program that reads the table (skyview_table_texture.glsl for a render; the
// grader's probes give a table of known values).
vec3 skyview_table_value(vec2 coordinates);
