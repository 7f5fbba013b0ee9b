// Running an impact (the file-free part of `impactfit simulate`): build the
// engine from a scene (impact_setup.h), step it until the mass is at rest or
// the time limit, report each sample to a sink and to a progress callback,
// hand particle snapshots to a callback, and derive from the final state:
//
// - the deposit's free-surface profile: bins of width D along x, from the
//   rearmost grain to the obstacle; in each bin, the largest z + r of the
//   grains whose centres lie in it (0 for an empty bin). Grains above the
//   obstacle top H or downstream of it (x > 0, thrown over) are left out;
// - h_res and f_res: the means of the contact height h(t) and of the obstacle
//   force per width over the residual window, which is the at-rest window
//   (the last at_rest_duration_s of the run) when the run stopped at rest,
//   otherwise the last 10 % of the samples (at least one).
// Knows nothing of files: data/ records the samples, apps/ writes them.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "impactfit/dem/config.h"
#include "impactfit/dem/engine.h"
#include "impactfit/dem/record_sink.h"
#include "impactfit/impact/impact_setup.h"
#include "impactfit/scene/scene.h"

namespace impactfit::impact {

struct RunProgress {
  double time_s = 0;      // simulated
  double end_time_s = 0;  // the time limit
  double wall_s = 0;      // since the engine started stepping
  std::size_t particles = 0;
  std::int64_t steps = 0;
  double ns_per_particle_step = 0;  // wall time / (particles x steps)
};

struct RunCallbacks {
  std::function<void(const RunProgress&)> progress;  // after every sample
  // Snapshots at t = 0 and then every snapshot_interval_s of simulated time
  // (0: none), taken at the first sample ending within half an output
  // interval of each multiple; index 0, 1, 2, ...; particles in packing order.
  double snapshot_interval_s = 0;
  std::function<void(int index, double time_s, const std::vector<dem::ParticleInit>& particles)>
      snapshot;
};

struct ImpactRunResult {
  dem::RunSummary summary;
  double wall_s = 0;  // stepping only (engine construction excluded)
  std::size_t particles = 0;
  double ns_per_particle_step = 0;
  int threads = 1;               // OpenMP threads the engine used
  double channel_width_m = 0;    // b
  double initial_kinetic_J = 0;  // sum 1/2 m u0^2
  std::vector<dem::ParticleInit> initial;      // t = 0, packing order
  std::vector<dem::ParticleInit> final_state;  // at summary.time_s, packing order
  std::vector<double> deposit_x_m, deposit_z_m;  // bin centres, free surface
  double residual_window_s = 0;  // length of the window behind h_res and f_res
  // Start of that window [s]: when stopped at rest, the time from which the
  // mass has been at rest (t_rest, within the recorded samples' span).
  double residual_from_s = 0;
  double h_res_m = 0;
  double f_res_kN_per_m = 0;
};

// Throws InputError for invalid settings or stop rules; a blow-up is a
// result (summary.reason == kBlowUp). `sink` may be null.
ImpactRunResult RunImpact(const scene::Scene& scene, const ImpactSettings& settings,
                          const dem::StopRules& rules, dem::RecordSink* sink,
                          const RunCallbacks& callbacks = {});

// The deposit profile of a set of grains (see the essay); exposed for tests.
void DepositProfile(const std::vector<dem::ParticleInit>& grains, double bin_width_m,
                    double obstacle_height_m, std::vector<double>* x_m, std::vector<double>* z_m);

}  // namespace impactfit::impact
