// `impactfit campaign FILE.csv [--preset P] [--cases ID,...] -o DIR [--jobs N]
// [--resume] [--um M/S] [--mpi]`: runs the cases of a campaign file, one
// dataset per case (DIR/<id>.h5, written atomically) and an index
// (DIR/index.csv, rewritten atomically after every case), with a one-line
// summary per finished case.
//
// u_m: unless --um is given, the confined test (`wave-speed`, same code,
// confined_run.h) runs once for each porosity n0 of the selected cases, at
// the campaign's preset, before the cases of that porosity; its result goes
// to DIR/wave_speed/n0_<n0>.json (index DIR/wave_speed/index.csv) and its
// impulse estimate into every such case's config as u_m_m_per_s, with
// u_m_source. --um M/S records that value instead and runs no confined test.
//
// Scheduling (campaign_schedule.h): confined tests first, then the cases by
// decreasing estimated cost (particles × steps to the time limit,
// EstimateCost), handed out dynamically: a free job takes the next one.
// --jobs N runs N tasks at once, each engine with max(1, cores/N) threads
// unless --threads is given. --jobs auto (the default) runs the cases of at
// least kWideCaseParticles grains one at a time on all cores (first), the
// other tasks one per core (`cores` at once): on this 2-core machine the
// large paper cases run 14-22 % faster on 2 threads than two at once on
// one each, the small ones slower. The results do not depend on it (the
// engine's trajectories are bitwise the same for any thread count). --mpi
// distributes the tasks over MPI ranks instead (campaign_mpi.cc).
//
// --resume skips the cases whose file passes data::IsCompleteDataset() (a
// file without the completeness mark, e.g. one cut short, is run again; so is
// a complete file whose run blew up) and the confined tests whose file reads
// back with the same settings; stale temporary files of the tasks to run are
// removed. Without --resume every selected task is run and its file replaced.
// Every task is planned (validated) before anything runs, so bad input stops
// the command with exit 2 and writes nothing.
//
// `--plan [--ns-per-particle-step X] [--steps-ratio R]` (no -o needed) stops
// after that planning and prints the cost of every case and of the campaign
// (campaign_plan.h): nothing runs, no file or folder is written.
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "impactfit/pipeline/campaign.h"
#include "impactfit/pipeline/campaign_plan.h"
#include "impactfit/pipeline/campaign_run.h"
#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/pipeline/run_options.h"

namespace impactfit::pipeline {

int PlanCampaign(const CampaignConfig& cfg) {
  Violations v;
  CampaignPlanOptions o;
  if (const auto ns = ParseOptionalNumber("--ns-per-particle-step", cfg.ns_per_particle_step, &v)) {
    if (!(std::isfinite(*ns) && *ns > 0))
      v.Add("--ns-per-particle-step = " + cfg.ns_per_particle_step + "; must be a finite number > 0");
    o.ns_per_particle_step = *ns;
  }
  if (const auto r = ParseOptionalNumber("--steps-ratio", cfg.steps_ratio, &v)) {
    if (!(std::isfinite(*r) && *r > 0 && *r <= 1))
      v.Add("--steps-ratio = " + cfg.steps_ratio + "; must be in (0, 1]");
    o.steps_ratio = *r;
  }
  if (cfg.mpi) v.Add("--plan: cannot be combined with --mpi (the plan runs nothing)");
  if (cfg.resume) v.Add("--plan: cannot be combined with --resume (the plan runs nothing)");
  v.ThrowIfAny();
  const CampaignSetup setup = PrepareCampaign(cfg);
  const CampaignPlanOptions preset = DefaultPlanOptions(setup.preset);
  if (cfg.ns_per_particle_step.empty()) o.ns_per_particle_step = preset.ns_per_particle_step;
  if (cfg.steps_ratio.empty()) o.steps_ratio = preset.steps_ratio;
  PrintCampaignPlan(setup, o, std::cout);
  std::cout << std::flush;
  return 0;
}

int RunCampaign(const CampaignConfig& cfg) {
  if (cfg.plan) return PlanCampaign(cfg);
  if (cfg.output.empty()) throw InputError("-o/--output: required (the output folder), unless --plan");
  data::CheckOutputFolder("-o", cfg.output);
  if (!cfg.ns_per_particle_step.empty() || !cfg.steps_ratio.empty())
    throw InputError("--ns-per-particle-step and --steps-ratio: only with --plan");
  if (cfg.mpi) {
    if (cfg.jobs != "1" && cfg.jobs != "auto")  // before MPI starts, so that this is reported once
      throw InputError("--jobs = '" + cfg.jobs + "'; must be 1 with --mpi (each rank runs one case "
                       "at a time; start more ranks instead)");
    return RunCampaignMpi(cfg);
  }
  const CampaignSetup setup = PrepareCampaign(cfg);
  CampaignLedger ledger(setup, setup.Runners());
  std::mutex mutex;
  std::condition_variable changed;
  // A narrow task holds one of the `jobs` slots, a wide one (--jobs auto)
  // all of them: it waits for the others to finish, and no task starts
  // beside it.
  SlotGate gate(setup.jobs);
  auto worker = [&]() {
    for (;;) {
      TaskAssignment a;
      std::unique_lock<std::mutex> lock(mutex);
      for (;;) {
        changed.wait(lock, [&] { return !gate.Reserved(); });
        const TaskQueue::Kind kind = ledger.Next(&a);
        if (kind == TaskQueue::Kind::kDone) return;
        if (kind == TaskQueue::Kind::kRun) break;
        changed.wait(lock);  // every pending task waits for a running confined test
      }
      const int slots = setup.SlotsOf(a.task);
      gate.Acquire(lock, changed, slots);
      lock.unlock();
      const TaskOutcome outcome = RunTask(setup, a);
      lock.lock();
      gate.Release(changed, slots);
      ledger.Record(outcome);
      changed.notify_all();
    }
  };
  std::vector<std::thread> team;
  const std::size_t n_threads = std::min<std::size_t>(static_cast<std::size_t>(setup.jobs), ledger.ToRun());
  for (std::size_t t = 0; t < n_threads; ++t) team.emplace_back(worker);
  for (auto& t : team) t.join();
  return ledger.Finish();
}

}  // namespace impactfit::pipeline
