// The run options shared by `simulate`, `campaign` and `recalibrate`:
// preset, resolution and numerics overrides, kept as text and parsed
// strictly (option_values.h) so that every error names its option. The
// command line fills a RunOptions (apps/sim_options.h); the pipeline turns
// it into a SimulationRequest.
#pragma once

#include <string>

#include "impactfit/core/error.h"
#include "impactfit/pipeline/option_values.h"
#include "impactfit/pipeline/simulation.h"

namespace impactfit::pipeline {

struct RunOptions {
  std::string preset = "quick";
  std::string D, stiffness_rule, t_end, output_interval, time_step_safety, threads, seed, um, width_factor;
  bool no_stop_at_rest = false;  // run to the time limit (to measure what the at-rest stop saves)
  bool effective_length = false;  // simulate only the front min(L, 30 h0) of the mass
};

// Applies the options to a request; appends a line per problem to *errors.
void ApplyRunOptions(const RunOptions& o, SimulationRequest* request, Violations* errors);

}  // namespace impactfit::pipeline
