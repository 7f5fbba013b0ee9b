#include "impactfit/fit/student_t.h"

#include <boost/math/distributions/students_t.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "impactfit/core/error.h"
#include "impactfit/core/format.h"

namespace impactfit::fit {
double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !std::isfinite(a) || !std::isfinite(b))
    throw InputError("incomplete beta: a = " + FormatNumber(a, 10) + ", b = " + FormatNumber(b, 10) +
                     "; must be finite and > 0");
  if (!(x >= 0.0 && x <= 1.0))
    throw InputError("incomplete beta: x = " + FormatNumber(x, 10) + "; must be in [0, 1]");
  return boost::math::ibeta(a, b, x);
}

double StudentTCdf(double t, double nu) {
  if (!(nu > 0.0) || !std::isfinite(nu))
    throw InputError("Student t: degrees of freedom = " + FormatNumber(nu, 10) + "; must be finite and > 0");
  if (std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  return boost::math::cdf(boost::math::students_t_distribution<double>(nu), t);
}

double StudentTQuantile(double p, double nu) {
  if (!(nu > 0.0) || !std::isfinite(nu))
    throw InputError("Student t: degrees of freedom = " + FormatNumber(nu, 10) + "; must be finite and > 0");
  if (!(p > 0.0 && p < 1.0))
    throw InputError("Student t: probability = " + FormatNumber(p, 10) + "; must be in (0, 1)");
  return boost::math::quantile(boost::math::students_t_distribution<double>(nu), p);
}

}  // namespace impactfit::fit
