// The per-case fit of the decay coefficients c1 and c2 (Eq. 12) to one
// force-time curve through Eq. 7 (paper §4).
//
// Everything in Eq. 7 except xi(t*) = exp(-c2 t*^c1) is held at the case's
// MEASURED values: the period T (hence t* = t/T), the first-peak time t_p*,
// the contact-height parameters of h*(t*) (t_bar*, h_res*, b) and the
// residual force f_res*. The inertial prefactor 1/(1 - n0) Fr0 Fr_um uses the
// case's u_m. The residual of sample i is
//   r_i = (f_i / (1/2 rho g h0^2) - f*(t_i/T; c1, c2)) / s,
// s = 1 (the noise level is estimated: sigma^2 = SSR/(n - 2) scales the
// covariance). Ceres differentiates f* automatically; t* = 0 with c1 < 1 is
// safe because DecayXi returns 1 at t* <= 0 without calling pow(0, c1),
// whose derivatives are not finite there (0^c1 ln 0 in c1, infinite in t*
// for c1 < 1). Bounds: c1, c2 > 0 (xi must decay). A fit that fails to
// converge is returned as such, not thrown.
#pragma once

#include <string>
#include <vector>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/core/error.h"

namespace impactfit::fit {

// The measured quantities the decay fit holds fixed.
struct MeasuredCaseTerms {
  double period_s = 0;            // T, > 0
  double t_p_s = 0;               // first-peak time, >= 0 (0 at alpha0 = 90)
  double h_res_star = 0;          // h_res/h0, > 0
  double b = 0;                   // growth rate of h* past t_bar* (Eq. 17), >= 0
  double f_res_kN_per_m = 0;      // residual force, >= 0
  double u_m_m_per_s = 0;         // compression-wave velocity for this n0, > 0
  ContactHeightShape shape = ContactHeightShape::kExponential;
  Violations Validate() const;  // "field = value; must be ..."
};

// Builds the LoadingTerms the Eq. 7 functor holds fixed (c1, c2 left 0).
// Throws InputError on invalid case inputs or measured terms.
LoadingTerms<double> BuildMeasuredTerms(const ImpactCase& impact, const MeasuredCaseTerms& m);

struct DecayFitOptions {
  double c1_start = 1.0;
  double c2_start = 1.0;
  int max_num_iterations = 100;
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  double min_c = 1e-4;  // lower bound of c1 and c2
  Violations Validate() const;
};

struct DecayFitResult {
  bool converged = false;
  std::string termination;  // Ceres termination type
  std::string message;
  int iterations = 0;
  double c1 = 0, c2 = 0;    // estimates (the last iterate when not converged)
  double c1_std_error = 0, c2_std_error = 0;  // 0 when !covariance_ok
  double correlation = 0;   // corr(c1, c2)
  bool covariance_ok = false;
  std::string covariance_error;
  int samples = 0;
  double rms_residual_star = 0;  // RMS of f* residuals
};

// Fits c1, c2 to the curve (t_s ascending from 0 or later, same length as
// f_kN_per_m, at least 3 samples). Throws InputError on malformed input.
DecayFitResult FitDecayCoefficients(const std::vector<double>& t_s,
                                    const std::vector<double>& f_kN_per_m, const ImpactCase& impact,
                                    const LoadingTerms<double>& terms,
                                    const DecayFitOptions& options = {});

}  // namespace impactfit::fit

namespace impactfit::fit {

// ---- The per-case model fit ------------------------------------------------
//
// The features that the c_n, u_r, c1 and c2 laws consume are defined as the
// parameters of the loading function's own terms that best reproduce the
// case's force record, so that a record made by the loading function returns
// exactly the values that made it. Free, per case: the period T (Eq. 6), the
// phase t_p* of Eq. 9's modulation cos^2[pi (t* - t_p*)] (Eq. 11) and the
// decay coefficients c1, c2 (Eq. 12). Held at the case's measured values: the
// residual force f_res (at-rest mean), h_res* (at-rest mean of h(t)), and the
// growth rate beta [1/s] of h(t) past t_bar (so b = beta T moves with T);
// t_bar is Eq. 2's, h0/(u0 tan alpha0), as in prediction; the inertial
// prefactor 1/(1 - n0) Fr0 Fr_um uses the case's u_m. At alpha0 = 90 deg the
// phase is the model's own, t_p* = 0 (t_bar = 0), and is not fitted.
//
// cos^2 has period 1 in t_p*, so the phase is defined modulo 1 and reported
// in [0, 1); the c_n law is fitted to it with a residual of the same period
// (law_residuals.h, CnPhaseResidual). The fit is multi-started over the phase
// (8 starts) from the given T and (c1, c2), and bounded: c1 in [min_c1,
// max_c1], c2 in [min_c2, max_c2], T within a factor 3 of its start. Standard
// errors from the Gauss-Newton covariance scaled by SSR/(n - p) and by the
// integrated autocorrelation time of the residuals (serially correlated DEM
// noise and model mismatch).
struct CaseModelInputs {
  ImpactCase impact;
  double u_m_m_per_s = 0;     // > 0
  double f_res_kN_per_m = 0;  // >= 0
  double h_res_star = 0;      // > 0
  double beta_per_s = 0;      // >= 0; used only where h_res* > 1
  ContactHeightShape shape = ContactHeightShape::kExponential;
};

struct CaseModelStart {
  double period_s = 0;  // > 0
  double c1 = 1, c2 = 1;
};

struct CaseModelFitOptions {
  double min_c1 = 0.05, max_c1 = 10.0;
  double min_c2 = 1e-3, max_c2 = 1e3;
  int phase_starts = 8;
  int max_num_iterations = 1000;
  Violations Validate() const;
};

struct CaseModelFitResult {
  bool converged = false;
  std::string termination, message;
  double period_s = 0, phase = 0, c1 = 0, c2 = 0;
  double period_se = 0, phase_se = 0, c1_se = 0, c2_se = 0;  // 0 when !covariance_ok
  bool phase_fitted = false;  // false at alpha0 = 90 (t_p* = 0 by Eq. 11)
  bool covariance_ok = false;
  std::string covariance_error;
  bool at_bound = false;      // a bound of c1, c2 or T is active
  int samples = 0;
  double rms_residual_star = 0;
  double tau_int = 1;
};

CaseModelFitResult FitCaseModel(const std::vector<double>& t_s,
                                const std::vector<double>& f_kN_per_m,
                                const CaseModelInputs& inputs, const CaseModelStart& start,
                                const CaseModelFitOptions& options = {});

}  // namespace impactfit::fit
