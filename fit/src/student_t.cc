#include "impactfit/fit/student_t.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "impactfit/core/error.h"

namespace impactfit::fit {
namespace {

std::string Num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Continued fraction for I_x(a, b) (Numerical Recipes §6.4, modified Lentz).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr int kMaxIterations = 10000;
  constexpr double kEpsilon = 1e-16;
  constexpr double kTiny = 1e-300;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= kMaxIterations; ++m) {
    const double md = m;
    const double m2 = 2.0 * md;
    double aa = md * (b - md) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + md) * (qab + md) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEpsilon) break;
  }
  return h;
}

}  // namespace

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !std::isfinite(a) || !std::isfinite(b))
    throw InputError("incomplete beta: a = " + Num(a) + ", b = " + Num(b) +
                     "; must be finite and > 0");
  if (!(x >= 0.0 && x <= 1.0))
    throw InputError("incomplete beta: x = " + Num(x) + "; must be in [0, 1]");
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  const double log_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                           a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * BetaContinuedFraction(a, b, x) / a;
  return 1.0 - front * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

double StudentTCdf(double t, double nu) {
  if (!(nu > 0.0) || !std::isfinite(nu))
    throw InputError("Student t: degrees of freedom = " + Num(nu) + "; must be finite and > 0");
  if (std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double x = nu / (nu + t * t);
  const double tail = 0.5 * RegularizedIncompleteBeta(0.5 * nu, 0.5, x);
  return t >= 0.0 ? 1.0 - tail : tail;
}

double StudentTQuantile(double p, double nu) {
  if (!(nu > 0.0) || !std::isfinite(nu))
    throw InputError("Student t: degrees of freedom = " + Num(nu) + "; must be finite and > 0");
  if (!(p > 0.0 && p < 1.0))
    throw InputError("Student t: probability = " + Num(p) + "; must be in (0, 1)");
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -StudentTQuantile(1.0 - p, nu);
  // Upper tail: find t > 0 with 1 - F(t) = q, working on the tail to keep
  // relative accuracy for p close to 1.
  const double q = 1.0 - p;
  const auto tail = [nu](double t) { return 0.5 * RegularizedIncompleteBeta(0.5 * nu, 0.5, nu / (nu + t * t)); };
  double lo = 0.0, hi = 1.0;
  while (tail(hi) > q) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e300) return hi;
  }
  double t = 0.5 * (lo + hi);
  const double log_norm = std::lgamma(0.5 * (nu + 1.0)) - std::lgamma(0.5 * nu) -
                          0.5 * std::log(nu * std::numbers::pi);
  for (int it = 0; it < 200; ++it) {
    const double g = tail(t) - q;  // decreasing in t
    if (g > 0) lo = t; else hi = t;
    // d tail/dt = -density(t)
    const double density = std::exp(log_norm - 0.5 * (nu + 1.0) * std::log1p(t * t / nu));
    double next = t + g / density;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::fabs(next - t) <= 1e-14 * std::fabs(t) || hi - lo <= 1e-14 * hi) return next;
    t = next;
  }
  return t;
}

}  // namespace impactfit::fit
