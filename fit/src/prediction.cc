#include "impactfit/fit/prediction.h"

#include <cmath>
#include <cstdio>

#include "impactfit/core/error.h"

namespace impactfit::fit {

void CasePrediction::DropSamples() {
  curve = Curve{};
  if (band) {
    band->f_lo_kN_per_m = {};
    band->f_hi_kN_per_m = {};
  }
}

CasePrediction PredictCase(const ImpactCase& c, const CoefficientSet& set,
                           const PredictionSettings& settings) {
  Violations inputs;
  inputs.Append(c.Validate());
  // The set's own problems are errors, never "undefined for this case".
  for (auto& m : ValidateMaterialConstants(set.material)) inputs.Add(std::move(m));
  for (const auto& info : CoefficientTable())
    if (!std::isfinite(set[info.id]))
      inputs.Add(std::string(info.name) + ": coefficient must be a finite number");
  inputs.ThrowIfAny();
  if (settings.band_level && !CanComputePredictionBand(set))
    throw InputError(kNoPredictionBand);
  CasePrediction p;
  p.impact = c;
  p.u_m_m_per_s = set.material.UmAt(c.n0);
  p.dt_s = settings.dt_s;
  p.validity = CheckValidity(c, set.domain);

  const double fr0 = c.Froude();
  if (!(fr0 <= kMaxFroude)) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "u0 = %g: gives Fr0 = u0/sqrt(g h0) = %.4g; must be in (0, %g] m/s here "
                  "(Fr0 <= %g at h0 = %g m)",
                  c.u0_m_per_s, fr0, kMaxFroude * std::sqrt(c.g_m_per_s2 * c.h0_m), kMaxFroude,
                  c.h0_m);
    throw InputError(b);
  }
  {
    LoadingTerms<double> terms;
    if (ComputeTerms(c, set.data(), set.material, settings.shape, &terms) != TermsStatus::kOk) {
      try {
        const LoadingFunction probe(c, set, settings.shape);
      } catch (const InputError& e) {
        p.undefined = e.what();
      }
      if (!p.undefined.empty()) return p;
    }
  }
  const LoadingFunction& lf = p.function.emplace(c, set, settings.shape);
  const double period = lf.terms().period_s;
  if (!(settings.dt_s <= period / kMinSamplesPerPeriod)) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "--dt = %s; must be in (0, %.4g] s, T/%g with the oscillation period T = %.4g s "
                  "(fewer samples per period cannot resolve the curve)",
                  settings.dt_text.c_str(), period / kMinSamplesPerPeriod, kMinSamplesPerPeriod,
                  period);
    throw InputError(b);
  }
  const double t_end = settings.t_end_s ? *settings.t_end_s : lf.SettleTime_s();
  lf.Sample(t_end, settings.dt_s, &p.curve);
  p.summary = lf.Summarize(p.curve);
  if (settings.band_level)
    p.band = ComputePredictionBand(c, set, settings.shape, p.curve, *settings.band_level);
  return p;
}

}  // namespace impactfit::fit
