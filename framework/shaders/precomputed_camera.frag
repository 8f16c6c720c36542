#version 330 core
// The precomputed table's slice at the camera (precomputed_table.glsl, camera_table), drawn every
// frame for a camera inside the atmosphere: texel (nu slice, mu texel) holds J and D at
// r = |eye| and mu_s = the sun's cosine with the camera's vertical, read from the full table at
// the texel centres of its own nu and mu axes. A ray from the camera has that r and mu_s, so
// the slice's bilinear read per pixel is the full table's interpolation in all four
// coordinates, with one read instead of two.
#include "atmosphere.glsl"
#include "precomputed_table.glsl"

layout(location = 0) out vec4 slice_value;

void main() {
    float r = length(u_eye);
    float u_r = unit_to_texel(clamp(distance_to_horizon(r) / horizon_length(), 0.0, 1.0),
                              float(u_table_r_size));
    float u_mu_s = table_mu_s_coordinate(dot(u_eye, u_sun_dir) / r);
    float nu_slice = floor(gl_FragCoord.x);
    float u_mu = gl_FragCoord.y / float(u_table_mu_size);
    slice_value = texture(u_scattering_table,
                          vec3((nu_slice + u_mu_s) / float(u_table_nu_size), u_mu, u_r));
}
