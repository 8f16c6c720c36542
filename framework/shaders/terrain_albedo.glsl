// A deterministic procedural planet: oceans, continents and polar ice.
//
// A smooth function of the unit surface normal (a few products of sines), thresholded with
// narrow smoothsteps so the coastlines are sharp yet continuous. The same formula is in
// framework/reference.py; keep the two identical.
//
// TERRAIN_DETAIL (the instructor's window only; the graded programs and the reference leave it
// out) adds land texture down to a few metres: octaves of value noise on n, each faded out
// where its cell is under two pixels, so that no octave finer than the pixel grid aliases.

#ifdef TERRAIN_DETAIL
// The coarsest octave's cells per unit of n (a cell of 0.078 world units, 50 km on the real Earth;
// at the centre of from_space at 640x480 it spans 2.5 pixels, just fading in) and the count: the
// finest, 128 * 2^12 cells per unit of n, is 4 pixels wide at 640x480 straight down from 0.002
// world units, the window's lowest preset. float32 n resolves 6e-8 of a unit, 0.03 of its cell.
const float DETAIL_BASE_CELLS = 128.0;
const int DETAIL_OCTAVES = 13;
const float DETAIL_AMPLITUDE = 0.16;    // each octave's weight on the albedo: +-16% at most

// A value in [0, 1] for a lattice point, from an integer hash of its coordinates.
float lattice_value(ivec3 cell) {
    uvec3 v = uvec3(cell) * uvec3(1597334673u, 3812015801u, 2798796415u);
    uint h = (v.x ^ v.y ^ v.z) * 1597334677u;
    h ^= h >> 16u;
    h *= 2246822519u;
    h ^= h >> 13u;
    return float(h >> 8u) * (1.0 / 16777215.0);
}

// Value noise in [-1, 1]: the lattice values around x blended with C1 smoothsteps.
float value_noise(vec3 x) {
    vec3 floor_x = floor(x);
    vec3 s = x - floor_x;
    s = s * s * (3.0 - 2.0 * s);
    ivec3 c = ivec3(floor_x);
    float near_y = mix(mix(lattice_value(c), lattice_value(c + ivec3(1, 0, 0)), s.x),
                       mix(lattice_value(c + ivec3(0, 1, 0)), lattice_value(c + ivec3(1, 1, 0)), s.x), s.y);
    float far_y = mix(mix(lattice_value(c + ivec3(0, 0, 1)), lattice_value(c + ivec3(1, 0, 1)), s.x),
                      mix(lattice_value(c + ivec3(0, 1, 1)), lattice_value(c + ivec3(1, 1, 1)), s.x), s.y);
    return 2.0 * mix(near_y, far_y, s.z) - 1.0;
}

// The albedo's relative change at n from the octaves the pixel resolves. The pixel's footprint
// on the unit sphere is the larger of n's changes to the next pixel across and up (dFdx, dFdy:
// grazing views stretch it); an octave counts in full where its cell spans 4 pixels or more,
// not at all under 2 (its filtered value there is its mean, 0). A pixel whose neighbours see
// another surface or none gets a wide footprint, so detail only ever fades at edges.
float terrain_detail(vec3 n) {
    float footprint = max(length(dFdx(n)), length(dFdy(n)));
    float detail = 0.0;
    float cells = DETAIL_BASE_CELLS;
    for (int octave = 0; octave < DETAIL_OCTAVES; ++octave) {
        float weight = clamp(0.5 / (cells * footprint) - 1.0, 0.0, 1.0);
        if (weight <= 0.0) break;       // the finer octaves are narrower still
        detail += weight * value_noise(n * cells);
        cells *= 2.0;
    }
    return DETAIL_AMPLITUDE * detail;
}
#endif

vec3 terrain_albedo(vec3 n) {
    float f = 0.55 * sin(3.1 * n.x + 1.7) * sin(2.3 * n.y + 0.4) * sin(2.9 * n.z + 2.2)
            + 0.30 * sin(5.3 * n.x - 4.1 * n.z + 0.9) * sin(4.7 * n.y + 1.3)
            + 0.15 * sin(9.7 * n.y + 8.3 * n.z + 2.8) * sin(11.3 * n.x + 0.3);
    float land = smoothstep(0.02, 0.10, f);
    float ice = smoothstep(0.72, 0.82, abs(n.y) + 0.08 * f);
    const vec3 ocean = vec3(0.02, 0.05, 0.12);
    const vec3 ground = vec3(0.20, 0.17, 0.09);
    const vec3 snow = vec3(0.80, 0.82, 0.86);
#ifdef TERRAIN_DETAIL
    float detail = terrain_detail(n);       // on land and ice: the sea stays smooth
    return mix(mix(ocean, ground * clamp(1.0 + detail, 0.2, 1.8), land), snow * clamp(1.0 + 0.3 * detail, 0.5, 1.2), ice);
#else
    return mix(mix(ocean, ground, land), snow, ice);
#endif
}
