// An n-point rule on [0, 1] for smooth integrands, shared by the framework's methods and builders.

// Node i (0 <= i < n) of an n-point rule on [0, 1] whose weights are all 1 / n: composite
// two-point Gauss-Legendre on n / 2 panels of width 2 / n (nodes at the panel centre
// +- 1 / (n sqrt 3), exact for cubics), and the midpoint of a last panel of width 1 / n when n
// is odd. The error falls as 1 / n^4 for a smooth integrand, against 1 / n^2 for the midpoint
// rule, at the same cost per node.
float quadrature_node(int i, int n) {
    if (i == n - 1 && n % 2 == 1) {
        return (float(n) - 0.5) / float(n);
    }
    float centre = float(2 * (i / 2) + 1) / float(n);
    float offset = 0.57735026918962576 / float(n);      // 1 / sqrt 3, half a panel
    return i % 2 == 0 ? centre - offset : centre + offset;
}
