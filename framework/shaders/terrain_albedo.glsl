// A deterministic procedural planet: oceans, continents and polar ice.
//
// A smooth function of the unit surface normal (a few products of sines), thresholded with
// narrow smoothsteps so the coastlines are sharp yet continuous. The same formula is in
// framework/reference.py; keep the two identical.

vec3 terrain_albedo(vec3 n) {
    float f = 0.55 * sin(3.1 * n.x + 1.7) * sin(2.3 * n.y + 0.4) * sin(2.9 * n.z + 2.2)
            + 0.30 * sin(5.3 * n.x - 4.1 * n.z + 0.9) * sin(4.7 * n.y + 1.3)
            + 0.15 * sin(9.7 * n.y + 8.3 * n.z + 2.8) * sin(11.3 * n.x + 0.3);
    float land = smoothstep(0.02, 0.10, f);
    float ice = smoothstep(0.72, 0.82, abs(n.y) + 0.08 * f);
    const vec3 ocean = vec3(0.02, 0.05, 0.12);
    const vec3 ground = vec3(0.20, 0.17, 0.09);
    const vec3 snow = vec3(0.80, 0.82, 0.86);
    return mix(mix(ocean, ground, land), snow, ice);
}
