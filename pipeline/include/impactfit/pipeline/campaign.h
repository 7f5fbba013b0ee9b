// The campaign runner behind `impactfit campaign`, callable by other
// commands (`recalibrate`) without going through the command line.
#pragma once

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "impactfit/core/error.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/pipeline/run_options.h"

namespace impactfit::pipeline {

// `--jobs auto` (the default): a case of at least this many planned grains
// runs alone on all cores, the smaller cases and the confined tests one per
// core, `cores` at once. Measured (docs/campaign.md, "Scheduling"): on
// 2 cores two 1-thread runs at once against two 2-thread runs one after the
// other, the 2-thread runs take 14-22 % less wall at 31,000-48,500 grains
// (paper C19, C16), 7-8 % less at 7,600-15,700, the same at 19,500 (quick
// C69), 7-18 % more at 3,600-5,100 (paper C65, quick C23).
inline constexpr double kWideCaseParticles = 25000;

struct CampaignConfig {
  std::string file;    // campaign CSV
  std::string cases;   // comma-separated ids or tags; empty = all
  std::string output;  // folder: <id>.h5 per case + index.csv
  RunOptions run;
  std::string jobs = "auto";  // "auto" or a whole number >= 1
  double wide_particles = kWideCaseParticles;  // --jobs auto's threshold (not an option: tests lower it)
  bool resume = false;
  // --force-resume: --resume even when finished cases were run with other
  // options (the mismatch check is skipped; the folder then mixes them).
  bool force_resume = false;
  bool mpi = false;  // distribute the cases over MPI ranks (campaign_mpi.cc)
  // --plan: print the cost of every case and the totals (campaign_plan.h), run nothing.
  bool plan = false;
  std::string ns_per_particle_step, steps_ratio;  // --plan's CPU-time figures (text, parsed strictly)
  // The progress lines and notes (the header, one line per task, the index
  // paths); a stream that drops them for --quiet. The plan (--plan) and the
  // errors are not progress: they go to standard output and error.
  std::ostream* log = &std::cout;
};

// The rows of `all` that `cases` names (comma-separated ids or Table 3 tags,
// duplicates dropped, in the order given); every row when `cases` is empty.
// Each unknown name, or none at all, is a line in *errors.
std::vector<data::CampaignCase> SelectCases(const std::vector<data::CampaignCase>& all,
                                            const std::string& cases,
                                            const std::filesystem::path& campaign_path,
                                            Violations* errors);

// Runs the confined tests (unless --um) and the selected cases, locally with
// --jobs threads or over MPI ranks with --mpi; returns the exit code (0 all
// done, 1 a task failed or blew up). Throws InputError for bad input before
// running anything (with --mpi: on rank 0 only).
int RunCampaign(const CampaignConfig& cfg);

// --plan: validates and plans like RunCampaign, prints the plan, writes nothing.
int PlanCampaign(const CampaignConfig& cfg);

}  // namespace impactfit::pipeline
