// The planet's shadow on a view segment, in closed form, and a quadrature over its lit parts.
//
// A point P gets no sunlight iff its sun ray meets the planet: P.s < 0 (night side) and
// |P - (P.s) s| < Ri (inside the cylinder of radius Ri about the sun axis), s the unit vector
// towards the sun (sun_blocked in geometry.glsl). Both sets are convex, so a line meets their
// intersection in one interval: the cylinder from a quadratic, the half-space from a linear
// condition on the distance along the line (framework/reference.py, shadow_interval).
// Splitting the view segment there keeps the quadrature off the shadow's edge, where the
// integrand jumps and a rule that straddles it loses an order of convergence.
#include "geometry.glsl"
#include "scattering_slow.glsl"             // phase(), density()
#include "quadrature.glsl"

// The shadowed part [s_in, s_out] of the segment origin + s dir, 0 <= s <= length (dir a unit
// vector), with 0 <= s_in <= s_out <= length; an empty shadow is (length, length).
vec2 shadow_interval(vec3 origin, vec3 dir, float length_, vec3 sun_dir) {
    float o_sun = dot(origin, sun_dir);
    float d_sun = dot(dir, sun_dir);
    vec3 o_across = origin - o_sun * sun_dir;            // components across the sun axis
    vec3 d_across = dir - d_sun * sun_dir;
    float speed = length(d_across);                      // how fast the line moves across it
    float radius2 = u_planet_radius * u_planet_radius;
    // Cylinder |o_across + s d_across| < Ri: an interval of s, all or nothing when speed = 0.
    float cyl_in = 1e30;
    float cyl_out = -1e30;
    if (speed > 0.0) {
        vec3 across_unit = d_across / speed;
        float b = dot(o_across, across_unit);
        vec3 closest = o_across - b * across_unit;
        if (dot(closest, closest) < radius2) {
            vec2 roots = ray_sphere(o_across, across_unit, u_planet_radius);
            cyl_in = roots.x / speed;
            cyl_out = roots.y / speed;
        }
    } else if (dot(o_across, o_across) < radius2) {
        cyl_in = -1e30;
        cyl_out = 1e30;
    }
    // Night half-space o_sun + s d_sun < 0.
    float crossing = -o_sun / (d_sun != 0.0 ? d_sun : 1.0);
    float half_in = d_sun < 0.0 ? crossing : -1e30;
    float half_out = d_sun > 0.0 ? crossing : (d_sun == 0.0 && o_sun >= 0.0 ? -1e30 : 1e30);
    float s_in = clamp(max(cyl_in, half_in), 0.0, length_);
    float s_out = clamp(min(cyl_out, half_out), 0.0, length_);
    return s_in < s_out ? vec2(s_in, s_out) : vec2(length_);
}

// The sunlit parts of a view segment: distances [first.x, first.y] and [second.x, second.y]
// along the ray from its start t_start, and how many of the n quadrature nodes the first one
// gets: in proportion to its length, at least one for a piece that is not empty (for n >= 2;
// a single node goes to the first piece that is not empty). Without
// HAS_SHADOW (framework/programs.py: no point of the view can be in the planet's shadow) the
// shadow is not looked for, and the pieces are those of an empty shadow, bit for bit.
struct LitPieces {
    float t_start;
    vec2 first;
    vec2 second;
    int first_nodes;
    int nodes;
};

LitPieces lit_pieces(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir, int n) {
    float length_ = t_end - t_start;
#ifdef HAS_SHADOW
    vec2 shadow = shadow_interval(eye + t_start * dir, dir, length_, sun_dir);
#else
    vec2 shadow = vec2(length_);
#endif
    LitPieces lit;
    lit.t_start = t_start;
    lit.first = vec2(0.0, shadow.x);
    lit.second = vec2(shadow.y, length_);
    float first = shadow.x;
    float second = length_ - shadow.y;
    float total = first + second;
    int share = total > 0.0 ? int(floor(float(n) * first / total + 0.5)) : n;
    if (second > 0.0 && n > 1) {
        share = min(share, n - 1);
    }
    if (first > 0.0) {
        share = max(share, 1);
    }
    lit.first_nodes = min(share, n);
    lit.nodes = n;
    return lit;
}

// Node i of the lit pieces (0 <= i < lit.nodes): its distance t along the ray (from the ray's
// origin, as t_start) and its weight (world units; the weights sum to the lit length).
vec2 lit_node(LitPieces lit, int i) {
    bool first = i < lit.first_nodes;
    vec2 piece = first ? lit.first : lit.second;
    int n = first ? lit.first_nodes : lit.nodes - lit.first_nodes;
    int k = first ? i : i - lit.first_nodes;
    float width = piece.y - piece.x;
    return vec2(lit.t_start + piece.x + width * quadrature_node(k, n), width / float(n));
}

// ESun [K_R F(theta, 0) + K_M F(theta, g)] times the integral, cos(theta) = sun . (-dir).
vec3 scattered_sunlight(vec3 dir, vec3 sun_dir, vec3 integral) {
    float cos_theta = dot(sun_dir, -dir);
    vec3 scattering = rayleigh_coefficient() * phase(cos_theta, 0.0)
                    + mie_coefficient() * phase(cos_theta, u_mie_g);
    return u_sun_intensity * scattering * integral;
}
