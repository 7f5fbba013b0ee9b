// The staged law fits: one Ceres job per law over the per-case features,
// with uncertainty (paper Appendices A-C; docs/model.md §3-4).
//
// Each law is fitted on its own, by least squares on the residuals
//   r_i = sqrt(w_i) (y_i - m(x_i; p)) / s_i
// (law_residuals.h), started from the published values. Noise model:
// - s_i is the case's standard error when EVERY case used by the law has one
//   (finite, > 0); otherwise all s_i = 1 ("unit weights") and the noise level
//   is estimated from the scatter. Mixing the two would weigh cases with a
//   standard error against cases without one arbitrarily.
// - In both cases the covariance is scaled by sigma^2 = SSR/(n - p) (SSR the
//   weighted, whitened sum of squares at the optimum; with a robust loss, twice
//   the robustified cost), so it is honest also when the given standard
//   errors are off by a common factor. Standard errors are the square roots
//   of its diagonal; the 95 % interval is value +- t(0.975, n - p) * std_error
//   with our own Student t quantile (student_t.h).
// - Optional robust loss (Huber or Cauchy, scale in whitened units) against
//   outliers; the covariance then uses Ceres' loss-corrected Jacobian.
// - Case bootstrap: N resamples of the law's cases with replacement
//   (std::mt19937_64 seeded with seed + law index, so a law's intervals do not
//   depend on which other laws run), each refitted from the full-sample
//   estimate; 2.5 / 97.5 % percentiles (linear interpolation between order
//   statistics). Resamples in which the law is not identifiable (too few
//   distinct alpha0, no case below the k_res* breakpoint, ...) or whose fit
//   fails are counted and dropped.
//
// Law-specific choices:
// - a1: residual in h_res* = sqrt(Fr0^2 + a1) (the measured quantity).
// - kres: Eq. 15 is piecewise in the breakpoint, so the cost has a kink
//   wherever the breakpoint crosses a case's Fr0. The two coefficients act
//   on disjoint cases (break: Fr0 <= 1; exponent: Fr0 > 1). The breakpoint is
//   found by PROFILING: between consecutive distinct Fr0 values the branch of
//   every case is fixed and the model is linear in u = 1/break, so each
//   interval's optimum is a closed-form least-squares solution clamped to the
//   interval; the best interval wins. Ceres then polishes both coefficients
//   from there and its covariance is the local one given the branch
//   assignment (the bootstrap re-profiles each resample and so also captures
//   the assignment's uncertainty). break is bounded to (0, 1]: the plateau
//   [break, 1] must exist. If no case lies below the fitted breakpoint the
//   breakpoint is not identifiable (the cost is flat there). Caveat: with
//   only one or two distinct Fr0 below the true breakpoint, the profile can
//   place the breakpoint just above a plateau case to absorb its noise; the
//   bootstrap interval then comes out wide and lopsided, which is the honest
//   signal. The exponent is left unbounded (physics wants it < 0 so that
//   k_res* -> 1): an active bound would void the Student t interval, and a
//   positive estimate is itself the message.
// - cn: cases with alpha0 = 90 are excluded (t_bar = 0, so t_p/t_bar is
//   undefined) and listed as such.
// - b/a2: a2 is a quadratic in alpha0 over 40-90 deg, whose monomials
//   alpha0^2, alpha0, 1 are nearly collinear (on the 80-case design the
//   condition number of X^T X is 7e9). The fit uses x = (alpha0 - centre)/scale
//   (centre = mid-range, scale = half range of the cases' alpha0, so x is in
//   [-1, 1]; condition number 12) and maps the result back to the published
//   (a2_quad, a2_lin, a2_const), the covariance transformed by the (linear)
//   Jacobian of that map. Fewer than 3 distinct
//   alpha0: a2's three coefficients are not identifiable; b_decay still is
//   (a polynomial of degree k - 1 through k distinct alpha0 is general), so
//   it is fitted with the quadratic reduced to that degree.
// - ur: uses the case's u_m (CaseFeatures::u_m_m_per_s, from the campaign's
//   confined tests) or LawFitOptions::u_m_m_per_s when a case has none;
//   ur_coeff is bounded > 0.
// - c1/a3, c2/a4: linear laws in (exp(-Fr0), alpha0, 1) and (Fr0, alpha0, 1).
//
// Identifiability: a coefficient is reported as "not identifiable: <reason>"
// with no value when its feature is missing in every case, when n <= p, when
// the cases have too few distinct alpha0 / Fr0 / Psi0 values, or when the
// covariance cannot be computed (rank-deficient Jacobian). A fit that does
// not converge is a result too (status kNotConverged, with Ceres' message).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/features.h"
#include "impactfit/fit/validity.h"
#include "impactfit/core/error.h"

namespace impactfit::fit {

enum class RobustLoss { kNone, kHuber, kCauchy };
const char* ToString(RobustLoss loss);

struct LawFitOptions {
  std::vector<std::string> laws;  // subset of LawNames(); empty: all seven
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 1.0;        // in whitened residual units, > 0
  int bootstrap_resamples = 0;    // 0: no bootstrap
  std::uint64_t seed = 1;         // bootstrap seed
  bool include_outside = false;   // keep cases outside the validity domain
  bool include_doubtful = false;  // doubtful features enter the fits (default: excluded, listed)
  int max_num_iterations = 100;   // Ceres, per fit
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  // Covariance: smallest reciprocal condition number of J^T J accepted
  // before the Jacobian counts as rank-deficient.
  double min_reciprocal_condition_number = 1e-14;
  std::optional<double> u_m_m_per_s;  // for cases without their own u_m (u_r law)
  // Where the force records are at hand (FitLawsToRecords, decay_law_fit.h):
  // the c1 and c2 laws fitted to the curves (true) or to the per-case c1, c2
  // features (false, what FitLaws alone does); the peak's weight lambda in
  // the curve fit.
  bool decay_laws_from_curves = true;
  double decay_peak_weight = 1.0;  // >= 0

  // Every violation, "field = value; must be ...".
  Violations Validate() const;
};

enum class EstimateStatus {
  kFitted,           // value, std. error and intervals are meaningful
  kNotIdentifiable,  // reason says why; no value
  kNotConverged,     // the solver failed; reason holds its message; no value
  kNotRequested,     // its law was not in LawFitOptions::laws
};
const char* ToString(EstimateStatus s);

struct CoefficientEstimate {
  Coef id{};
  std::string name, law, equation, unit;
  double published = 0;           // the start value (published set)
  EstimateStatus status = EstimateStatus::kNotRequested;
  std::optional<double> value;    // only when kFitted
  std::optional<double> std_error;
  std::optional<std::pair<double, double>> ci95;            // Student t
  std::optional<std::pair<double, double>> bootstrap_ci95;  // percentile
  int cases = 0;                  // cases used by its law
  std::string reason;             // why not identifiable / not converged
  std::string termination;        // Ceres termination of its law's fit
  bool identifiable() const { return status != EstimateStatus::kNotIdentifiable; }
};

struct ExcludedCase {
  std::string id;
  std::string reason;
};

struct LawFitResult {
  std::string law;                           // "a1", "kres", ...
  std::vector<CoefficientEstimate> coefficients;  // in Coef order
  std::vector<std::string> cases_used;       // ids
  std::vector<ExcludedCase> excluded;        // with reasons
  bool whitened = false;       // per-case standard errors used (else unit weights)
  bool converged = false;
  std::string termination;     // "CONVERGENCE", "NO_CONVERGENCE", "FAILURE", ... or "not run"
  std::string message;         // Ceres' message or the identifiability reason
  int iterations = 0;
  double ssr = 0;              // weighted whitened sum of squares at the optimum
  int dof = 0;                 // n - free parameters
  double sigma = 0;            // sqrt(ssr/dof)
  // Correlation matrix of the law's coefficients (Coef order), empty when
  // the covariance is not available; not-identifiable rows hold NaN.
  std::vector<std::vector<double>> correlation;
  int bootstrap_resamples = 0;  // requested
  int bootstrap_failures = 0;   // dropped resamples
  std::string note;             // e.g. the centring of alpha0, the breakpoint interval
};

struct ValidityPartition {
  std::vector<CaseFeatures> inside;  // domain holds (unknown conditions do not exclude)
  std::vector<ExcludedCase> outside;  // with the failed conditions
};

// Splits cases by CheckValidity(case.impact, domain): a case with any failed
// condition is outside; conditions that cannot be checked (no L, no D) do not
// exclude.
ValidityPartition PartitionByValidity(const std::vector<CaseFeatures>& cases,
                                      const ValidityDomain& domain);

struct FitChainResult {
  std::vector<LawFitResult> laws;                  // the laws run, in LawNames() order
  std::vector<CoefficientEstimate> coefficients;   // all 18 in Coef order
  std::vector<ExcludedCase> outside_domain;        // left out by the validity check
  int cases_in = 0;                                // features given
  // Covariances between coefficients of different laws fitted jointly (the
  // decay laws fitted to the curves, decay_law_fit.h), each pair once.
  struct CrossCovariance {
    Coef a{}, b{};
    double value = 0;
  };
  std::vector<CrossCovariance> cross_covariance;
};

// Runs the requested laws. `start` gives the published values (start point
// and "published" column) and the material constants (k_p, n_cr, u_m) and the
// validity domain. Throws InputError on invalid options, a non-finite start
// value of a requested law, or an invalid case weight (finite, >= 0).
FitChainResult FitLaws(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                       const LawFitOptions& options = {});

// One law only (same rules; `cases` already partitioned by validity, so the
// validity domain is not used).
LawFitResult FitLaw(const std::string& law, const std::vector<CaseFeatures>& cases,
                    const CoefficientSet& start, const LawFitOptions& options = {});

// The width of each coefficient's 95 % Student t interval, in Coef order;
// NaN where the coefficient was not fitted.
std::array<double, kNumCoefficients> IntervalWidths(const FitChainResult& result);

// The table the CLI prints: name / law / published / fitted / std. error /
// 95 % CI / bootstrap 95 % CI / cases, one row per coefficient, then one line
// per law with its termination, sigma and exclusions.
std::string FormatFitTable(const FitChainResult& result);

// The coefficient set for prediction: fitted values where kFitted, the start
// values elsewhere; material constants copied; the validity envelope set to
// that of the cases used (their h0, alpha0, n0, u0, L ranges); source set to
// `source`.
CoefficientSet FittedCoefficientSet(const FitChainResult& result, const CoefficientSet& start,
                                    const std::vector<CaseFeatures>& cases,
                                    const std::string& source);

}  // namespace impactfit::fit
