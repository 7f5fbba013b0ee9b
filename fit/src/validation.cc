#include "impactfit/fit/validation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "impactfit/core/error.h"
#include "peak_measure.h"

namespace impactfit::fit {

CurveComparison CompareWithRecord(const LoadingFunction& lf, std::span<const double> t_s,
                                  std::span<const double> f_kN_per_m,
                                  std::optional<double> measured_f_res_kN_per_m) {
  if (t_s.size() != f_kN_per_m.size())
    throw InputError("record: time and force have different lengths (" +
                     std::to_string(t_s.size()) + " and " + std::to_string(f_kN_per_m.size()) +
                     ")");
  if (t_s.size() < 2) throw InputError("record: needs at least 2 samples");
  CurveComparison c;
  c.samples = t_s.size();
  double sq = 0, imp_meas = 0, imp_pred = 0, prev_pred = 0;
  c.measured_peak_kN_per_m = -std::numeric_limits<double>::infinity();
  c.predicted_peak_kN_per_m = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (!std::isfinite(t_s[i]) || !std::isfinite(f_kN_per_m[i]))
      throw InputError("record: sample " + std::to_string(i) + " is not finite");
    if (i > 0 && !(t_s[i] > t_s[i - 1]))
      throw InputError("record: time is not strictly increasing at sample " + std::to_string(i));
    const double pred = lf.ForceAt_kN_per_m(t_s[i]);
    const double d = pred - f_kN_per_m[i];
    sq += d * d;
    c.measured_peak_kN_per_m = std::max(c.measured_peak_kN_per_m, f_kN_per_m[i]);
    c.predicted_peak_kN_per_m = std::max(c.predicted_peak_kN_per_m, pred);
    if (i > 0) {
      const double dt = t_s[i] - t_s[i - 1];
      imp_meas += 0.5 * dt * (f_kN_per_m[i] + f_kN_per_m[i - 1]);
      imp_pred += 0.5 * dt * (pred + prev_pred);
    }
    prev_pred = pred;
  }
  if (!(c.measured_peak_kN_per_m > 0.0))
    throw InputError("record: the measured force is never positive");
  // The peaks are those of the record and of the prediction, both averaged
  // over the feature extraction's smoothing width w = 0.5 h0/u_m (at least
  // 3 samples): the loading function describes the force of the mass, not a
  // one-sample spike of the first grains to arrive (at alpha0 = 90 deg
  // 1.2-1.5 times the linear-impulse force in 1 ms records).
  {
    const double h0 = lf.impact_case().h0_m;
    const double u_m = lf.terms().fr_um * std::sqrt(lf.impact_case().g_m_per_s2 * h0);
    const double spacing = (t_s.back() - t_s.front()) / static_cast<double>(t_s.size() - 1);
    const double w = internal::PeakWindow_s(h0, u_m, spacing);
    std::vector<double> pred(t_s.size());
    for (std::size_t i = 0; i < t_s.size(); ++i) pred[i] = lf.ForceAt_kN_per_m(t_s[i]);
    const double best_meas = internal::LargestWindowMean(t_s, f_kN_per_m.data(), t_s.size(), w).value;
    const double best_pred = internal::LargestWindowMean(t_s, pred.data(), t_s.size(), w).value;
    if (best_meas > 0.0) {
      c.measured_peak_kN_per_m = best_meas;
      c.predicted_peak_kN_per_m = best_pred;
    }
  }
  c.nrmse = std::sqrt(sq / static_cast<double>(t_s.size())) / c.measured_peak_kN_per_m;
  c.peak_error = c.predicted_peak_kN_per_m / c.measured_peak_kN_per_m - 1.0;
  c.measured_impulse_kNs_per_m = imp_meas;
  c.predicted_impulse_kNs_per_m = imp_pred;
  c.impulse_error = imp_meas > 0.0 ? imp_pred / imp_meas - 1.0 : std::numeric_limits<double>::quiet_NaN();
  if (measured_f_res_kN_per_m && *measured_f_res_kN_per_m > 0.0)
    c.residual_error = lf.ResidualForce_kN_per_m() / *measured_f_res_kN_per_m - 1.0;
  return c;
}

}  // namespace impactfit::fit
