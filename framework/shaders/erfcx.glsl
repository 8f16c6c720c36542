// The scaled complementary error function, for closed forms of Gaussian integrals.

// erfcx(y) = exp(y^2) erfc(y) = (2 / sqrt(pi)) integral_0^inf exp(-s^2 - 2 y s) ds, for y >= 0,
// as t exp(P(t)), t = 1 / (1 + y / 2), with the polynomial P of Numerical Recipes' erfcc
// (fractional error below 1.2e-7). erfcx(0) = 1, and erfcx(y) ~ 1 / (sqrt(pi) y) for large
// y; at y = +inf it returns 0.
float erfcx(float y) {
    float t = 1.0 / (1.0 + 0.5 * y);
    float p = -1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418
            + t * (-0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587
            + t * (-0.82215223 + t * 0.17087277))))))));
    return t * exp(p);
}
