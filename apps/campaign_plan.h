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
// 0.418 (80 cases, 59 at rest, 21 at the time limit), paper 0.470
// (68 at rest, 12 at the time limit; docs/performance.md,
// "Campaign wall times").
//
// The ns per particle-step default depends on the preset, because the cost
// per particle-step grows with the scene (bigger scenes outgrow the cache,
// and their compacted piles hold more contacts per grain):
//  - quick, 60: the CPU cost measured on that same quick campaign:
//    5.47e9 particle-steps in 327 s of stepping (sum of the runs'
//    run_wall_s with 2 jobs x 1 thread on an idle 2-core machine); its
//    scenes hold 3,500-20,000 grains;
//  - paper, 76: the whole paper campaign at the preset's
//    default time step, --jobs auto on 2 cores (the 71 cases of >= 25,000
//    grains alone on 2 threads): 1.574e11 particle-steps, 11,959 CPU s,
//    1 h 42 min wall (docs/performance.md, "Campaign wall times"); the
//    same campaign with 2 jobs x 1 thread cost 111 (17,203 CPU s,
//    2 h 26 min; per case 53-162 ns).
// `--ns-per-particle-step` replaces the default with one figure.
// The confined tests (one per porosity) are listed but not costed: a few per
// cent of a campaign (docs/campaign.md).
#pragma once

#include <ostream>
#include <string>

#include "campaign_run.h"

namespace impactfit::apps {

struct CampaignPlanOptions {
  double ns_per_particle_step = 60.0;   // CPU ns per particle-step (campaign --plan: the preset's default)
  double steps_ratio = 0.418;           // actual / upper-bound particle-steps
};

// A preset's plan figures (above), from the preset table's
// plan_ns_per_particle_step and plan_steps_ratio: quick 60 ns and 0.418,
// paper 76 ns and 0.470; the struct's defaults for an unknown name.
CampaignPlanOptions DefaultPlanOptions(const std::string& preset);

// Totals of a plan (for tests and callers).
struct CampaignPlanTotals {
  double particles = 0, steps_upper_bound = 0, particle_steps_upper_bound = 0;
  double cpu_s_upper_bound = 0, cpu_s_expected = 0;
};

CampaignPlanTotals PlanTotals(const CampaignSetup& setup, const CampaignPlanOptions& options);

// Prints the table and the totals; writes no file.
void PrintCampaignPlan(const CampaignSetup& setup, const CampaignPlanOptions& options,
                       std::ostream& out);

}  // namespace impactfit::apps
