// Prediction intervals of the loading function for a new case: the
// uncertainty of the coefficients propagated to the curve and its summary
// values, plus the scatter of DEM cases about the laws (model discrepancy),
// so that the interval covers a new case's DEM result at the stated rate.
//
// Coefficient part: J Sigma J^T, Sigma the coefficients' covariance
// (CoefficientSet::covariance), J the derivatives of f(t_i), f_p (curve
// maximum), impulse and f_res with respect to the 18 coefficients by central
// differences (step 1e-3 of each standard error). Discrepancy part
// (CoefficientSet::scatter, from the recalibration's leave-one-out): for the
// summary values, in log space, log Q +- t sqrt(var_coef(log Q) + s_Q^2); for
// the curve, pointwise f(t) +- t sqrt(var_coef(f(t)) + (s_nrmse f_p)^2), the
// leave-one-out NRMSE being an RMS error relative to the peak. t is the
// Student t quantile with (cases - 1) degrees of freedom (the scatter is
// estimated from that many cases), or the normal one without a scatter.
// A set without covariance or scatter gives the part it has and says which
// is missing; with neither there is no band.
#pragma once

#include <string>
#include <vector>

#include "impactfit/fit/loading_function.h"

namespace impactfit::fit {

struct PredictionBand {
  double level = 0.95;
  std::vector<double> f_lo_kN_per_m, f_hi_kN_per_m;  // per sample of the curve
  double f_p_lo = 0, f_p_hi = 0, impulse_lo = 0, impulse_hi = 0, f_res_lo = 0, f_res_hi = 0;
  bool with_coefficients = false;  // the covariance was available
  bool with_scatter = false;       // the model discrepancy was available
  std::string note;                // what the band includes
};

// Whether the set carries what a band needs (a covariance, or the scatter of
// at least 3 cases); kNoPredictionBand says why not.
bool CanComputePredictionBand(const CoefficientSet& set);
extern const char* const kNoPredictionBand;

// `curve` is the central prediction (LoadingFunction::Sample with t_end, dt);
// level in (0, 1). Throws InputError when the set has neither a covariance
// nor a scatter, or level is outside (0, 1).
PredictionBand ComputePredictionBand(const ImpactCase& c, const CoefficientSet& set,
                                     ContactHeightShape shape, const Curve& curve, double level);

}  // namespace impactfit::fit
