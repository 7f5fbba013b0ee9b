// The resolution study: how much do the quantities the
// law fits consume change with the grain size D/h0 and the time-step safety
// factor, against the run-to-run scatter of the packing seed?
//
// Cases (inputs from data/campaigns/paper80.csv): T01 (row C23: h0 3 m,
// alpha0 60 deg, L 60 m, n0 0.45, u0 8 m/s), "high" = T01 with alpha0 90 deg
// and u0 12 m/s (row C32, T07), "low" = T01 with u0 2 m/s (row C21, T08);
// the rows are found by their inputs, so the names follow the file.
//
// Runs: preset paper with D = (D/h0) x h0 for each D/h0 at the preset's
// safety factor (0.2), plus the extra safety factors at one D/h0 (0.067 by
// default: the paper preset's own D = h0/15), each for every seed (the same
// seeds at every resolution), 1 OpenMP thread per run and --jobs runs at
// once, the largest estimated cost first (pipeline/campaign_schedule.h). Each
// run is DIR/runs/<case>_Dh<D/h0>_s<safety>_seed<k>.h5 (written atomically);
// a complete file with the same D, safety, seed and time limit is not run
// again (resumable), a file with other settings is.
//
// Quantities per run (pipeline/feature_sources.h, fit/features_extract.h):
// f_max = the first peak f_p of the force (the parabola vertex through the
// raw samples of the peak's top; the peak the loading function's f_p is,
// not the raw sample maximum, which carries the grain noise; runs.csv keeps
// the raw maximum too), t_p its time, T the oscillation period, f_res and
// h_res over the at-rest window, and the impulse, integrated over the same
// window [0, t_common] for every run of a case (t_common = the shortest
// record among them), since a run stopping at rest later collects f_res
// longer (the features' whole-record impulse is in runs.csv). u_m for the
// smoothing width is the published coefficients' (no confined test).
// Statistics and verdicts: bench/resolution_table.h.
//
// Output: a Markdown table per case on `out`, DIR/resolution.csv (one row per
// case x D/h0 x safety) and DIR/runs.csv (one row per run), atomically;
// progress on `err` (one line per finished or resumed run with "k/N runs").
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "impactfit/pipeline/campaign_plan.h"
#include "impactfit/core/error.h"

namespace impactfit::bench {

struct ResolutionStudyConfig {
  std::filesystem::path output_dir = "resolution-study";
  std::vector<std::string> cases{"T01", "high", "low"};
  std::vector<double> d_over_h0{0.2, 0.133, 0.1, 0.067, 0.05};
  std::vector<double> extra_safety{0.1, 0.3};  // run at safety_d_over_h0
  double safety_d_over_h0 = 0.067;
  std::vector<std::uint64_t> seeds{1, 2};
  // --quick: also run every case and seed at the quick preset as it is (its
  // own D, safety factor, output interval and at-rest rule): a row
  // "(quick)" per case, so that quick's error is stated per quantity.
  bool quick_rows = false;
  int jobs = 2;
  std::optional<double> t_end_s;
  bool plan_only = false;
  std::filesystem::path campaign_path;  // empty: the packaged paper80.csv
  // For --plan, as `campaign --plan` (pipeline/campaign_plan.h).
  // The study's runs are paper-sized: the paper preset's figures.
  double ns_per_particle_step = pipeline::DefaultPlanOptions("paper").ns_per_particle_step;
  double steps_ratio = pipeline::DefaultPlanOptions("paper").steps_ratio;

  // "field = value; must be ..." for each violated rule.
  Violations Validate() const;
};

// Runs (or, with plan_only, plans) the study. Returns the exit code: 0, or 1
// when a run failed (the others go on; the table is built from what exists).
// Throws InputError for bad input before anything runs or is written.
int RunResolutionStudy(const ResolutionStudyConfig& config, std::ostream& out, std::ostream& err);

}  // namespace impactfit::bench
