// `impactfit recalibrate --adaptive --budget DURATION`: a recalibration that
// chooses its own DEM cases (docs/next-cases.md). In one output folder DIR:
//
//   1. seed:   a space-filling pool of candidate cases in the envelope
//              (fit::SpaceFillingCases), each costed by the campaign
//              planner; the seed takes `seed_cases` of them spread over
//              (Fr0, alpha0, n0) and cheap (fit::CheapSpaceFillingSeed);
//   2. round:  DIR/campaign.csv (every case chosen so far) is run into
//              DIR/runs/ (complete runs are reused), the features extracted
//              and the laws fitted into DIR/rounds/<k>/ (features.csv,
//              coefficients.json with its covariance);
//   3. design: the next batch by D-optimal gain per CPU second
//              (fit::ProposeDesign) among the candidates not yet run, within
//              what is left of the wall-time budget on `cores` cores, less
//              the reserve for the final analysis; back to 2 until no
//              candidate fits;
//   4. final:  the standard recalibration of every run (global fit,
//              leave-one-out, verdict, report.md) into DIR, plus
//              DIR/rounds.csv and DIR/adaptive.md: per round the cases, the
//              CPU the runs recorded, the wall time, every coefficient's
//              95 % interval width and, where reference records are given
//              (the bundled paper-resolution records at the paper preset),
//              each width against the reference fit's and the errors on the
//              reference cases (held out: none of them is run).
//
// Resumable: with resume, an existing DIR/campaign.csv is the design so far
// (its complete runs are reused) and the rounds go on from it; the budget
// counts from the new start.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

#include "impactfit/fit/design.h"
#include "impactfit/pipeline/campaign.h"
#include "impactfit/pipeline/recalibration.h"
#include "impactfit/core/error.h"

namespace impactfit::pipeline {

struct AdaptiveConfig {
  double budget_wall_s = 1800;  // > 0
  int seed_cases = 8;           // >= 3
  int batch = 0;                // cases per round; 0: two per core
  int pool = 1024;              // candidates
  std::uint64_t pool_seed = 1;
  fit::DesignDomain domain;     // ranges of the candidates
  // Held back from the budget for the final analysis (global fit and
  // leave-one-out): this fraction of the budget, at least `min_reserve_s`
  // (or 30 % of a budget too short for that).
  double reserve_fraction = 0.12;
  double min_reserve_s = 60;
  unsigned cores = 1;
  CampaignConfig campaign;      // run options, jobs, resume; file/output set by the loop
  bool global = true;           // the final estimator
  bool cross_validate = true;
  // Reference records (e.g. the bundled paper80 at the paper preset) whose
  // staged fit gives the reference widths and whose cases are scored as
  // held out; empty: none.
  std::filesystem::path reference_records;

  Violations Validate() const;
};

// Runs the loop and the final analysis (progress lines to `log`; *report
// filled as `recalibrate` fills it); returns the exit code (0, or 1 when a
// run failed). Throws InputError before any run for bad options.
int RunAdaptiveRecalibration(const AdaptiveConfig& cfg, RecalibrationContext ctx,
                             RecalibrationReport* report, std::ostream& log);

}  // namespace impactfit::pipeline
