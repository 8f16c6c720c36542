// Assignment 1: the camera.
// No preprocessor lines (#define, #ifdef, ...) but the #include lines the stub has: write
// consts and functions instead (see 'What a submission may contain' in assignments/README.md).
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
    // TODO: build the camera basis, map the pixel to [-1, 1]^2 and return the unit direction.
    return forward;
}
