// A correct camera that declares a uniform the scene test's stand-in program declares after it.
uniform sampler2D u_record_segment;

// Assignment 1: the camera.
//
// One primary ray per pixel, from the eye through the pixel's centre on an image plane one
// unit in front of the eye (a pinhole camera).

// Unit world-space direction of the primary ray through the pixel at `pixel`.
//   pixel        position in the image, as gl_FragCoord.xy gives it: pixel centres at +0.5,
//                origin at the BOTTOM-left corner
//   resolution   image width and height in pixels (aspect = width / height)
//   forward      unit view direction; up: the camera's up, not necessarily orthogonal to it
//   fov_y        vertical field of view in DEGREES
// With right = normalize(forward x up) and true_up = right x forward, and the pixel in
// normalised device coordinates ndc in [-1, 1]^2:
//   dir = normalize(forward + ndc.x * aspect * tan(fov_y / 2) * right
//                           + ndc.y * tan(fov_y / 2) * true_up)
vec3 camera_ray(vec2 pixel, vec2 resolution, vec3 forward, vec3 up, float fov_y) {
    vec2 ndc = 2.0 * pixel / resolution - 1.0;
    float tan_half_fov = tan(radians(fov_y) * 0.5);
    float aspect = resolution.x / resolution.y;
    vec3 right = normalize(cross(forward, up));
    vec3 true_up = cross(right, forward);
    return normalize(forward + ndc.x * aspect * tan_half_fov * right
                             + ndc.y * tan_half_fov * true_up);
}
