// The decay laws (c1, Eqs. 21-22; c2, Eqs. 23-24) fitted to the force
// curves, every other term of Eq. 7 taken from the other laws.
//
// Why: a prediction evaluates c1 and c2 from their laws together with T,
// t_p*, h*(t*), f_res* from theirs. Per-case values of c1 and c2 (fitted with
// that case's own T and phase, extract_case.h) describe each record well but
// trade off against those terms: a law fitted to them does not minimise the
// error of the prediction it serves. Here the six coefficients are fitted
// directly to what a prediction must match, over all training cases:
//
//   r_ki = w_k sqrt(dt_ki / t_k) (f_ki - f(t_ki)) / F_k        (curve)
//   r_k  = w_k lambda (M_k(model) - M_k(record)) / F_k         (peak)
//
// with f the loading function of case k (all 18 coefficients, the six free),
// F_k the record's peak averaged over w = 0.5 h0/u_m (validation.h's
// measure), M_k the mean over the window of width w where the model's
// window mean is largest (of the model, and of the record over the same
// window: the record's own largest window mean would be biased upwards by
// its noise), dt_ki the time each kept sample stands for (all samples over
// the impact, every s-th after it) and t_k the record's length: every case
// weighs in by its normalised mean-square error, like the validation's
// NRMSE, and by its peak once more with weight lambda (1 by default: the
// peak counts as much as the whole curve's mean square).
//
// Records made by the loading function itself give back the coefficients
// that made them (tests/apps/recalibration_chain_test.cc). The covariance is
// the case-clustered sandwich estimate (one independent unit per case, not
// per sample: the residuals of one record are strongly correlated), scaled
// by K/(K - 6) for K cases.
#pragma once

#include <string>
#include <vector>

#include "impactfit/fit/cross_validation.h"
#include "impactfit/fit/law_fits.h"

namespace impactfit::fit {

// Replaces the "c1" and "c2" laws of `fit` (values, standard errors,
// correlations, status; bootstrap intervals dropped) by the fit to the
// curves, with options.decay_peak_weight as lambda. `records[i]` belongs to
// `cases[i]`; the cases outside the validity domain are left out unless
// options.include_outside, like FitLaws does. When the curves cannot
// identify the six (fewer than 8 usable cases), nothing changes; when the
// fit fails or its covariance cannot be computed, the two laws say why.
// Throws InputError when the sizes differ or the options are invalid.
void FitDecayLawsToCurves(const std::vector<CaseFeatures>& cases,
                          const std::vector<CaseRecord>& records, const CoefficientSet& start,
                          const LawFitOptions& options, FitChainResult* fit);

// The estimator of every command that has the records: FitLaws, then, when
// options.decay_laws_from_curves and both decay laws were requested,
// FitDecayLawsToCurves.
FitChainResult FitLawsToRecords(const std::vector<CaseFeatures>& cases,
                                const std::vector<CaseRecord>& records,
                                const CoefficientSet& start, const LawFitOptions& options);

}  // namespace impactfit::fit
