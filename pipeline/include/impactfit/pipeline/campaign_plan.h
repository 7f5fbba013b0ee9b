// `impactfit campaign FILE --plan`: what a campaign will cost, before (and
// instead of) running it. One row per selected case with the length of mass
// simulated (L, or less with --effective-length) and the figures of
// EstimateCost (simulation.h): particles, dt_s, the time limit, the
// upper-bound steps (time limit / dt) and particle-steps; then the totals,
// two CPU-time estimates and a wall-time estimate:
//
//   upper bound = sum(particle-steps) x ns per particle-step
//   expected    = upper bound x steps ratio
//   wall        = expected / cores   (this machine's cores, all busy: with
//                 --jobs auto a paper campaign kept 2 cores 195 % busy)
//
// The steps ratio is the measured fraction of the upper-bound particle-steps
// that runs actually take, because they stop at rest before the time limit:
// sum over cases of (steps run x particles) / sum of (upper-bound steps x
// particles). Measured on the whole paper80 campaign at each preset: quick
// 0.418, paper 0.470 (plan_figures.h).
//
// The default figures per preset (ns per particle-step, steps ratio) and
// where they were measured: plan_figures.h.
// `--ns-per-particle-step` replaces the default with one figure.
// The confined tests (one per porosity) are listed but not costed: a few per
// cent of a campaign (docs/campaign.md).
#pragma once

#include <optional>

#include <ostream>
#include <string>

#include "impactfit/pipeline/campaign_run.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/pipeline/plan_figures.h"
#include "impactfit/pipeline/run_options.h"

namespace impactfit::pipeline {

struct CampaignPlanOptions {
  // CPU ns per particle-step (campaign --plan: the preset's default)
  double ns_per_particle_step = kPlanFigures[0].ns_per_particle_step;
  double steps_ratio = kPlanFigures[0].steps_ratio;  // actual / upper-bound particle-steps
};

// A preset's plan figures (plan_figures.h); the first row's for an unknown name.
CampaignPlanOptions DefaultPlanOptions(const std::string& preset);

// Totals of a plan (for tests and callers).
struct CampaignPlanTotals {
  double particles = 0, steps_upper_bound = 0, particle_steps_upper_bound = 0;
  double cpu_s_upper_bound = 0, cpu_s_expected = 0;
};

CampaignPlanTotals PlanTotals(const CampaignSetup& setup, const CampaignPlanOptions& options);

// The expected CPU seconds of one case's run with `run`'s options (preset,
// time-step safety, D, ...): the planner's particle-steps (EstimateCost) x
// the preset's ns per particle-step x its steps ratio, the figure whose sum
// is `--plan`'s expected CPU time. nullopt (the reason in *why) when the
// run cannot be planned (e.g. u0 above the step-travel limit). Throws
// InputError for options that are invalid whatever the case.
std::optional<double> ExpectedCpuSeconds(const fit::ImpactCase& c, const RunOptions& run,
                                         std::string* why = nullptr);

// Prints the table and the totals; writes no file.
void PrintCampaignPlan(const CampaignSetup& setup, const CampaignPlanOptions& options,
                       std::ostream& out);

}  // namespace impactfit::pipeline
