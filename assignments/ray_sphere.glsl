// Assignment 2: ray-sphere intersection.
// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write
// consts and functions instead (see 'What a submission may contain' in assignments/README.md).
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
    // TODO: solve t^2 + 2 b t + c = 0 with b = dot(origin, dir), c = |origin|^2 - radius^2
    //       without cancellation; return vec2(-1.0) on a miss.
    return vec2(-1.0);
}
