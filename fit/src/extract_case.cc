#include "impactfit/fit/extract_case.h"

#include <string>

namespace impactfit::fit {

CaseFeatures ExtractCaseFeatures(const ImpactRecord& record,
                                 const FeatureExtractionOptions& options,
                                 const DecayFitOptions& decay) {
  CaseFeatures f = ExtractFeatures(record, options);
  std::string missing;
  auto need = [&missing](const Measured& m, const char* name) {
    if (!m.usable()) missing += (missing.empty() ? "" : ", ") + std::string(name);
  };
  need(f.period_s, "T");
  need(f.t_p_s, "t_p");
  need(f.h_res_star, "h_res*");
  need(f.b, "b");
  need(f.f_res_kN_per_m, "f_res");
  if (!missing.empty()) {
    for (Measured* m : {&f.c1, &f.c2}) {
      m->quality = Quality::kMissing;
      m->note = "Eq. 7 fit not possible: " + missing + " missing";
    }
    return f;
  }
  MeasuredCaseTerms held;
  held.period_s = f.period_s.value;
  held.t_p_s = f.t_p_s.value;
  held.h_res_star = f.h_res_star.value;
  held.b = f.b.value;
  held.f_res_kN_per_m = f.f_res_kN_per_m.value;
  held.u_m_m_per_s = record.u_m_m_per_s;
  const LoadingTerms<double> terms = BuildMeasuredTerms(record.impact, held);
  const DecayFitResult r =
      FitDecayCoefficients(record.t_s, record.f_kN_per_m, record.impact, terms, decay);
  const bool doubtful_inputs = f.period_s.quality == Quality::kDoubtful ||
                               f.f_res_kN_per_m.quality == Quality::kDoubtful ||
                               f.b.quality == Quality::kDoubtful;
  auto set = [&](Measured* m, double value, double se) {
    m->value = value;
    m->std_error = r.covariance_ok ? se : std::numeric_limits<double>::quiet_NaN();
    if (!r.converged) {
      m->quality = Quality::kMissing;
      m->note = "Eq. 7 fit did not converge: " + r.termination + " " + r.message;
    } else {
      m->quality = (doubtful_inputs || !r.covariance_ok) ? Quality::kDoubtful : Quality::kGood;
      m->note = "Eq. 7 fit (" + std::to_string(r.samples) + " samples" +
                (r.covariance_ok ? "" : "; no covariance: " + r.covariance_error) +
                (doubtful_inputs ? "; held terms doubtful" : "") + ")";
    }
  };
  set(&f.c1, r.c1, r.c1_std_error);
  set(&f.c2, r.c2, r.c2_std_error);
  return f;
}

}  // namespace impactfit::fit
