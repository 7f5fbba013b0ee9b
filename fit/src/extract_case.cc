#include "impactfit/fit/extract_case.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "impactfit/core/format.h"

namespace impactfit::fit {
namespace {

// Relative standard error of the model fit's T above which T is doubtful:
// beyond it the value says little; below it the standard error weighs the
// case in the laws.
constexpr double kPeriodMaxRelError = 0.25;

}  // namespace

CaseFeatures ExtractCaseFeatures(const ImpactRecord& record,
                                 const FeatureExtractionOptions& options,
                                 const CaseModelFitOptions& model,
                                 const CoefficientSet* law_start) {
  CaseFeatures f = ExtractFeatures(record, options);
  const ImpactCase& c = record.impact;
  const bool grows = f.h_res_star.usable() && f.h_res_star.value > 1.0;
  std::string missing;
  auto need = [&missing](bool ok, const char* name) {
    if (!ok) missing += (missing.empty() ? "" : ", ") + std::string(name);
  };
  need(f.h_res_star.usable(), "h_res*");
  need(f.f_res_kN_per_m.usable(), "f_res");
  need(!grows || f.growth_rate_per_s.usable(), "growth rate of h(t)");
  // Start T: the post-peak window fit, else the start set's u_r law.
  double t0 = f.period_s.usable() ? f.period_s.value : std::numeric_limits<double>::quiet_NaN();
  // Only T, c1 and c2 of the law terms are used, which do not depend on the
  // form of Eq. 17; where the per-t_bar form is undefined (alpha0 = 90) they
  // are taken from the exponential form's terms.
  LoadingTerms<double> law_terms;
  const auto law_status = [&](ContactHeightShape shape) {
    return ComputeTerms(c, law_start->data(), law_start->material, shape, &law_terms);
  };
  bool have_law = false;
  if (law_start != nullptr) {
    TermsStatus status = law_status(options.contact_height_shape);
    if (status == TermsStatus::kTBarZero) status = law_status(ContactHeightShape::kExponential);
    have_law = status == TermsStatus::kOk;
  }
  if (!std::isfinite(t0) && have_law) t0 = law_terms.period_s;
  need(std::isfinite(t0), "a start for T");
  const auto leave_missing = [&f](const std::string& why) {
    for (Measured* m : {&f.c1, &f.c2, &f.tp_over_tbar}) *m = Measured{};
    f.c1.note = f.c2.note = why;
    f.tp_over_tbar.note = f.impact.alpha0_deg >= 90.0
                              ? "alpha0 = 90 deg: t_bar = 0, t_p* = 0 (excluded from the c_n law)"
                              : why;
  };
  if (!missing.empty()) {
    leave_missing("model fit not possible: " + missing + " missing");
    return f;
  }

  CaseModelInputs in;
  in.impact = c;
  in.u_m_m_per_s = record.u_m_m_per_s;
  in.f_res_kN_per_m = f.f_res_kN_per_m.value;
  in.h_res_star = f.h_res_star.value;
  in.beta_per_s = grows ? f.growth_rate_per_s.value : 0.0;
  CaseModelStart start;
  start.period_s = t0;
  if (have_law) {
    start.c1 = law_terms.c1;
    start.c2 = law_terms.c2;
  }
  const CaseModelFitResult r = FitCaseModel(record.t_s, record.f_kN_per_m, in, start, model);
  if (!r.converged) {
    leave_missing("model fit did not converge: " + r.termination + " " + r.message);
    return f;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto se = [&r, nan](double x) { return r.covariance_ok ? x : nan; };
  std::string note = "model fit of Eq. 7 (" + std::to_string(r.samples) + " samples, tau_int " +
                     FormatNumber(r.tau_int, 6) + ", rms f* residual " + FormatNumber(r.rms_residual_star, 6) + ")";
  std::string doubt;
  const auto add = [&doubt](const std::string& why) { doubt += (doubt.empty() ? "" : "; ") + why; };
  if (!r.covariance_ok) add("no covariance: " + r.covariance_error);
  if (r.at_bound) add("a bound of T, c1 or c2 is active");
  const Quality q = doubt.empty() ? Quality::kGood : Quality::kDoubtful;
  const std::string full = doubt.empty() ? note : note + "; doubtful: " + doubt;

  // T and u_r.
  f.period_s = {r.period_s, se(r.period_se), q, full};
  if (r.covariance_ok && r.period_se > kPeriodMaxRelError * r.period_s) {
    f.period_s.quality = Quality::kDoubtful;
    f.period_s.note += "; relative standard error above " + FormatNumber(100 * kPeriodMaxRelError, 6) + " %";
  }
  const double ur = 2.0 * c.h0_m / r.period_s;
  f.u_r_m_per_s = {ur, ur * se(r.period_se) / r.period_s, f.period_s.quality, "2 h0/T (Eq. 6)"};

  // b = beta T with the model's T; for the per-t_bar form of Eq. 17, b =
  // beta t_bar with Eq. 2's t_bar (exact: no T in it). The model fit above
  // holds h(t) = h_res - (h_res - h0) exp(-beta (t - t_bar)) either way.
  if (grows && options.contact_height_shape == ContactHeightShape::kPerTBar) {
    const Measured& beta = f.growth_rate_per_s;
    if (c.alpha0_deg >= 90.0) {
      f.b = {nan, nan, Quality::kMissing,
             "alpha0 = 90 deg: t_bar = 0, b = beta t_bar (contact height tbar) undefined"};
    } else {
      const double b = beta.value * c.TBar_s();
      f.b = {b, b * beta.std_error / beta.value, beta.quality,
             "b = beta t_bar, t_bar of Eq. 2 (contact height tbar); " + beta.note};
    }
  } else if (grows) {
    const Measured& beta = f.growth_rate_per_s;
    const double b = beta.value * r.period_s;
    const double rel_beta = beta.std_error / beta.value;
    const double rel_t = r.covariance_ok ? r.period_se / r.period_s : 0.0;
    f.b = {b, b * std::sqrt(rel_beta * rel_beta + rel_t * rel_t),
           beta.quality == Quality::kGood ? f.period_s.quality : beta.quality,
           "b = beta T, T of the model fit; " + beta.note};
  }

  // The phase t_p* and the c_n sample t_p*/t_bar*, t_bar from Eq. 2.
  if (c.alpha0_deg >= 90.0) {
    f.tp_over_tbar = {nan, nan, Quality::kMissing,
                      "alpha0 = 90 deg: t_bar = 0, t_p* = 0 (excluded from the c_n law)"};
  } else {
    const double tbar_star = c.TBar_s() / r.period_s;
    const double ratio = r.phase / tbar_star;
    // The ratio's error: the phase's, and T's through t_bar* (correlation neglected).
    const double rel_t = r.covariance_ok ? r.period_se / r.period_s : nan;
    const double se_ratio =
        r.covariance_ok ? std::sqrt(std::pow(r.phase_se / tbar_star, 2) + std::pow(ratio * rel_t, 2))
                        : nan;
    f.tp_over_tbar = {ratio, se_ratio, q,
                      "phase t_p* = " + FormatNumber(r.phase, 6) + " (mod 1) of the model fit over t_bar* = " +
                          FormatNumber(tbar_star, 6) + " (Eq. 2): " + full};
  }
  f.c1 = {r.c1, se(r.c1_se), q, full};
  f.c2 = {r.c2, se(r.c2_se), q, full};
  return f;
}

}  // namespace impactfit::fit
