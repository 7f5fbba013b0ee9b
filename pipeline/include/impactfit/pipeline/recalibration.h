// The recalibration chain behind `impactfit recalibrate`, as callable steps
// over one output folder (default recalibration-<preset>/):
//
//   1. the runs:  RunCampaign (campaign.h: a campaign CSV into DIR/runs/),
//                 or records already made, a few of them re-simulated and
//                 compared bit for bit (VerifyRecords);
//   2. records:   CompleteRuns (the complete datasets of a folder for the
//                 selected cases) -> ExtractFeatures (per-case features,
//                 DIR/features.csv);
//   3. fit:       FitRecalibration (the seven laws, 18 coefficients with
//                 uncertainty; DIR/coefficients.json);
//   4. validate:  ValidateRecalibration (the global fit of the 18 to the
//                 curves, and the leave-one-case-out validation;
//                 DIR/cross_validation.csv, DIR/coefficients_staged.json);
//   5. report:    WriteRecalibrationResult (the verdict into
//                 coefficients.json, figures, DIR/report.md).
//
// Each step takes what the earlier ones produced, writes its files
// atomically, fills its part of the RecalibrationReport
// (recalibration_report.h), and writes its progress lines to `log` (the
// command passes stdout). A loop (run a design, fit, propose the next batch)
// calls them in turn with its own folders.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "impactfit/data/dataset.h"
#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/features.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/pipeline/feature_sources.h"
#include "impactfit/pipeline/recalibration_report.h"
#include "impactfit/pipeline/run_options.h"

namespace impactfit::pipeline {

// What the steps after the runs share.
struct RecalibrationContext {
  fit::LawFitOptions options;
  // The start coefficients (the published ones by default), with
  // contact_height_shape resolved. With `waived`, its domain's D/h0 bound is
  // lifted for choosing the cases; the refit keeps the report's
  // unwaived_d_over_h0_max.
  fit::CoefficientSet published;
  std::string waived;  // "D/h0 <= ... waived: ...", empty at paper resolution
  std::string preset;  // of the runs, for the refit's source line
  std::filesystem::path campaign_path, dir, runs;
  int jobs = 1;  // threads of the feature extraction and of the leave-one-out folds
};

// The D/h0 waiver of a preset coarser than the paper's resolution: the
// quick preset runs at D/h0 = 1/6, coarser than the domain's bound, which
// would leave every quick case out. Returns the waiver text (empty for
// `paper` or an unbounded domain) and lifts the bound of *start to 1.
std::string WaiveResolutionBound(const std::string& preset, fit::CoefficientSet* start);

// ---- 1. records mode --------------------------------------------------------

// The run options that made a record, from its /config (the keys `simulate`
// writes), so that it can be run again with the same settings.
RunOptions RunOptionsOfRecord(const data::Dataset& ds);

// Re-simulates the `count` cheapest of `ids` (by the campaign planner's
// estimate) with the settings each record was made with, into verify_dir,
// and compares each with its record (a re-simulation already there is
// reused). Returns the report lines.
std::vector<std::string> VerifyRecords(const std::vector<std::string>& ids,
                                       const std::filesystem::path& records,
                                       const std::filesystem::path& campaign_path,
                                       const std::filesystem::path& verify_dir, int count,
                                       std::vector<std::string>* failures, bool* all_exact,
                                       std::ostream& log);

// ---- 2. records from a folder -----------------------------------------------

// The complete datasets `runs`/<id>.h5 of the cases `cases` selects in the
// campaign (all when empty); every other selected case is a line of
// report->failed_runs; sets report->cases_selected.
std::vector<std::filesystem::path> CompleteRuns(const std::filesystem::path& campaign_path,
                                                const std::string& cases,
                                                const std::filesystem::path& runs,
                                                RecalibrationReport* report);

// The features of `files`, extracted by ctx.jobs threads with the context's
// start coefficients, u_m and contact height; a file that fails is dropped
// from *files (kept aligned with the result) and listed in
// report->failed_runs (and as a warning on stderr). Writes
// ctx.dir/features.csv. Throws std::runtime_error for fewer than 3 cases.
std::vector<fit::CaseFeatures> ExtractFeatures(const RecalibrationContext& ctx,
                                               std::vector<std::filesystem::path>* files,
                                               RecalibrationReport* report, std::ostream& log);

// ---- 3. fit -----------------------------------------------------------------

// The staged law fits of the 18 coefficients to the cases and their curves
// (report->fit); writes ctx.dir/coefficients.json (fitness "validation not
// finished") and returns the refit set with its curves.
struct FitOutcome {
  CaseCurves curves;           // the records of `cases`, aligned with them
  fit::CoefficientSet refit;   // what coefficients.json holds
};
FitOutcome FitRecalibration(const RecalibrationContext& ctx,
                            const std::vector<fit::CaseFeatures>& cases,
                            const std::vector<std::filesystem::path>& files,
                            RecalibrationReport* report, std::ostream& log);

// ---- 4. validate ------------------------------------------------------------

// With `global`: the global fit of the 18 coefficients to the curves, from
// the staged fit; when it converges with a covariance it becomes the result
// (report->fit, fit->refit; the staged fit is written beside it as
// coefficients_staged.json). With `cross_validate`: the leave-one-case-out
// validation (report->cross_validation, report->coverage,
// cross_validation.csv).
void ValidateRecalibration(const RecalibrationContext& ctx,
                           const std::vector<fit::CaseFeatures>& cases, bool global,
                           bool cross_validate, FitOutcome* fit, RecalibrationReport* report,
                           std::ostream& log);

// ---- 5. report --------------------------------------------------------------

// The runs' own recorded wall times (report->runs_recorded_wall_s ...).
void AddRecordedRunCosts(const std::vector<std::filesystem::path>& files,
                         RecalibrationReport* report);

// Writes the verdict (JudgeRecalibration) into ctx.dir/coefficients.json
// as its fitness.
void WriteVerdict(const RecalibrationContext& ctx, const RecalibrationReport& report,
                  fit::CoefficientSet* refit);

// Draws the figures (laws.png, loo.png; a warning on stderr when it cannot)
// and writes ctx.dir/report.md; returns its path.
std::filesystem::path WriteRecalibrationReport(const RecalibrationContext& ctx,
                                               RecalibrationReport* report);

}  // namespace impactfit::pipeline
