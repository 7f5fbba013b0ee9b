#include "impactfit/fit/synthetic_features.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

namespace impactfit::fit {
namespace {

Measured Noisy(double value, const NoiseLevel& noise, bool report, std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const double sigma = noise.absolute + noise.relative * std::fabs(value);
  Measured m;
  m.value = value + sigma * normal(*rng);
  m.std_error = report && sigma > 0 ? sigma : std::numeric_limits<double>::quiet_NaN();
  m.quality = Quality::kGood;
  m.note = "synthetic";
  return m;
}

Measured Missing(const std::string& why) {
  Measured m;
  m.quality = Quality::kMissing;
  m.note = why;
  return m;
}

}  // namespace

std::vector<CaseFeatures> SyntheticFeatures(const std::vector<ImpactCase>& cases,
                                            const CoefficientSet& coefficients,
                                            const SyntheticFeatureOptions& options) {
  std::mt19937_64 rng(options.seed);
  MaterialConstants material = coefficients.material;
  if (options.u_m_m_per_s > 0) material.u_m_m_per_s = options.u_m_m_per_s;
  std::vector<CaseFeatures> out;
  out.reserve(cases.size());
  int k = 0;
  for (const ImpactCase& c : cases) {
    CaseFeatures f;
    char id[16];
    std::snprintf(id, sizeof id, "S%03d", ++k);
    f.id = id;
    f.source = "synthetic";
    f.impact = c;
    f.u_m_m_per_s = material.u_m_m_per_s;
    f.at_rest = true;
    // The set's form of Eq. 17 (b's meaning). Where the per-t_bar form is
    // undefined (alpha0 = 90) only b is: the other terms are the exponential
    // form's, which are the same.
    LoadingTerms<double> t;
    TermsStatus status =
        ComputeTerms(c, coefficients.data(), material, coefficients.contact_height_shape, &t);
    const bool no_b = status == TermsStatus::kTBarZero;
    if (no_b) status = ComputeTerms(c, coefficients.data(), material, ContactHeightShape::kExponential, &t);
    const bool report = options.report_std_errors;
    // Draw every feature in a fixed order whatever the status, so that the
    // noise of one case does not depend on another case's status.
    const Measured h = Noisy(t.h_res_star, options.h_res_star, report, &rng);
    const Measured kr = Noisy(t.k_res_star, options.k_res_star, report, &rng);
    const Measured cn = Noisy(t.c_n, options.tp_over_tbar, report, &rng);
    const Measured b = Noisy(t.b, options.b, report, &rng);
    const Measured ur = Noisy(t.u_r_m_per_s, options.u_r, report, &rng);
    const Measured c1 = Noisy(t.c1, options.c1, report, &rng);
    const Measured c2 = Noisy(t.c2, options.c2, report, &rng);
    if (status != TermsStatus::kOk) {
      const std::string why = "laws undefined for this case";
      f.h_res_star = f.k_res_star = f.tp_over_tbar = f.b = f.u_r_m_per_s = f.c1 = f.c2 = Missing(why);
    } else {
      f.h_res_star = h;
      f.k_res_star = kr;
      f.tp_over_tbar = c.alpha0_deg >= 90.0 ? Missing("alpha0 = 90: t_bar = 0") : cn;
      f.b = no_b ? Missing("alpha0 = 90: t_bar = 0, b per unit t_bar undefined") : b;
      f.u_r_m_per_s = ur;
      f.c1 = c1;
      f.c2 = c2;
    }
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace impactfit::fit
