// The optical-depth lookup table built by lut_build.frag.
//
// Texel (i, j) holds D(h, mu): the optical depth (units of T) from a point at altitude h
// along a ray whose cosine with the local vertical is mu, to the top of the atmosphere.
// h = i / (width - 1) in [0, 1], mu = 2 j / (height - 1) - 1 in [-1, 1].
// For rays that would cross the planet the table holds a continuation through it (density
// capped at its sea-level value) that keeps the table smooth across the horizon; such
// entries are not physical optical depths and must not be used.

uniform sampler2D u_optical_depth_table;

// D(h, mu) by bilinear interpolation between texel centres.
float optical_depth_table(float h, float mu) {
    vec2 size = vec2(textureSize(u_optical_depth_table, 0));
    vec2 coordinate = clamp(vec2(h, 0.5 * mu + 0.5), 0.0, 1.0);
    return texture(u_optical_depth_table, (coordinate * (size - 1.0) + 0.5) / size).r;
}
