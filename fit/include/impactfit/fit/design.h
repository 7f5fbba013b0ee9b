// Sequential experimental design for the law fits: which DEM cases, added to
// those already run, shrink the coefficients' uncertainty the most per CPU
// second (docs/next-cases.md).
//
// Information model (linearised, Fisher information of the staged law fits):
// a case x observes, through each of the seven laws l it informs, one
// feature y_l = m_l(x; theta_l) + e_l (h_res*, k_res*, c_n, b, u_r, c1, c2;
// c_n only for alpha0 < 90 deg; b only where the deposit rises a quarter
// above h0, h_res* > 1.25 by the current a1 law: below, the contact height
// does not grow past h0 and b cannot be measured). Its information about the 18 coefficients is
//   I(x) = sum_l g_l(x) g_l(x)^T / s_l^2,   g_l = d m_l / d theta (central
// differences of the laws of laws.h, the functions the law fits' Ceres
// Jacobians differentiate), with e_l relative (h_res*, k_res*, b, u_r: the
// row is divided by |m_l|) or absolute (c_n, c1, c2). The noise scale s_l of
// one case is calibrated against the coefficient file's own covariance
// Sigma: with A_l = sum over the training cases of g_l g_l^T (unit noise),
// s_l^2 = tr(A_l Sigma_l)/p_l, so that the model reproduces Sigma_l on the
// design that produced it whatever the estimator (staged, global,
// case-clustered) was.
//
// Prior: M0 = Sigma^-1 on the coefficients with a variance; a coefficient
// without one (not identifiable, or held by the fit) enters with an
// independent vague prior, standard deviation unknown_prior_rel_sd x |value|,
// so that cases which make it identifiable count.
//
// Criteria, evaluated greedily (one case at a time, the covariance updated
// by the Woodbury identity after each pick):
// - D-optimal: gain(x) = log det(M + I(x)) - log det M
//   = log det(I + R Sigma R^T), R the case's whitened rows;
// - prediction band: the mean reduction, over the target cases and over
//   f_p, impulse and f_res, of the width of their 95 % prediction intervals
//   in log space, 2 z sqrt(g^T Sigma g + s_Q^2) (s_Q the scatter of DEM
//   cases about the laws, which no DEM case removes).
// With per_cpu_second the pick maximises gain / cpu_s. A budget, if given,
// stops the selection when no remaining candidate fits in it.
//
// Limits: the model is linear about the current estimate; it ignores which
// features extraction will find doubtful, treats c1 and c2 as per-case
// features although the default chain fits them to the curves, and near
// non-identifiability (a quadratic in alpha0 seen at two angles, a
// breakpoint with no case below it) the gain is driven by the vague prior
// and says "identify this", not how much.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/features.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/core/error.h"

namespace impactfit::fit {

enum class DesignCriterion { kDOptimal, kPredictionBand };
const char* ToString(DesignCriterion c);
std::optional<DesignCriterion> DesignCriterionByName(const std::string& name);

struct DesignCandidate {
  std::string id;
  ImpactCase impact;  // h0, alpha0, u0, n0 and L
  double cpu_s = 1;   // expected CPU seconds of its DEM run, > 0
};

struct DesignOptions {
  int count = 8;                      // cases to propose, >= 1
  std::optional<double> budget_cpu_s;  // stop when no candidate fits in what is left
  DesignCriterion criterion = DesignCriterion::kDOptimal;
  std::vector<ImpactCase> targets;    // kPredictionBand: the cases whose bands should shrink
  bool per_cpu_second = true;         // pick by gain / cpu_s (else by gain)
  double unknown_prior_rel_sd = 1.0;  // prior sd of a coefficient without a variance, x |value|
  double level = 0.95;                // of the widths reported

  // Every violation, "field = value; must be ...".
  Violations Validate() const;
};

struct DesignPick {
  std::size_t candidate = 0;  // index into the candidates
  double gain = 0;            // criterion gain of this pick, given the earlier ones
  double cpu_s = 0;
  double gain_per_cpu_s = 0;
};

struct CoefficientWidth {
  Coef id{};
  double before = 0, after = 0;  // predicted widths of the 95 % interval
  bool from_prior = false;       // no variance in the file: the vague prior's
};

struct DesignResult {
  std::vector<DesignPick> picks;            // in the order chosen
  std::array<CoefficientWidth, kNumCoefficients> widths{};
  double log_det_gain = 0;                  // of all picks together
  double cpu_s = 0;                         // of all picks
  double band_width_before = 0, band_width_after = 0;  // kPredictionBand: mean log width
  std::array<double, 7> law_noise{};        // s_l, in LawNames() order
  std::vector<std::string> notes;           // how each law's noise was set, unknown coefficients
};

// The proposal. `training` are the features of the cases the coefficient set
// was fitted to (those inside its validity domain with a usable feature count
// for a law). Throws InputError on invalid options, no candidate, a
// candidate with cpu_s <= 0, or a set whose values are not finite.
DesignResult ProposeDesign(const CoefficientSet& current, const std::vector<CaseFeatures>& training,
                           const std::vector<DesignCandidate>& candidates,
                           const DesignOptions& options);

// The predicted 95 % interval widths of the coefficients after adding
// `added` to the training design (no selection), by the same model.
std::array<CoefficientWidth, kNumCoefficients> PredictedWidths(
    const CoefficientSet& current, const std::vector<CaseFeatures>& training,
    const std::vector<ImpactCase>& added, double unknown_prior_rel_sd = 1.0);

// Ranges of the five inputs for a candidate pool.
struct DesignDomain {
  Range h0_m, alpha0_deg, u0_m_per_s, n0, L_m;
  // The porosity resolution: each distinct n0 of a campaign costs a confined
  // test (its u_m), so a campaign may want few of them.
  double n0_step = 0.005;
  Violations Validate() const;
};

// A space-filling pool: the first points of a scrambled Halton sequence in
// the five ranges, each input rounded to a resolution a campaign file shows
// (h0 0.05 m, alpha0 1 deg, u0 0.1 m/s, n0 DesignDomain::n0_step, L 1 m), duplicates removed,
// and only cases inside `validity` (Fr0 < Fr0_max, alpha0 >= its minimum,
// L/h0 >= its minimum) kept, until `count` cases or 50 x count draws.
std::vector<ImpactCase> SpaceFillingCases(const DesignDomain& domain, int count,
                                          std::uint64_t seed, const ValidityDomain& validity);

// A seed design of k of the candidates, for a start without a covariance:
// space-filling in what the laws see, (Fr0, alpha0, n0), normalised over the
// candidates, and cheap: farthest-point selection from the cheapest
// candidate, a candidate's distance to the cases chosen so far divided by
// the square root of its cost over the median cost. Indices into
// `candidates`, in the order chosen; all of them when k >= their count.
std::vector<std::size_t> CheapSpaceFillingSeed(const std::vector<DesignCandidate>& candidates,
                                               std::size_t k);

}  // namespace impactfit::fit
