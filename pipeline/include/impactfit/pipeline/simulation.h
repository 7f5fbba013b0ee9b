// Shared glue of `simulate` and `campaign`: a request (case inputs + preset +
// overrides) -> a validated plan (scene, impact settings, stop rules) -> a
// run (impact::RunImpact) -> a data::Dataset holding every input and setting
// (config), the time series (data::DemRecorder), the deposit, h_res, the
// initial packing with velocities, the stop reason, and a summary.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "impactfit/data/campaign_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/dem/config.h"
#include "impactfit/dem/engine.h"
#include "impactfit/impact/impact_run.h"
#include "impactfit/impact/presets.h"
#include "impactfit/scene/scene_config.h"

namespace impactfit::pipeline {

struct SimulationRequest {
  std::string id = "explicit";  // campaign row id, or "explicit"
  std::string tag;              // Table 3 tag, if any
  double h0_m = 0, alpha0_deg = 0, u0_m_per_s = 0, n0 = 0, L_m = 0;
  std::string preset = "quick";
  std::optional<double> D_m;
  std::optional<dem::StiffnessRule> stiffness_rule;
  std::optional<double> t_end_s;
  std::optional<double> output_interval_s;  // overrides the preset's (e.g. 0.5 ms for a lab-scale run)
  // Overrides the preset's time-step safety factor, dt = safety·sqrt(m_min/k_max)
  // (dem/config.h); (0, 0.5]: a contact then lasts at least pi/(sqrt(2)·0.5)
  // = 4.4 steps, fewer would not resolve the linear spring (the resolution
  // study, bench/resolution_study.cc, varies it).
  std::optional<double> time_step_safety;
  // Overrides the channel width b = factor·D (the paper's 8, scene_config.h);
  // the lateral walls are smooth, so f = F_x/b is per unit width at any b, and
  // a narrower channel is an economy (docs/economy.md, Scene economy).
  std::optional<double> width_factor;
  bool stop_at_rest = true;
  // --effective-length: simulate only the front min(L, preset factor x h0)
  // of the mass (impact/presets.h); L_m stays the case's nominal length.
  bool effective_length = false;  // false: the preset's at-rest rule is disabled, the run goes to its time limit
  int threads = 0;  // 0: OpenMP's default
  std::uint64_t seed = 1;
  std::optional<double> u_m_m_per_s;  // measured compression-wave velocity, recorded if given
  std::string u_m_source;             // where u_m comes from ("--um", "confined test ..."), recorded if given
};

// Copies a campaign row's id, tag and five inputs into `request`.
void SetCase(const data::CampaignCase& c, SimulationRequest* request);

struct SimulationPlan {
  SimulationRequest request;
  impact::Preset preset;
  scene::SceneConfig scene;
  impact::ImpactSettings settings;
  dem::StopRules rules;
};

// The largest time-step safety factor a request may set.
inline constexpr double kMaxTimeStepSafety = 0.5;
// The channel widths a request may set, in D: at least ~2 of the largest
// grains (D_max = 1.41 D) side by side; at most twice the paper's 8 D.
inline constexpr double kMinWidthFactor = 3.0;
inline constexpr double kMaxWidthFactor = 16.0;

// The most a grain may travel at u0 in one time step, as a fraction of the
// smallest grain radius: u0 dt <= 0.1 r_min. A head-on contact then stays
// near the 0.4 r overlap guard; dt scales with D, so the bound on u0 does
// not depend on D (about 86 m/s at the quick preset's safety 0.3). Faster,
// the first step would carry grains through the wall before any contact
// is seen.
inline constexpr double kMaxStepTravelFraction = 0.1;

// Throws InputError with one line per problem (field, value, accepted range),
// including u0 above the step-travel limit (kMaxStepTravelFraction).
SimulationPlan PlanSimulation(const SimulationRequest& request);

// What a planned run will cost, before it runs, so that `campaign` can start
// the largest cases first. particles = the grain count the packing will hold
// (scene::SceneConfig::ExpectedParticleCount); dt_s = the engine's own rule
// time_step_safety·sqrt(m(r_min)/k_max) (dem/src/engine_setup.cc) over the extreme
// grain sizes; steps = end_time_s / dt_s, an upper bound (a run that comes to
// rest stops sooner); particle_steps = particles × steps, the cost measure
// (the engine's cost per particle-step is about constant, docs/campaign.md).
struct CostEstimate {
  double particles = 0, dt_s = 0, steps = 0, particle_steps = 0;
};
CostEstimate EstimateCost(const SimulationPlan& plan);

struct SimulationSummary {
  std::size_t particles = 0;
  std::int64_t steps = 0;
  // wall_s = pack_s + step_s: the packing (scene::BuildScene) and the
  // stepping (impact::RunImpact's Run with its sampling; the engine's
  // construction is in neither). ns_per_particle_step and
  // step_ns_per_particle_step are both step_s / (particles x steps).
  double dt_s = 0, wall_s = 0, ns_per_particle_step = 0;
  double pack_s = 0, step_s = 0, step_ns_per_particle_step = 0;
  int threads = 1;
  dem::StopReason stop_reason = dem::StopReason::kTimeLimit;
  std::string stop_message;
  double f_max_kN_per_m = 0, t_max_s = 0, f_res_kN_per_m = 0, h_res_m = 0;
  double porosity = 0;
  double energy_audit_error = 0;  // largest |closure error| / (gravity work + initial KE)
};

struct SimulationOutput {
  data::Dataset dataset;
  SimulationSummary summary;
};

SimulationOutput RunSimulation(const SimulationPlan& plan, const impact::RunCallbacks& callbacks);

// The --json summary: exactly the keys of README, `impactfit simulate`.
nlohmann::json SummaryJson(const SimulationSummary& s);

// A progress line "t = 1.23 / 4.60 s (27 %), ETA 12 s, 5,123 particles, 64 ns/particle-step".
std::string ProgressLine(const impact::RunProgress& p);

}  // namespace impactfit::pipeline
