// Assignment 3: the planet's surface, and the light it sends through the air to the camera.
// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write
// consts and functions instead (see 'What a submission may contain' in assignments/README.md).
#include "terrain_albedo.glsl"

// Ie: radiance leaving the surface point p towards the camera, for a Lambertian surface
// lit by the sun:  Ie = albedo(n) / pi * ESun * sunlight * max(dot(n, sun_dir), 0)
//   p           a point on the planet's surface (world units); n = p / |p|
//   sunlight    exp(-t(P Pc)), the fraction of sunlight that reaches p through the air
//   terrain_albedo(n) (framework/shaders/terrain_albedo.glsl) gives the albedo; u_sun_intensity is ESun.
vec3 surface_radiance(vec3 p, vec3 sun_dir, vec3 sunlight) {
    // TODO: Lambert's law with the procedural albedo and the attenuated sunlight.
    return vec3(0.0);
}

// "Are you looking at an object?": what the camera receives from a surface seen through air,
//   I'v = Iv + Ie * exp(-t(Pa Pb))
//   in_scattered       Iv, light scattered towards the camera along the view segment
//   surface            Ie, radiance leaving the surface (surface_radiance)
//   view_transmittance exp(-t(Pa Pb)) along the view segment, camera to surface
vec3 seen_through_air(vec3 in_scattered, vec3 surface, vec3 view_transmittance) {
    // TODO: add the surface's light, attenuated on its way to the camera.
    return in_scattered;
}
