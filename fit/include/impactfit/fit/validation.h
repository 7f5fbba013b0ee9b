// Comparing the loading function with a measured or simulated force-time
// record (`impactfit validate`, and the cross-validation of `recalibrate`).
//
// Metrics, all dimensionless (README, `impactfit validate`):
//   nrmse          RMS over the record of (f_pred - f_meas), divided by the
//                  measured peak force;
//   peak_error     max f_pred / measured peak - 1 (signed, relative);
// The peaks, measured and predicted, are the maxima of the record and of the
// prediction at its times, both averaged over the feature extraction's
// smoothing width w = 0.5 h0/u_m (at least 3 samples): the loading function
// describes the force of the mass, not a one-sample spike of the first
// grains (at alpha0 = 90 deg up to 1.5 times the linear-impulse force in
// 1 ms DEM records).
//   impulse_error  integral f_pred / integral f_meas - 1 over the record's time
//                  span (trapezoid on the record's own time samples);
//   residual_error f_res,pred / f_res,meas - 1, when the measured residual force
//                  is known (from feature extraction), else absent.
// The prediction is evaluated at the record's own time samples, so records
// with non-uniform sampling are compared without resampling.
#pragma once

#include <optional>
#include <span>

#include "impactfit/fit/loading_function.h"

namespace impactfit::fit {

struct CurveComparison {
  double nrmse = 0;
  double peak_error = 0;
  double impulse_error = 0;
  std::optional<double> residual_error;
  double measured_peak_kN_per_m = 0, predicted_peak_kN_per_m = 0;
  double measured_impulse_kNs_per_m = 0, predicted_impulse_kNs_per_m = 0;
  std::size_t samples = 0;
};

// Throws InputError when the record is empty, not strictly increasing in
// time, contains non-finite values, or has no positive force.
CurveComparison CompareWithRecord(const LoadingFunction& lf, std::span<const double> t_s,
                                  std::span<const double> f_kN_per_m,
                                  std::optional<double> measured_f_res_kN_per_m = std::nullopt);

}  // namespace impactfit::fit
