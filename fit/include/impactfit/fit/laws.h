// The seven empirical laws of the impact loading function, as tiny scalar
// templates (double or ceres::Jet) with their coefficients passed explicitly,
// so that the law fits, the global fit and the prediction share one
// implementation. Paper: Acta Geotechnica (2021), doi:10.1007/s11440-021-01337-z,
// Appendices A-C. alpha0 is in degrees in every law, as in the paper.
#pragma once

#include <cmath>

namespace impactfit::fit {

// Eq. 14: a1 = a1_slope*alpha0 + a1_intercept; Eq. 13: h_res*^2 = Fr0^2 + a1.
// Returns h_res*^2, which may be <= 0 (the law is then undefined; callers check).
template <typename T>
T HresStarSquared(double fr0, double alpha0_deg, const T& a1_slope, const T& a1_intercept) {
  return fr0 * fr0 + (a1_slope * alpha0_deg + a1_intercept);
}

// Eq. 15: the thrust coefficient k_res*(Fr0), piecewise with breakpoints at
// kres_break (0.41 published) and at 1. Continuous at both breakpoints for any
// coefficient values: (k_p/break)*break = k_p, and 1 + (k_p - 1)*1^e = k_p.
template <typename T>
T KresStar(double fr0, double k_p, const T& kres_break, const T& kres_exponent) {
  using std::pow;
  if (fr0 < kres_break) return (k_p / kres_break) * fr0;
  if (fr0 <= 1.0) return T(k_p);
  return 1.0 + (k_p - 1.0) * pow(fr0, kres_exponent);
}

// Eq. 16: c_n = cn_slope*Psi0 + cn_intercept, Psi0 = n0 - n_cr.
template <typename T>
T Cn(double psi0, const T& cn_slope, const T& cn_intercept) {
  return cn_slope * psi0 + cn_intercept;
}

// Eqs. 18-19: b = a2*exp(b_decay*Fr0), a2 = a2_quad*alpha0^2 + a2_lin*alpha0 + a2_const.
template <typename T>
T GrowthRateB(double fr0, double alpha0_deg, const T& b_decay, const T& a2_quad,
              const T& a2_lin, const T& a2_const) {
  using std::exp;
  const T a2 = (a2_quad * alpha0_deg + a2_lin) * alpha0_deg + a2_const;
  return a2 * exp(b_decay * fr0);
}

// Eq. 20: rarefaction-wave velocity u_r = ur_coeff*u_m*Fr0^ur_exponent [m/s].
template <typename T>
T RarefactionVelocity(double fr0, double u_m_m_per_s, const T& ur_coeff, const T& ur_exponent) {
  using std::pow;
  return ur_coeff * u_m_m_per_s * pow(fr0, ur_exponent);
}

// Eqs. 21-22: c1 = c1_amp*exp(-Fr0) + a3, a3 = a3_slope*alpha0 + a3_intercept.
template <typename T>
T DecayShapeC1(double fr0, double alpha0_deg, const T& c1_amp, const T& a3_slope,
               const T& a3_intercept) {
  return c1_amp * std::exp(-fr0) + (a3_slope * alpha0_deg + a3_intercept);
}

// Eqs. 23-24: c2 = c2_slope*Fr0 + a4, a4 = a4_slope*alpha0 + a4_intercept.
template <typename T>
T DecaySpeedC2(double fr0, double alpha0_deg, const T& c2_slope, const T& a4_slope,
               const T& a4_intercept) {
  return c2_slope * fr0 + (a4_slope * alpha0_deg + a4_intercept);
}

}  // namespace impactfit::fit
