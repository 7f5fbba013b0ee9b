#include "sim_options.h"

#include <cmath>

#include "case_options.h"
#include "impactfit/core/format.h"
#include "impactfit/core/error.h"

namespace impactfit::apps {
using namespace impactfit::pipeline;  // the steps these options drive

void AddRunOptions(CLI::App* cmd, RunOptions* o) {
  cmd->add_option("--preset", o->preset,
                  "Resolution and numerics: " + impact::PresetNames() + " (default quick)")
      ->type_name("NAME");
  cmd->add_option("--D", o->D, "Mean grain diameter [m] (overrides the preset)")
      ->type_name("M");
  cmd->add_option("--stiffness-rule", o->stiffness_rule,
                  "Contact stiffness rule: series, mean or constant (default series)")
      ->type_name("RULE");
  cmd->add_option("--t-end", o->t_end, "Time limit [s] (default: the preset's rule)")
      ->type_name("S");
  cmd->add_option("--output-interval", o->output_interval,
                  "Recording interval [s]: each sample averages this interval (default: the preset's)")
      ->type_name("S");
  std::string safeties;
  for (const impact::Preset& p : impact::Presets())
    safeties += (safeties.empty() ? "" : ", ") + p.name + " " + FormatNumber(p.time_step_safety);
  cmd->add_option("--time-step-safety", o->time_step_safety,
                  "Time-step safety factor, dt = factor x sqrt(m_min/k_max), in (0, 0.5] "
                  "(default: the preset's, " + safeties + "); impact runs only, not the confined tests")
      ->type_name("X");
  cmd->add_option("--threads", o->threads, "OpenMP threads per run, in [0, 1024] (0: all cores)")
      ->type_name("N");
  cmd->add_option("--seed", o->seed, "Packing seed (default 1)")
      ->type_name("N");
  cmd->add_option("--um", o->um,
                  "Measured compression-wave velocity u_m [m/s], recorded in the dataset")
      ->type_name("M/S");
  cmd->add_option("--width-factor", o->width_factor,
                  "Channel width b = factor x D, in [" + FormatNumber(kMinWidthFactor) + ", " +
                      FormatNumber(kMaxWidthFactor) +
                      "] (default 8, the paper's; narrower is an economy, docs/economy.md, "
                      "Scene economy)")
      ->type_name("X");
  cmd->add_flag("--no-stop-at-rest", o->no_stop_at_rest,
                "Run to the time limit even once the mass is at rest (default: stop at rest)");
  cmd->add_flag("--effective-length", o->effective_length,
                "Simulate only the front min(L, 30 h0) of a long mass (opt-in economy; "
                "docs/economy.md, Scene economy)");
}

}  // namespace impactfit::apps
