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

namespace impactfit::apps {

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
  std::optional<fit::GlobalFitResult> global;
};

// Markdown. `published` gives the published values (also in the fit result)
// and the names of the coefficients for the global fit.
std::string FormatRecalibrationReport(const RecalibrationReport& r,
                                      const fit::CoefficientSet& published);

}  // namespace impactfit::apps
