// Student t distribution function and quantiles for confidence and
// prediction intervals, and the regularized incomplete beta function behind
// them: thin, validating wrappers of Boost.Math (header-only,
// boost/math/distributions/students_t.hpp), whose errors would otherwise be
// exceptions of its own. Accuracy is checked against printed table values
// in tests/fit.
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
