// The campaign runner behind `impactfit campaign`, callable by other
// commands (`recalibrate`) without going through the command line.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "impactfit/core/error.h"
#include "impactfit/data/campaign_file.h"
#include "sim_options.h"

namespace impactfit::apps {

struct CampaignConfig {
  std::string file;    // campaign CSV
  std::string cases;   // comma-separated ids or tags; empty = all
  std::string output;  // folder: <id>.h5 per case + index.csv
  RunOptions run;
  std::string jobs = "1";
  bool resume = false;
  bool mpi = false;  // distribute the cases over MPI ranks (campaign_mpi.cc)
  // --plan: print the cost of every case and the totals (campaign_plan.h), run nothing.
  bool plan = false;
  std::string ns_per_particle_step, steps_ratio;  // --plan's CPU-time figures (text, parsed strictly)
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

}  // namespace impactfit::apps
