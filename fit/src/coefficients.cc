#include "impactfit/fit/coefficients.h"

#include <cmath>
#include <cstdio>

namespace impactfit::fit {

const std::array<CoefficientInfo, kNumCoefficients>& CoefficientTable() {
  static const std::array<CoefficientInfo, kNumCoefficients> table = {{
      {Coef::kA1Slope, "a1_slope", "a1", "Eq. 14", "1/deg"},
      {Coef::kA1Intercept, "a1_intercept", "a1", "Eq. 14", "-"},
      {Coef::kKresBreak, "kres_break", "kres", "Eq. 15", "-"},
      {Coef::kKresExponent, "kres_exponent", "kres", "Eq. 15", "-"},
      {Coef::kCnSlope, "cn_slope", "cn", "Eq. 16", "-"},
      {Coef::kCnIntercept, "cn_intercept", "cn", "Eq. 16", "-"},
      {Coef::kBDecay, "b_decay", "b", "Eq. 18", "-"},
      {Coef::kA2Quad, "a2_quad", "b", "Eq. 19", "1/deg^2"},
      {Coef::kA2Lin, "a2_lin", "b", "Eq. 19", "1/deg"},
      {Coef::kA2Const, "a2_const", "b", "Eq. 19", "-"},
      {Coef::kUrCoeff, "ur_coeff", "ur", "Eq. 20", "-"},
      {Coef::kUrExponent, "ur_exponent", "ur", "Eq. 20", "-"},
      {Coef::kC1Amp, "c1_amp", "c1", "Eq. 21", "-"},
      {Coef::kA3Slope, "a3_slope", "c1", "Eq. 22", "1/deg"},
      {Coef::kA3Intercept, "a3_intercept", "c1", "Eq. 22", "-"},
      {Coef::kC2Slope, "c2_slope", "c2", "Eq. 23", "-"},
      {Coef::kA4Slope, "a4_slope", "c2", "Eq. 24", "1/deg"},
      {Coef::kA4Intercept, "a4_intercept", "c2", "Eq. 24", "-"},
  }};
  return table;
}

std::optional<Coef> CoefficientByName(std::string_view name) {
  for (const auto& info : CoefficientTable()) {
    if (info.name == name) return info.id;
  }
  return std::nullopt;
}

std::vector<std::string> ValidateMaterialConstants(const MaterialConstants& m) {
  auto num = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", x);
    return std::string(b);
  };
  std::vector<std::string> v;
  if (!(std::isfinite(m.k_p) && m.k_p > 1.0 && m.k_p <= 100.0))
    v.push_back("k_p = " + num(m.k_p) + "; must be in (1, 100] (passive thrust coefficient)");
  if (!(std::isfinite(m.n_cr) && m.n_cr > 0.0 && m.n_cr < 1.0))
    v.push_back("n_cr = " + num(m.n_cr) + "; must be in (0, 1) (critical-state porosity)");
  if (!(std::isfinite(m.u_m_m_per_s) && m.u_m_m_per_s > 0.0 && m.u_m_m_per_s <= 10000.0))
    v.push_back("u_m = " + num(m.u_m_m_per_s) +
                "; must be in (0, 10000] (compression-wave velocity, m/s)");
  return v;
}

const std::array<std::string_view, 7>& LawNames() {
  static const std::array<std::string_view, 7> laws = {"a1", "kres", "cn", "b",
                                                       "ur", "c1", "c2"};
  return laws;
}

double MaterialConstants::UmAt(double n0) const {
  if (u_m_by_n0.empty()) return u_m_m_per_s;
  if (n0 <= u_m_by_n0.front().first) return u_m_by_n0.front().second;
  if (n0 >= u_m_by_n0.back().first) return u_m_by_n0.back().second;
  for (std::size_t i = 1; i < u_m_by_n0.size(); ++i) {
    const auto& [x1, y1] = u_m_by_n0[i];
    if (n0 == x1) return y1;  // a node exactly (no rounding of the interpolation)
    if (n0 < x1) {
      const auto& [x0, y0] = u_m_by_n0[i - 1];
      return y0 + (y1 - y0) * (n0 - x0) / (x1 - x0);
    }
  }
  return u_m_by_n0.back().second;
}

std::string_view ContactHeightShapeName(ContactHeightShape shape) {
  switch (shape) {
    case ContactHeightShape::kExponential:
      return "exponential";
    case ContactHeightShape::kHyperbolic:
      return "hyperbolic";
    case ContactHeightShape::kPerTBar:
      return "tbar";
  }
  return "exponential";
}

std::optional<ContactHeightShape> ContactHeightShapeByName(std::string_view name) {
  for (const auto shape : {ContactHeightShape::kExponential, ContactHeightShape::kHyperbolic,
                           ContactHeightShape::kPerTBar})
    if (name == ContactHeightShapeName(shape)) return shape;
  return std::nullopt;
}

}  // namespace impactfit::fit
