#version 330 core
// The one program every scene and method runs: camera in space or in the air, sky or ground.
//
// Specialised by defines from the scene (framework/programs.py): the method's define (its entry
// in framework/methods.py) picks the scattering method, `#include SCATTERING` includes its file;
// HAS_TERRAIN shades the surface; HAS_MIE adds Mie scattering. Writes HDR radiance.
//
// Every view segment it asks IN_SCATTERING for runs to where its ray ends, the ground or the
// top of the atmosphere: a method may leave out what a segment ending in the air would need.
#define WHOLE_SEGMENTS 1
#include "atmosphere.glsl"
#include "camera.glsl"
#include "geometry.glsl"
#include SCATTERING
#ifdef HAS_TERRAIN
#include "terrain.glsl"
#endif

#if defined(METHOD_SLOW)
#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_slow(eye, dir, t0, t1, u_sun_dir, u_view_samples, u_light_samples, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_to_sun_slow(p, u_sun_dir, u_light_samples)
#elif defined(METHOD_LUT)
#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_lut(eye, dir, t0, t1, u_sun_dir, u_view_samples, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_lut(p, u_sun_dir)
#elif defined(METHOD_CLOSED_FORM)
#define IN_SCATTERING(eye, dir, t0, t1, view_t) \
    in_scattering_closed_form(eye, dir, t0, t1, u_sun_dir, u_view_samples, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) optical_depth_closed_form(p, u_sun_dir)
#endif
// The framework's own methods (framework/methods.py) define both macros in their files.
#if !defined(IN_SCATTERING) || !defined(OPTICAL_DEPTH_TO_SUN)
#error "the method's file must define IN_SCATTERING and OPTICAL_DEPTH_TO_SUN (framework/methods.py)"
#endif

uniform vec2 u_viewport_origin;      // lower-left corner of the viewport, window pixels

layout(location = 0) out vec4 radiance_out;
#ifdef RECORD
// What the grader records of the reference along each view ray (grading/standins.py), for the
// scene tests of the camera, ray-sphere and terrain assignments.
layout(location = 1) out vec4 segment_out;              // t_start, t_end, t_ground (-1: none), 1 if in air
layout(location = 2) out vec4 in_scattered_out;         // Iv along the view segment
layout(location = 3) out vec4 view_transmittance_out;   // exp(-t(Pa Pb))
layout(location = 4) out vec4 sunlight_out;             // exp(-t(P Pc)) at the sunlit ground point, else 0
#endif

void main() {
    vec3 dir = camera_ray(gl_FragCoord.xy - u_viewport_origin, u_resolution, u_forward, u_up, u_fov_y);
    vec2 air = ray_sphere(u_eye, dir, u_atmosphere_radius);
    vec3 radiance = vec3(0.0);
#ifdef RECORD
    segment_out = vec4(0.0, 0.0, -1.0, 0.0);
    in_scattered_out = vec4(0.0, 0.0, 0.0, 1.0);
    view_transmittance_out = vec4(1.0);
    sunlight_out = vec4(0.0, 0.0, 0.0, 1.0);
#endif
    if (air.y > 0.0) {
        // The view segment inside the air: from the camera (or where the ray enters) to
        // where it leaves, or to the ground, which is always opaque.
        float t_start = max(air.x, 0.0);
        float t_ground = ground_distance(u_eye, dir);
        float t_end = t_ground >= 0.0 ? min(t_ground, air.y) : air.y;
        vec3 view_transmittance;
        radiance = IN_SCATTERING(u_eye, dir, t_start, max(t_end, t_start), view_transmittance);
#ifdef RECORD
        segment_out = vec4(t_start, max(t_end, t_start), t_ground, 1.0);
        in_scattered_out = vec4(radiance, 1.0);
        view_transmittance_out = vec4(view_transmittance, 1.0);
#endif
#ifdef HAS_TERRAIN
        vec3 surface = u_eye + t_ground * dir;
        if (t_ground >= 0.0 && dot(surface, u_sun_dir) > 0.0) {
            vec3 sunlight = transmittance(OPTICAL_DEPTH_TO_SUN(surface));
#ifdef RECORD
            sunlight_out = vec4(sunlight, 1.0);
#endif
            radiance = seen_through_air(radiance, surface_radiance(surface, u_sun_dir, sunlight),
                                        view_transmittance);
        }
#endif
    }
    radiance_out = vec4(radiance, 1.0);
}
