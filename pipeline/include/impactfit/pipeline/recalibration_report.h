// The report of `impactfit recalibrate` (report.md): what was run, how long
// each stage took, the refitted coefficients against the published ones with
// their uncertainty, the cases left out and why, and the leave-one-case-out
// validation (published vs refitted) per case.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "impactfit/fit/cross_validation.h"
#include "impactfit/fit/global_fit.h"
#include "impactfit/fit/law_fits.h"

namespace impactfit::pipeline {

struct CaseUm {
  std::string id;
  double n0 = 0, u_m_m_per_s = 0;
};

struct RecalibrationReport {
  std::vector<std::pair<std::string, std::string>> settings;  // resolved options
  std::string preset, campaign_file, published_file, output_dir, created_utc;
  int cases_selected = 0;
  std::vector<std::string> failed_runs;  // "id: why"
  double campaign_wall_s = 0, extraction_wall_s = 0, fit_wall_s = 0, validation_wall_s = 0,
         total_wall_s = 0;
  int bootstrap_resamples = 0;
  bool include_outside = false;
  std::vector<CaseUm> u_m_by_case;
  fit::FitChainResult fit;
  std::optional<fit::CrossValidationResult> cross_validation;
  std::optional<fit::Coverage> coverage;  // leave-one-out coverage of the 95 % prediction intervals
  // The global fit (the default estimator: then `fit` holds it as a law-fit
  // result, `staged_fit` the staged fit it started from, `cross_validation`
  // its leave-one-out and `staged_cross_validation` the staged fit's).
  std::optional<fit::GlobalFitResult> global;
  std::optional<fit::FitChainResult> staged_fit;
  std::optional<fit::CrossValidationResult> staged_cross_validation;
  std::string global_note;  // why the global fit is not the result, when it is not
  std::string records_dir;                // records mode: the datasets fitted
  std::vector<std::string> verification;  // records mode: re-simulated cases against their records
  bool verification_exact = true;         // every re-simulated case bit for bit its record
  bool paper_resolution = false;          // the runs meet D/h0 <= 0.067 (no waiver)
  std::vector<std::string> figures;       // PNG files written beside the report (relative names)
  fit::ValidityDomain refit_domain;       // the validity domain written into the refit
  double unwaived_d_over_h0_max = 0;      // the start set's D/h0 bound before any waiver
  double runs_recorded_wall_s = 0;        // sum of the runs' own recorded wall times
  int runs_with_recorded_wall = 0, runs_total = 0;
};

// What a refit may be used for, in plain words (the report's first section and
// the coefficient file's "fitness"). For design only when every condition
// holds: paper resolution (no D/h0 waiver), every coefficient fitted (none
// not identifiable or not converged), the leave-one-out errors no worse than
// the published coefficients' on each of NRMSE, f_max, impulse and f_res,
// and, with records, every re-simulated case bit for bit its record.
struct Verdict {
  bool for_design = false;
  std::string use;                   // one sentence: what the file may be used for
  std::vector<std::string> findings;  // the facts the verdict rests on, one per line
};
Verdict JudgeRecalibration(const RecalibrationReport& r);
// The verdict's sentence without its Markdown emphasis (the coefficient
// file's "fitness" and the command's last line).
std::string PlainVerdict(const Verdict& v);

// Markdown. `published` gives the published values (also in the fit result)
// and the names of the coefficients for the global fit.
std::string FormatRecalibrationReport(const RecalibrationReport& r,
                                      const fit::CoefficientSet& published);

}  // namespace impactfit::pipeline
