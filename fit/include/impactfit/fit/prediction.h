// One evaluation of the loading function for a case, as `impactfit predict`
// reports it: the sampled curve, its summary values, the validity domain and,
// when asked, the prediction band. `predict` (one case) and `predict --batch`
// (a table of cases) both go through PredictCase, so a row of a batch holds
// the numbers a single `predict` gives for the same case and settings.
//
// Two kinds of trouble are told apart:
// - inputs the function must not be evaluated at (out of range, Fr0 above
//   kMaxFroude, a step coarser than T/kMinSamplesPerPeriod, too many
//   samples): PredictCase throws InputError;
// - a case for which the function is undefined although the inputs are in
//   range (Fr0^2 + a1 <= 0, u_r <= 0, c1 or c2 <= 0, LoadingFunction's
//   constructor): PredictCase returns with `undefined` saying why, no curve,
//   summary or band, and the validity report filled in.
#pragma once

#include <optional>
#include <string>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/fit/prediction_band.h"
#include "impactfit/fit/validity.h"

namespace impactfit::fit {

// At least this many samples per oscillation period T: fewer cannot show the
// curve (its peak, impulse and decay would be artefacts of the sampling).
inline constexpr double kMinSamplesPerPeriod = 20;
// Fr0 = u0/sqrt(g h0) above this is no granular flow (rock avalanches reach
// ~20); the loading function would give meaningless numbers.
inline constexpr double kMaxFroude = 100;

struct PredictionSettings {
  ContactHeightShape shape = ContactHeightShape::kExponential;
  std::optional<double> t_end_s;  // default: LoadingFunction::SettleTime_s()
  double dt_s = 1e-3;
  std::string dt_text = "1e-3";      // the step as the user gave it, for messages
  std::optional<double> band_level;  // in (0, 1): compute the band
};

struct CasePrediction {
  ImpactCase impact;
  double u_m_m_per_s = 0;  // the material's u_m at the case's n0
  double dt_s = 0;
  std::string undefined;  // non-empty: why the function is undefined for the case
  std::optional<LoadingFunction> function;
  Curve curve;
  std::optional<PredictionSummary> summary;
  std::optional<PredictionBand> band;
  ValidityReport validity;

  bool defined() const { return undefined.empty(); }
  // Frees the sampled curve and the band's samples, keeping every summary
  // value (for tables of many cases).
  void DropSamples();
};

// Throws InputError as described above (messages name the input: "u0 = ...",
// "--dt = <dt_text>: ...", and ImpactCase::Validate's), and when a band is
// asked of a set that cannot give one (CanComputePredictionBand).
CasePrediction PredictCase(const ImpactCase& c, const CoefficientSet& set,
                           const PredictionSettings& settings);

}  // namespace impactfit::fit
