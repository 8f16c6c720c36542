#version 330 core
// The scene tests of the first three assignments, with the later ones replaced by a record.
//
// For a fixed eye the picture is a function of the ray direction alone, so the reference's
// radiance, view segment, in-scattered light, view transmittance and sunlight are recorded
// along the rays of a camera that sees a little more than the test's (grading/standins.py),
// and looked up here along the rays the graded code makes. Pixel centres of the test image
// fall on texel centres of the record, so a correct camera reads the record exactly.
//   STANDIN_CAMERA      the radiance along the camera's rays
//   STANDIN_RAY_SPHERE  the radiance where ray_sphere finds the recorded view segment (and
//                       ground), else a wrong-by-construction -1
//   STANDIN_TERRAIN     the ground shaded by terrain.glsl with the recorded light
// No code of the later assignments is in the program: GEOMETRY and SURFACE name
// geometry.glsl (ray_sphere) and terrain.glsl only for the assignments that come after them,
// else nothing.glsl.
#include "atmosphere.glsl"
#include "camera.glsl"
#include GEOMETRY
#include SURFACE

uniform vec2 u_viewport_origin;
uniform sampler2D u_record_radiance;
uniform sampler2D u_record_segment;
uniform sampler2D u_record_in_scattered;
uniform sampler2D u_record_view_transmittance;
uniform sampler2D u_record_sunlight;
// The record camera: its orthonormal basis and the half extents of its image plane (at one
// unit in front of the eye), and its size in texels.
uniform vec3 u_record_right;
uniform vec3 u_record_up;
uniform vec3 u_record_forward;
uniform vec2 u_record_half_extent;
// Largest difference, world units, between a segment end found here and the recorded one.
uniform float u_segment_tolerance;

layout(location = 0) out vec4 radiance_out;

const vec3 WRONG = vec3(-1.0);   // no radiance is negative: never matches the solution

// The record texel the direction goes through, or (-1, -1) outside the record.
ivec2 record_texel(vec3 dir) {
    float along = dot(dir, u_record_forward);
    vec2 size = vec2(textureSize(u_record_radiance, 0));
    if (along <= 0.0) {
        return ivec2(-1);
    }
    vec2 plane = vec2(dot(dir, u_record_right), dot(dir, u_record_up)) / along;
    vec2 pixel = (plane / u_record_half_extent * 0.5 + 0.5) * size;
    if (any(lessThan(pixel, vec2(0.0))) || any(greaterThanEqual(pixel, size))) {
        return ivec2(-1);
    }
    return ivec2(floor(pixel));
}

vec3 recorded(sampler2D record, ivec2 texel) {
    return texelFetch(record, texel, 0).rgb;
}

void main() {
    vec3 dir = camera_ray(gl_FragCoord.xy - u_viewport_origin, u_resolution, u_forward, u_up, u_fov_y);
    ivec2 texel = record_texel(dir);
    vec3 radiance = WRONG;
    if (texel.x >= 0) {
        radiance = recorded(u_record_radiance, texel);
#ifndef STANDIN_CAMERA
        // The view segment as render.frag finds it.
        vec2 air = ray_sphere(u_eye, dir, u_atmosphere_radius);
        bool in_air = air.y > 0.0;
        float t_start = max(air.x, 0.0);
        float t_ground = in_air ? ground_distance(u_eye, dir) : -1.0;
        float t_end = t_ground >= 0.0 ? min(t_ground, air.y) : air.y;
        vec4 segment = texelFetch(u_record_segment, texel, 0);
#endif
#ifdef STANDIN_RAY_SPHERE
        // The same stretch of air (a zero-length one counts as none) and the same ground.
        float tolerance = u_segment_tolerance;
        float air_length = in_air ? max(t_end, t_start) - t_start : 0.0;
        float recorded_length = segment.w > 0.5 ? segment.y - segment.x : 0.0;
        bool no_air = air_length <= tolerance && recorded_length <= tolerance;
        bool same_ends = abs(t_start - segment.x) <= tolerance && abs(max(t_end, t_start) - segment.y) <= tolerance;
        bool same_ground = (t_ground >= 0.0) == (segment.z >= 0.0);
        if (!(no_air || (same_ends && same_ground))) {
            radiance = WRONG;
        }
#endif
#ifdef STANDIN_TERRAIN
        vec3 surface = u_eye + t_ground * dir;
        if (in_air && t_ground >= 0.0) {
            radiance = recorded(u_record_in_scattered, texel);
            if (dot(surface, u_sun_dir) > 0.0) {
                radiance = seen_through_air(radiance,
                                            surface_radiance(surface, u_sun_dir, recorded(u_record_sunlight, texel)),
                                            recorded(u_record_view_transmittance, texel));
            }
        }
#endif
    }
    radiance_out = vec4(radiance, 1.0);
}
