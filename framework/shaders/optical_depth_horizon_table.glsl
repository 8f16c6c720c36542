// The horizon-aware optical-depth table built by lut_build_horizon.frag.
//
// The table of optical_depth_table.glsl spaces mu uniformly, so its texels straddle the
// tangent to the planet, where D(h, mu) turns from a path in the air into a continuation
// through the ground: interpolating across it is worst just where the sky is brightest.
// This one is parameterised as Bruneton's transmittance table (2017, after Yusov): for a
// point at radius r, with rho = sqrt(r^2 - Ri^2) the distance to the horizon and
// H = sqrt(Ro^2 - Ri^2) its largest value,
//   x_r  = rho / H,
//   x_mu = (d - d_min) / (d_max - d_min),  d the distance to the top along the ray,
//          d_min = Ro - r (straight up), d_max = rho + H (along the tangent to the planet),
// so only rays that stay in the air are stored, and the tangent is the table's last row.
// A texel holds D / rho(h), the optical depth over the density where the ray starts (the
// quantity O'Neil's scale() approximates): it varies far less with altitude than D does.
// Texel centres lie on x = 0 and x = 1 exactly (coordinate (x (size - 1) + 0.5) / size).

uniform sampler2D u_optical_depth_table;

// rho = sqrt(r^2 - Ri^2), written as a product so that it does not cancel near the ground.
float horizon_distance(float r) {
    return sqrt(max((r - u_planet_radius) * (r + u_planet_radius), 0.0));
}

// The distance from radius r to the top of the atmosphere along a ray with cosine mu to the
// vertical: the positive root of d^2 + 2 r mu d + r^2 - Ro^2 = 0.
float distance_to_top(float r, float mu) {
    float discriminant = (u_atmosphere_radius - r) * (u_atmosphere_radius + r) + r * r * mu * mu;
    return max(-r * mu + sqrt(max(discriminant, 0.0)), 0.0);
}

// (x_r, x_mu) in [0, 1]^2 of a point at radius r and a ray with cosine mu; a ray below the
// tangent is taken along the tangent.
vec2 horizon_table_coordinate(float r, float mu) {
    float top = horizon_distance(u_atmosphere_radius);
    float rho = horizon_distance(r);
    float d_min = u_atmosphere_radius - r;
    float d_max = rho + top;
    float x_mu = d_max > d_min ? (distance_to_top(r, mu) - d_min) / (d_max - d_min) : 0.0;
    return clamp(vec2(rho / top, x_mu), 0.0, 1.0);
}

// D(p -> top) along the unit vector dir, from the table (units of T).
float optical_depth_horizon(vec3 p, vec3 dir) {
    float r = length(p);
    vec2 size = vec2(textureSize(u_optical_depth_table, 0));
    vec2 coordinate = horizon_table_coordinate(r, dot(p, dir) / r);
    float over_density = texture(u_optical_depth_table, (coordinate * (size - 1.0) + 0.5) / size).r;
    return exp(-max(altitude(p), 0.0) / u_scale_height) * over_density;
}
