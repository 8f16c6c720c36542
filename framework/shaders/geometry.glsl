// Where rays meet the planet, built on the ray_sphere assignment.
#include "ray_sphere.glsl"

// Distance along a unit ray from `origin` (on or above the surface) to the planet's surface,
// or -1 when the ray does not hit it. Deciding by the direction first keeps a camera exactly
// at sea level robust: looking up never hits the ground it stands on.
float ground_distance(vec3 origin, vec3 dir) {
    if (dot(origin, dir) >= 0.0) {
        return -1.0;
    }
    vec2 t = ray_sphere(origin, dir, u_planet_radius);
    return t.y > 0.0 ? max(t.x, 0.0) : -1.0;
}

// True when the planet stands between `p` and the sun: p lies in the planet's cylindrical
// shadow, on the night side (dot(p, s) < 0 and its distance from the sun axis < Ri).
bool sun_blocked(vec3 p, vec3 sun_dir) {
    float along = dot(p, sun_dir);
    vec3 off_axis = p - along * sun_dir;
    return along < 0.0 && dot(off_axis, off_axis) < u_planet_radius * u_planet_radius;
}
