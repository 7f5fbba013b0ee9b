// Leave-one-case-out cross-validation of the recalibrated loading function
// (docs/recalibration.md): for each case i, the laws are refitted on every other
// case (FitLawsToRecords with the same options: the decay laws from the
// other cases' curves unless options.decay_laws_from_curves is false), and case i's record is predicted with
// that refit and with the published coefficients; both are compared with the
// record (validation.h: NRMSE of f(t), errors on f_max, impulse and f_res).
// A coefficient the reduced set cannot identify falls back to the start
// (published) value for that fold, and the fold says so.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "impactfit/fit/features.h"
#include "impactfit/fit/global_fit.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/fit/validation.h"

namespace impactfit::fit {

// A case's force-time record, for the comparisons.
struct CaseRecord {
  std::vector<double> t_s;
  std::vector<double> f_kN_per_m;
};

struct FoldResult {
  std::string id;
  std::optional<CurveComparison> published;  // absent when the function is undefined
  std::optional<CurveComparison> refitted;
  std::string note;  // undefined function, fallback coefficients, failed fit
};

struct CrossValidationResult {
  std::vector<FoldResult> folds;
  // Means over the folds where both comparisons exist.
  double mean_nrmse_published = 0, mean_nrmse_refitted = 0;
  double mean_abs_peak_error_published = 0, mean_abs_peak_error_refitted = 0;
  double mean_abs_impulse_error_published = 0, mean_abs_impulse_error_refitted = 0;
  double mean_abs_residual_error_published = 0, mean_abs_residual_error_refitted = 0;
  int compared = 0;
};

// `records[i]` belongs to `cases[i]`. Bootstrap is switched off in the folds.
// `evaluate` (optional, one entry per case): only the cases marked true are
// held out and scored; the others train every fold (so that two training
// domains can be compared on the same held-out cases).
// `global_curves` (optional, one per case): each fold's staged refit is then
// the start of the global fit (global_fit.h) over the other cases' curves,
// and the global fit's values are the ones scored: the global fit's own
// leave-one-out.
// `threads` folds are fitted at once (each fold on one thread); the result
// is the same for every thread count.
// Throws InputError when the sizes differ, fewer than 3 cases are given or
// threads < 1.
CrossValidationResult LeaveOneOut(const std::vector<CaseFeatures>& cases,
                                  const std::vector<CaseRecord>& records,
                                  const CoefficientSet& start, LawFitOptions options,
                                  const std::vector<bool>* evaluate = nullptr,
                                  const std::vector<GlobalFitCase>* global_curves = nullptr,
                                  int threads = 1);

std::string FormatCrossValidation(const CrossValidationResult& r);

// The scatter of the held-out cases about the refit's predictions
// (CoefficientSet::Scatter): RMS of log(predicted/DEM) per summary value and
// RMS NRMSE, over the folds where the refit could predict.
CoefficientSet::Scatter ScatterOfFolds(const CrossValidationResult& r);

// Leave-one-out coverage of the prediction intervals at `level`: for each
// fold, is log(predicted/DEM) inside +- t s, s the scatter of the OTHER folds
// (t: Student, their count - 1 degrees of freedom)? The coefficients' part
// of the interval, which only widens it, is left out, so this is a lower
// bound of the coverage of `predict --band`.
struct Coverage {
  double f_p = 0, impulse = 0, f_res = 0;  // fraction of folds covered
  int folds = 0, folds_f_res = 0;
};
Coverage LeaveOneOutCoverage(const CrossValidationResult& r, double level);

}  // namespace impactfit::fit
