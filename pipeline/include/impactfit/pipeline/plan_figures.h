// The cost model's figures per preset, in one table: the CPU ns per
// particle-step of the preset's runs and the fraction of the upper-bound
// particle-steps its campaign actually runs (runs stop at rest before their
// time limit). Used by CampaignPlanOptions' defaults, `campaign --plan`, the
// `--help` text of --ns-per-particle-step and --steps-ratio, and the
// resolution study's cost estimate. Not used by any run.
//
// Measured on whole paper80 campaigns, nothing else running, on a 2-core
// machine (docs/performance.md, "Campaign wall times"):
//
//   impactfit recalibrate [--preset paper] -o DIR
//   scripts/economy/steps_ratio.py DIR/runs > steps_and_cost.csv
//
// (CPU ns = the runs' CPU time / particle-steps run; steps ratio = steps run
// x particles / upper-bound steps x particles, summed over the cases.)
//  - quick, 60 ns, 0.418: 2 jobs x 1 thread, 5.47e9 particle-steps in 327 s
//    of stepping; 59 cases at rest, 21 at the time limit;
//  - paper, 76 ns, 0.470: --jobs auto (the cases of >= 25,000 grains alone
//    on 2 threads), 1.574e11 particle-steps, 11,959 CPU s; 68 at rest, 12 at
//    the time limit.
// The figure grows with the scene (bigger scenes outgrow the cache, and
// their compacted piles hold more contacts per grain): the engine alone on
// the T01 paper scene's dense phase takes 56-68 ns per particle-step on one
// thread (`build/bin/paper_scene_bench`, docs/performance.md, "The paper's
// scene").
#pragma once

#include <string_view>

namespace impactfit::pipeline {

struct PlanFigures {
  std::string_view preset;
  double ns_per_particle_step;  // CPU ns per particle-step
  double steps_ratio;           // actual / upper-bound particle-steps
};

// One row per preset of impact::Presets(), in the same order.
inline constexpr PlanFigures kPlanFigures[] = {
    {"quick", 60.0, 0.418},
    {"paper", 76.0, 0.470},
};

// The row of `preset`; the first row (quick) for an unknown name.
constexpr const PlanFigures& PlanFiguresOf(std::string_view preset) {
  for (const PlanFigures& f : kPlanFigures)
    if (f.preset == preset) return f;
  return kPlanFigures[0];
}

}  // namespace impactfit::pipeline
