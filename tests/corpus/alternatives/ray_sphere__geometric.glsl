// Alternative correct solution: the geometric construction (closest approach, half chord)
// Assignment 2: ray-sphere intersection.
//
// Both distances t0 <= t1 at which the ray origin + t dir (dir a unit vector) meets the sphere
// of radius `radius` centred at the origin: the roots of |origin + t dir|^2 = radius^2.
// Either may be negative (behind the origin; t0 < 0 < t1 when the origin is inside).
// A ray that misses returns vec2(-1.0).
//
// Numerically stable for the cases this course meets: a camera 10^4 planet radii away
// (b^2 - c cancels catastrophically there, so the discriminant is taken from the distance
// of the line to the centre instead), tangent rays, and an origin on or inside the sphere
// (the smaller root comes from c / q, never from a difference of nearly equal numbers).
vec2 ray_sphere(vec3 origin, vec3 dir, float radius) {
    // BEGIN SOLUTION
    // TODO: solve t^2 + 2 b t + c = 0 with b = dot(origin, dir), c = |origin|^2 - radius^2
    //       without cancellation; return vec2(-1.0) on a miss.
    // stub: return vec2(-1.0);
    float b = dot(origin, dir);
    vec3 closest = origin - b * dir;              // the line's closest point to the centre
    float discriminant = radius * radius - dot(closest, closest);
    if (discriminant < 0.0) {
        return vec2(-1.0);
    }
    float closest_approach = -b;
    float half_chord = sqrt(discriminant);
    return vec2(closest_approach - half_chord, closest_approach + half_chord);
    // END SOLUTION
}
