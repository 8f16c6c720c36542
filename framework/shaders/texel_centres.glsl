// A table coordinate x in [0, 1] onto the texel centres of an axis of n texels, and back, so
// that a table's first and last texels sit exactly on the ends of the range it covers.

float unit_to_texel(float x, float n) {
    return 0.5 / n + x * (1.0 - 1.0 / n);
}

float texel_to_unit(float u, float n) {
    return (u - 0.5 / n) / (1.0 - 1.0 / n);
}
