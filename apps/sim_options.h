// The command-line side of the run options shared by `simulate`, `campaign`
// and `recalibrate` (the options themselves: pipeline/run_options.h).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "impactfit/pipeline/run_options.h"

namespace impactfit::apps {

using pipeline::kMaxThreads;
using pipeline::RunOptions;

// Adds --preset --D --stiffness-rule --t-end --output-interval --time-step-safety --threads --seed --um
// --width-factor --no-stop-at-rest --effective-length.
void AddRunOptions(CLI::App* cmd, RunOptions* o);

}  // namespace impactfit::apps
