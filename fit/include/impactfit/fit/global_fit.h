// Global fit (beyond the paper): all 18 coefficients at once
// against every case's whole force-time curve through Eq. 7 -- and, where a
// record has the contact-height channel, its h(t) through Eq. 17 -- started
// from the staged law fits.
//
// Residuals, for case k with N_k force samples (and M_k height samples):
//   r = w_k (f_i/(1/2 rho g h0^2) - f*(t_i/T)) / sqrt(N_k),
//   r = w_k (h_i/h0 - h*(t_i/T)) / sqrt(M_k),
// i.e. each case weighs in by its mean square error, not by its sample count,
// so long records do not dominate. f* and h* are the templated loading
// function (loading_function.h) evaluated with ceres::Jet: every term (T,
// t_p*, h_res*, k_res*, b, c1, c2) moves with the coefficients. A case for
// which the function is undefined at some iterate (Fr0^2 + a1 <= 0, c1 or c2
// <= 0) makes that step fail and the solver retreats. Standard errors come
// from the covariance scaled by SSR/(n - p); when the joint Jacobian is
// rank-deficient (typically: a curve set without h(t) cannot separate the
// h_res* law from the k_res* law, since f_res* = k_res* h_res*^2), every
// coefficient is reported without a standard error and the reason is given.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/features.h"
#include "impactfit/fit/loading_function.h"

namespace impactfit::fit {

struct GlobalFitCase {
  std::string id;
  ImpactCase impact;
  double u_m_m_per_s = 0;       // this case's u_m
  double weight = 1;
  std::vector<double> t_s, f_kN_per_m;
  std::vector<double> h_m;      // empty: no contact-height channel
};

struct GlobalFitOptions {
  int max_num_iterations = 200;
  double function_tolerance = 1e-10;
  bool compute_covariance = true;
  std::vector<std::string> Validate() const;
};

struct GlobalFitResult {
  bool converged = false;
  std::string termination, message;
  int iterations = 0;
  std::array<double, kNumCoefficients> values{};
  std::optional<std::array<double, kNumCoefficients>> std_errors;  // absent: see covariance_error
  std::string covariance_error;
  double cost_start = 0, cost_final = 0;  // 1/2 sum r^2
  // Root-mean-square of the per-case force NRMSE (f* residual RMS over the
  // case's max f*) at the start and at the end.
  double rms_nrmse_start = 0, rms_nrmse_final = 0;
  int cases = 0, residuals = 0;
};

// Throws InputError on invalid options or cases (empty, mismatched lengths).
GlobalFitResult FitGlobal(const std::vector<GlobalFitCase>& cases, const CoefficientSet& start,
                          const GlobalFitOptions& options = {});

std::string FormatGlobalFit(const GlobalFitResult& r, const CoefficientSet& start);

}  // namespace impactfit::fit
