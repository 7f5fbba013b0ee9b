// Student t quantiles for confidence intervals, computed from the regularized
// incomplete beta function (no statistics library is a dependency).
//
// For nu degrees of freedom and t >= 0 the t distribution function is
//   F(t; nu) = 1 - I_x(nu/2, 1/2) / 2,   x = nu / (nu + t^2),
// where I_x(a, b) is the regularized incomplete beta function. I_x is
// evaluated with the continued fraction of Numerical Recipes §6.4 (modified
// Lentz), using the symmetry I_x(a, b) = 1 - I_{1-x}(b, a) where the fraction
// converges slowly, and the prefactor x^a (1-x)^b / (a B(a, b)) through
// std::lgamma. The quantile inverts F by safeguarded Newton steps (bisection
// whenever a step leaves the bracket), to a relative tolerance of ~1e-13.
// Accuracy is checked against printed table values in tests/fit.
#pragma once

namespace impactfit::fit {

// I_x(a, b) for a, b > 0 and 0 <= x <= 1. Throws InputError outside.
double RegularizedIncompleteBeta(double a, double b, double x);

// F(t; nu), nu > 0 (non-integer allowed).
double StudentTCdf(double t, double nu);

// The p-quantile t with F(t; nu) = p, 0 < p < 1, nu > 0. Throws InputError
// outside those ranges. StudentTQuantile(0.975, nu) is the 95 % two-sided
// interval's multiplier.
double StudentTQuantile(double p, double nu);

}  // namespace impactfit::fit
