// `impactfit campaign FILE.csv [--preset P] [--cases ID,...] -o DIR [--jobs N]
// [--resume] [--um M/S] [--mpi] [--plan]`: the options; the runners are the
// pipeline's (pipeline/campaign.h, where the command's behaviour is described).
#include "impactfit/pipeline/campaign.h"

#include <memory>

#include "commands.h"
#include "impactfit/core/format.h"
#include "impactfit/pipeline/plan_figures.h"
#include "report.h"
#include "sim_options.h"

namespace impactfit::apps {
using namespace impactfit::pipeline;  // the steps these options drive

void AddCampaignCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<CampaignConfig>();
  CLI::App* cmd = app.add_subcommand("campaign", "Run the cases of a campaign file (one HDF5 each)");
  cmd->add_option("file", cfg->file, "Campaign file (CSV, e.g. data/campaigns/paper80.csv)")
      ->required();
  cmd->add_option("--cases", cfg->cases, "Comma-separated row ids or Table 3 tags (default: all)");
  cmd->add_option("-o,--output", cfg->output, "Output folder (created if missing; required unless --plan)");
  cmd->add_option("--jobs", cfg->jobs,
                  "Cases run at once: auto (default: a case of >= 25,000 grains alone on all cores, "
                  "the others one per core) or N (N at once, each on cores/N threads)");
  cmd->add_flag("--resume", cfg->resume,
                "Skip cases whose dataset is already complete (refused if one was run with other "
                "options)");
  cmd->add_flag("--force-resume", cfg->force_resume,
                "--resume even if finished cases were run with other options (keeps them)");
  cmd->add_flag("--mpi", cfg->mpi,
                "Distribute the cases over MPI ranks (run under mpirun/srun; rank 0 coordinates)");
  cmd->add_flag("--plan", cfg->plan,
                "Print each case's particles, dt, time limit and upper-bound particle-steps and the "
                "campaign's estimated CPU time; run nothing, write nothing");
  std::string ns_defaults, ratio_defaults;  // "quick 60, paper 76" (plan_figures.h)
  for (const PlanFigures& f : kPlanFigures) {
    const std::string sep = ns_defaults.empty() ? "" : ", ";
    ns_defaults += sep + std::string(f.preset) + " " + FormatNumber(f.ns_per_particle_step);
    ratio_defaults += sep + std::string(f.preset) + " " + FormatNumber(f.steps_ratio);
  }
  cmd->add_option("--ns-per-particle-step", cfg->ns_per_particle_step,
                  "With --plan: CPU ns per particle-step (default: the preset's, " + ns_defaults +
                      ", measured on whole campaigns; docs/performance.md)");
  cmd->add_option("--steps-ratio", cfg->steps_ratio,
                  "With --plan: steps run / upper-bound steps, as runs stop at rest (default: the "
                  "preset's, " + ratio_defaults + ", measured on whole campaigns; docs/performance.md)");
  AddRunOptions(cmd, &cfg->run);
  cmd->get_option("--um")->description(
      "Compression-wave velocity u_m [m/s] recorded in every case; skips the confined tests "
      "(default: one confined test per porosity)");
  auto quiet = std::make_shared<bool>(false);
  AddQuietFlag(cmd, quiet.get());
  cmd->callback([cfg, runner, quiet] {
    if (cfg->force_resume) cfg->resume = true;
    cfg->log = &TextOut(*quiet);
    *runner = [cfg] { return RunCampaign(*cfg); };
  });
}

}  // namespace impactfit::apps
