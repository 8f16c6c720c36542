// The sunlit parts of a view segment as quadrature pieces: given the shadowed part of the
// segment, n nodes of one rule (quadrature.glsl) shared between the part before the shadow and
// the part after it, so that no panel straddles the shadow's edge, where the integrand jumps
// and a rule across it loses an order of convergence.
#include "quadrature.glsl"

// The lit pieces [first.x, first.y] and [second.x, second.y], distances from the segment's
// start t_start along the ray, and how many of the n nodes the first one gets: in proportion
// to its length, at least one for a piece that is not empty (for n >= 2; a single node goes
// to the first piece that is not empty).
struct LitPieces {
    float t_start;
    vec2 first;
    vec2 second;
    int first_nodes;
    int nodes;
};

// The pieces of the segment t_start + [0, length_] around its shadowed part shadow = [s_in,
// s_out] (0 <= s_in <= s_out <= length_; an empty shadow is (length_, length_)).
LitPieces lit_pieces(float t_start, float length_, vec2 shadow, int n) {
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
