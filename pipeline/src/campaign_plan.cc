#include "impactfit/pipeline/campaign_plan.h"

#include <cstdio>
#include <string>

#include "impactfit/core/format.h"
#include "impactfit/impact/presets.h"
#include "impactfit/scene/scene_config.h"

namespace impactfit::pipeline {
namespace {

// " (12.3 min)" / " (2.05 h)" after a number of seconds, nothing below 2 minutes.
std::string Duration(double s) {
  if (s < 120) return "";
  if (s < 7200) return Printf(" (%.1f min)", s / 60);
  return Printf(" (%.2f h)", s / 3600);
}

}  // namespace

CampaignPlanOptions DefaultPlanOptions(const std::string& preset) {
  const PlanFigures& f = PlanFiguresOf(preset);
  CampaignPlanOptions o;
  o.ns_per_particle_step = f.ns_per_particle_step;
  o.steps_ratio = f.steps_ratio;
  return o;
}

CampaignPlanTotals PlanTotals(const CampaignSetup& setup, const CampaignPlanOptions& options) {
  CampaignPlanTotals t;
  for (const CostEstimate& c : setup.costs) {
    t.particles += c.particles;
    t.steps_upper_bound += c.steps;
    t.particle_steps_upper_bound += c.particle_steps;
  }
  t.cpu_s_upper_bound = t.particle_steps_upper_bound * options.ns_per_particle_step * 1e-9;
  t.cpu_s_expected = t.cpu_s_upper_bound * options.steps_ratio;
  return t;
}

void PrintCampaignPlan(const CampaignSetup& setup, const CampaignPlanOptions& options,
                       std::ostream& out) {
  out << "plan of campaign " << setup.campaign_path.filename().string() << ": "
      << setup.cases.size() << " case(s), preset " << setup.preset << " (nothing is run)\n";
  out << Printf("%-6s %-4s %7s %10s %10s %9s %10s %12s\n", "id", "tag", "L_sim_m", "particles",
                "dt_s", "t_limit_s", "steps_ub", "part_steps_ub");
  for (std::size_t i = 0; i < setup.cases.size(); ++i) {
    const CostEstimate& c = setup.costs[i];
    out << Printf("%-6s %-4s %7.4g %10.0f %10.3e %9.3f %10.0f %12.4e\n", setup.cases[i].id.c_str(),
                  setup.cases[i].tag.empty() ? "-" : setup.cases[i].tag.c_str(),
                  setup.plans[i].scene.L_m, c.particles, c.dt_s, setup.plans[i].rules.end_time_s,
                  c.steps, c.particle_steps);
  }
  const CampaignPlanTotals t = PlanTotals(setup, options);
  out << Printf("total: %zu case(s), %.0f particles, %.4e steps, %.4e particle-steps (upper "
                "bound: every case runs to its time limit)\n",
                setup.cases.size(), t.particles, t.steps_upper_bound, t.particle_steps_upper_bound);
  if (setup.user_um_m_per_s) {
    out << "confined tests: none (--um)\n";
  } else {
    std::string n0s;
    for (const auto& c : setup.confined) n0s += (n0s.empty() ? "" : ", ") + FormatNumber(c.scene.n0);
    out << "confined tests: " << setup.confined.size() << " (n0 = " << n0s
        << "), not in the totals (a few per cent of a campaign)\n";
  }
  out << Printf("cpu time, upper bound: %.4e particle-steps x %g ns = %.0f s%s\n",
                t.particle_steps_upper_bound, options.ns_per_particle_step, t.cpu_s_upper_bound,
                Duration(t.cpu_s_upper_bound).c_str());
  out << Printf("cpu time, expected: x %g (steps ratio: runs stop at rest) = %.0f s%s\n",
                options.steps_ratio, t.cpu_s_expected, Duration(t.cpu_s_expected).c_str());
  const double wall_s = t.cpu_s_expected / setup.cores;
  out << Printf("wall time, expected: on %d free core(s) with --jobs auto about cpu / %d = %.0f s%s\n",
                setup.cores, setup.cores, wall_s, Duration(wall_s).c_str());
}

std::optional<double> ExpectedCpuSeconds(const fit::ImpactCase& c, const RunOptions& run,
                                         std::string* why) {
  SimulationRequest r;
  r.h0_m = c.h0_m;
  r.alpha0_deg = c.alpha0_deg;
  r.u0_m_per_s = c.u0_m_per_s;
  r.n0 = c.n0;
  r.L_m = c.L_m.value_or(0.0);
  Violations v;
  ApplyRunOptions(run, &r, &v);
  v.ThrowIfAny();
  const CampaignPlanOptions plan = DefaultPlanOptions(run.preset);
  try {
    const CostEstimate e = EstimateCost(PlanSimulation(r));
    return e.particle_steps * plan.ns_per_particle_step * 1e-9 * plan.steps_ratio;
  } catch (const InputError& e) {
    if (why) *why = e.what();
    return std::nullopt;
  }
}

}  // namespace impactfit::pipeline
