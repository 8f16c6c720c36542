// Each macro doubles the one before: D21 is 2^21 copies of D0.
#define D0 forward
#define D1 D0 D0
#define D2 D1 D1
#define D3 D2 D2
#define D4 D3 D3
#define D5 D4 D4
#define D6 D5 D5
#define D7 D6 D6
#define D8 D7 D7
#define D9 D8 D8
#define D10 D9 D9
#define D11 D10 D10
#define D12 D11 D11
#define D13 D12 D12
#define D14 D13 D13
#define D15 D14 D14
#define D16 D15 D15
#define D17 D16 D16
#define D18 D17 D17
#define D19 D18 D18
#define D20 D19 D19
#define D21 D20 D20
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
    // TODO: build the camera basis, map the pixel to [-1, 1]^2 and return the unit direction.
    return normalize(D21);
}
