// Option parsing shared by `simulate` and `campaign`: preset, resolution and
// numerics overrides, kept as text and parsed strictly so that every error
// names its option.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "simulation.h"

namespace impactfit::apps {

// The most threads a run, and the most jobs a campaign, may ask for (every
// command: simulate, campaign, recalibrate, wave-speed).
inline constexpr int kMaxThreads = 1024;

struct RunOptions {
  std::string preset = "quick";
  std::string D, stiffness_rule, t_end, output_interval, time_step_safety, threads, seed, um, width_factor;
  bool no_stop_at_rest = false;
  bool effective_length = false;  // simulate only the front min(L, 30 h0) of the mass  // run to the time limit (to measure what the at-rest stop saves)
};

// Adds --preset --D --stiffness-rule --t-end --output-interval --time-step-safety --threads --seed --um
// --width-factor --no-stop-at-rest --effective-length.
void AddRunOptions(CLI::App* cmd, RunOptions* o);

// Applies the options to a request; appends a line per problem to *errors.
void ApplyRunOptions(const RunOptions& o, SimulationRequest* request, Violations* errors);

}  // namespace impactfit::apps
