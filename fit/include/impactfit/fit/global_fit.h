// Global fit (beyond the paper; recalibrate's result, started from the
// staged law fits): all 18 coefficients at once
// against every case's whole force-time curve through Eq. 7 -- and, where a
// record has the contact-height channel, its h(t) through Eq. 17 -- started
// from the staged law fits. A refinement, not a search: the period and the
// phase of cos^2 make the curve fit multimodal (from 3 % off the published
// laws it returns them; from 10 % off it can stop in a local minimum), so
// the start must be the staged fit.
//
// Residuals, for case k with N_k force samples (and M_k height samples):
//   r = w_k (f_i/(1/2 rho g h0^2) - f*(t_i/T)) / (F_k sqrt(N_k)),
//   r = w_k (h_i/h0 - h*(t_i/T)) / sqrt(M_k),
//   r = w_k lambda (M_k(model) - M_k(record)) / F_k        (the peak)
//   r = w_k lambda (f_res*(model) - f_res*(record)) / F_k  (where measured)
// with F_k the record's averaged peak in f* units and M_k the averaged
// peak measured as the decay laws' curve fit measures it (decay_law_fit.h),
// lambda = GlobalFitOptions::peak_weight: each case weighs in by its force
// NRMSE squared, not by its sample count or its force scale, so long
// records and fast impacts do not dominate, and by its peak and its
// residual force (the two values a design takes from f(t)) once more. f* and h* are the templated loading
// function (loading_function.h) evaluated with ceres::Jet: every term (T,
// t_p*, h_res*, k_res*, b, c1, c2) moves with the coefficients. A case for
// which the function is undefined at some iterate (Fr0^2 + a1 <= 0, c1 or c2
// <= 0) makes that step fail and the solver retreats. Standard errors come
// from the case-clustered sandwich covariance (each case one independent
// unit: the samples of one record are strongly correlated); when the joint Jacobian is
// rank-deficient (typically: a curve set without h(t) cannot separate the
// h_res* law from the k_res* law, since f_res* = k_res* h_res*^2), every
// coefficient is reported without a standard error and the reason is given.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/features.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/core/error.h"

namespace impactfit::fit {

struct GlobalFitCase {
  std::string id;
  ImpactCase impact;
  double u_m_m_per_s = 0;       // this case's u_m
  double weight = 1;
  std::vector<double> t_s, f_kN_per_m;
  std::vector<double> h_m;      // empty: no contact-height channel
  std::optional<double> f_res_kN_per_m;  // the record's residual force, where measured
};

struct GlobalFitOptions {
  int max_num_iterations = 200;
  double peak_weight = 1.0;  // lambda above, >= 0
  // Coefficients held at their start values: by default the k_res*
  // breakpoint, which the staged fit profiles (the curves' cost is flat or
  // kinked in it: it moves nothing while it lies below every case's Fr0).
  std::vector<Coef> held = {Coef::kKresBreak};
  double function_tolerance = 1e-10;
  bool compute_covariance = true;
  Violations Validate() const;
};

struct GlobalFitResult {
  bool converged = false;
  std::string termination, message;
  int iterations = 0;
  std::array<double, kNumCoefficients> values{};
  std::optional<std::array<double, kNumCoefficients>> std_errors;  // absent: see covariance_error
  std::string covariance_error;
  std::vector<double> covariance;  // 18 x 18 row-major in Coef order; empty with covariance_error
  std::vector<Coef> held;          // held at their start values (zero rows in the covariance)
  double cost_start = 0, cost_final = 0;  // 1/2 sum r^2
  // Root-mean-square of the per-case force NRMSE (f* residual RMS over the
  // case's max f*) at the start and at the end.
  double rms_nrmse_start = 0, rms_nrmse_final = 0;
  int cases = 0, residuals = 0;
};

// The options for a global fit started from `staged`: besides the default
// held coefficients, every coefficient the staged fit did not estimate is
// held at its start value (the coefficient file then uses that value, so the
// others must not adapt to a different one).
GlobalFitOptions GlobalOptionsFor(const FitChainResult& staged);

// Throws InputError on invalid options or cases (empty, mismatched lengths).
GlobalFitResult FitGlobal(const std::vector<GlobalFitCase>& cases, const CoefficientSet& start,
                          const GlobalFitOptions& options = {});

std::string FormatGlobalFit(const GlobalFitResult& r, const CoefficientSet& start);

// The global fit as a law-fit result, for the coefficient file: every
// coefficient the staged fit estimated takes the global value, its standard
// error and a Student-t 95 % interval (cases - free coefficients degrees of freedom); the
// laws' correlations and the covariances between laws come from the joint
// covariance (FittedCoefficientSet then carries all of it). Bootstrap
// intervals are dropped. When the global fit did not converge, or has no
// covariance, the coefficients say why (no value).
FitChainResult GlobalAsChainResult(const FitChainResult& staged, const GlobalFitResult& global);

}  // namespace impactfit::fit
