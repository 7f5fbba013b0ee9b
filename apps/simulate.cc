// `impactfit simulate`: one DEM impact run (a campaign case or explicit
// inputs) -> one HDF5 dataset; progress on stderr, summary on stdout.
// Exit 0 done, 1 blow-up (the dataset is still written, stop_reason
// "blow-up") or runtime failure, 2 bad input (nothing written).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/particle_export.h"
#include "impactfit/data/paths.h"
#include "impactfit/pipeline/simulation.h"
#include "report.h"
#include "sim_options.h"

namespace impactfit::apps {
using namespace impactfit::pipeline;  // the steps these options drive
namespace {

struct SimulateConfig {
  std::string case_id, campaign;
  std::string h0, alpha0, u0, n0, L;
  RunOptions run;
  std::string snapshots;
  bool quiet = false;
  bool json = false;
  std::string output;
};

std::filesystem::path SnapshotPath(const std::filesystem::path& output, int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "_snap_%04d.vtk", index);
  return output.parent_path() / (output.stem().string() + buf);
}

data::ParticleRows Rows(const std::vector<dem::ParticleInit>& particles) {
  data::ParticleRows rows;
  for (const auto& p : particles) {
    rows.positions_m.push_back({p.position_m.x, p.position_m.y, p.position_m.z});
    rows.velocities_m_per_s.push_back({p.velocity_m_per_s.x, p.velocity_m_per_s.y, p.velocity_m_per_s.z});
    rows.radii_m.push_back(p.radius_m);
  }
  return rows;
}

int RunSimulate(const SimulateConfig& cfg) {
  Violations v;
  SimulationRequest q;
  auto number = [&v](const std::string& option, const std::string& text) {
    if (text.empty()) {
      v.Add(option + ": required (or give --case)");
      return 0.0;
    }
    try {
      return ParseNumberOption(option, text);
    } catch (const InputError& e) {
      v.Add(e.what());
      return 0.0;
    }
  };
  if (!cfg.case_id.empty()) {
    if (!cfg.h0.empty() || !cfg.alpha0.empty() || !cfg.u0.empty() || !cfg.n0.empty() ||
        !cfg.L.empty())
      throw InputError("--case: give either --case or the inputs --h0 --alpha0 --u0 --n0 --L, not both");
    const std::filesystem::path path =
        cfg.campaign.empty() ? data::DefaultCampaignPath() : std::filesystem::path(cfg.campaign);
    const auto cases = data::ReadCampaign(path);
    const data::CampaignCase& c = data::FindCase(cases, cfg.case_id, path);
    SetCase(c, &q);
  } else {
    if (!cfg.campaign.empty()) v.Add("--campaign: only meaningful with --case");
    q.h0_m = number("--h0", cfg.h0);
    q.alpha0_deg = number("--alpha0", cfg.alpha0);
    q.u0_m_per_s = number("--u0", cfg.u0);
    q.n0 = number("--n0", cfg.n0);
    q.L_m = number("--L", cfg.L);
  }
  ApplyRunOptions(cfg.run, &q, &v);
  double snapshot_dt = 0;
  if (!cfg.snapshots.empty()) {
    try {
      snapshot_dt = ParseNumberOption("--snapshots", cfg.snapshots);
      if (!(snapshot_dt > 0)) v.Add("--snapshots = " + cfg.snapshots + "; must be > 0 (s)");
    } catch (const InputError& e) {
      v.Add(e.what());
    }
  }
  const std::filesystem::path output(cfg.output);
  try {
    std::vector<std::filesystem::path> inputs;
    if (!cfg.case_id.empty())
      inputs.push_back(cfg.campaign.empty() ? data::DefaultCampaignPath()
                                            : std::filesystem::path(cfg.campaign));
    data::CheckOutputFile("-o", output, inputs);
  } catch (const InputError& e) {
    v.Add(e.what());
  }
  v.ThrowIfAny();
  const SimulationPlan plan = PlanSimulation(q);

  impact::RunCallbacks cb;
  const bool tty = ::isatty(2) != 0;
  auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
  if (!cfg.quiet) {
    std::cerr << "simulate " << (q.tag.empty() ? q.id : q.tag + " (" + q.id + ")") << ": preset "
              << plan.preset.name << ", D = " << plan.scene.D_m << " m, "
              << (plan.scene.L_m < q.L_m ? "effective length " + FormatNumber(plan.scene.L_m) +
                                               " of L = " + FormatNumber(q.L_m) + " m, "
                                         : std::string())
              << "about "
              << static_cast<long long>(plan.scene.ExpectedParticleCount())
              << " grains, time limit " << plan.rules.end_time_s << " s; packing...\n";
    cb.progress = [&last, tty](const impact::RunProgress& p) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last < std::chrono::seconds(1)) return;
      last = now;
      std::cerr << ProgressLine(p) << (tty ? "\r" : "\n") << std::flush;
    };
  }
  // Snapshots written so far are removed if the run or its dataset fails.
  data::OutputSet snapshots;
  if (snapshot_dt > 0) {
    cb.snapshot_interval_s = snapshot_dt;
    cb.snapshot = [&output, &q, &snapshots](int index, double t,
                                            const std::vector<dem::ParticleInit>& ps) {
      const std::filesystem::path p = SnapshotPath(output, index);
      data::WriteVtkParticles(p, Rows(ps),
                              "impactfit snapshot " + q.id + " t = " + std::to_string(t) + " s");
      snapshots.Add(p);
    };
  }
  const SimulationOutput out = RunSimulation(plan, cb);
  data::WriteDataset(output, out.dataset);
  snapshots.Keep();
  const SimulationSummary& s = out.summary;
  if (!cfg.quiet) std::cerr << (tty ? "\n" : "") << s.stop_message << '\n';
  if (cfg.json) {
    std::cout << SummaryJson(s).dump(2) << '\n';
  } else {
    TextOut(cfg.quiet) << output.string() << ": " << s.particles << " particles, " << s.steps
                       << " steps of " << s.dt_s << " s, " << dem::ToString(s.stop_reason)
                       << "; f_max = " << s.f_max_kN_per_m << " kN/m at " << s.t_max_s
                       << " s, f_res = " << s.f_res_kN_per_m << " kN/m, h_res = " << s.h_res_m
                       << " m; wall " << s.wall_s << " s (" << s.ns_per_particle_step
                       << " ns/particle-step, " << s.threads << " threads)\n";
  }
  if (s.stop_reason == dem::StopReason::kBlowUp) {
    std::cerr << "error: the run blew up (" << s.stop_message
              << "); the dataset was written with stop_reason \"blow-up\"\n";
    return 1;
  }
  return 0;
}

}  // namespace

void AddSimulateCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<SimulateConfig>();
  CLI::App* cmd = app.add_subcommand("simulate", "Run one DEM impact and write an HDF5 dataset");
  cmd->add_option("--case", cfg->case_id, "Campaign row id (C22) or Table 3 tag (T01)");
  cmd->add_option("--campaign", cfg->campaign, "Campaign file for --case (default: paper80.csv)");
  cmd->add_option("--h0", cfg->h0, "Mass height h0 [m], in (0, 9)");
  cmd->add_option("--alpha0", cfg->alpha0, "Front inclination alpha0 [deg], in (0, 90]");
  cmd->add_option("--u0", cfg->u0, "Initial velocity u0 [m/s], > 0");
  cmd->add_option("--n0", cfg->n0, "Initial porosity n0 (reachable at the resolution)");
  cmd->add_option("--L", cfg->L, "Mass base length L [m], > 0");
  AddRunOptions(cmd, &cfg->run);
  cmd->add_option("--snapshots", cfg->snapshots,
                  "Write VTK particle snapshots every DT seconds (RUN_snap_NNNN.vtk)");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->add_flag("--json", cfg->json, "Print the summary as JSON");
  cmd->add_option("-o,--output", cfg->output, "Output dataset (HDF5)")->required();
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunSimulate(*cfg); }; });
}

}  // namespace impactfit::apps
