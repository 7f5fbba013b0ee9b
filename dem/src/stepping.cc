// Stepping: a step by the thread team (the rebuild when due, then the pair
// and gather passes, fused or as two passes), its reductions and guard rails
// on thread 0, the loop that keeps one team for all the steps of a call, and
// Advance and Run over it (Run's samples and stop rules).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

#include "engine_core.h"

namespace impactfit::dem {

// The part of a step every thread of the team runs: the rebuild when a grain
// has moved more than skin/2, then the two passes. Ends with a barrier: the
// step's block sums are complete for FinishStep.
void EngineCore::StepInTeam(RebuildShared& shared) {
  const std::size_t thread = static_cast<std::size_t>(omp_get_thread_num());
  double t0 = 0.0;
  if (thread == 0) t0 = omp_get_wtime();
  if (max_disp2_ > 0.25 * config_.skin_m * config_.skin_m) {  // set by FinishStep: the same for all
    RebuildInTeam(shared);
    if (thread == 0) {
      const double t1 = omp_get_wtime();
      phase_times_.rebuild_s += t1 - t0;
      t0 = t1;
    }
  }
  // Every thread takes one contiguous range of blocks, kept from one rebuild
  // to the next (its grains stay in its cache) and balanced at each rebuild
  // (Rebuild, BalanceBlocks); a barrier makes the pair forces of every
  // thread visible to the gathers that need them.
  const bool first = first_step_;
  if (config_.fused_passes) {
    FusedPasses(thread, first, t0);
  } else {
    TwoPasses(thread, first, t0);
  }
}

// Each thread runs the pair pass over its range of blocks and gathers each
// of its blocks as soon as the pair blocks it depends on are done
// (gather_first_..gather_after_: itself and the owners of its grains'
// reverse pairs), so that it finds their forces and its grains still in the
// cache; the few blocks that depend on another thread's pair blocks wait
// for the barrier. Any order that respects those dependencies gives the
// same bits (each pass sums per block).
void EngineCore::FusedPasses(std::size_t thread, bool first, double t0) {
  const std::size_t lo = pair_blocks_[thread], hi = pair_blocks_[thread + 1];
  std::vector<std::size_t>& deferred = deferred_[thread];
  deferred.clear();
  const double start = omp_get_wtime();
  std::size_t g = lo;
  for (std::size_t b = lo; b < hi; ++b) {
    ComputePairForces(b, b + 1);
    for (; g < hi; ++g) {
      if (gather_first_[g] < lo || gather_after_[g] >= hi) {
        deferred.push_back(g);
      } else if (gather_after_[g] <= b) {
        GatherIntegrate(first, g, g + 1);
      } else {
        break;
      }
    }
  }
  for (; g < hi; ++g) {
    if (gather_first_[g] < lo || gather_after_[g] >= hi) {
      deferred.push_back(g);
    } else {
      GatherIntegrate(first, g, g + 1);
    }
  }
  double busy = omp_get_wtime() - start;
  // The pair forces of every thread are written before the deferred
  // blocks gather.
  TeamBarrier();
  const double deferred_start = omp_get_wtime();
  for (std::size_t d : deferred) GatherIntegrate(first, d, d + 1);
  busy += omp_get_wtime() - deferred_start;
  pair_busy_[thread] += busy;
  TeamBarrier();
  if (thread == 0) phase_times_.gather_integrate_s += omp_get_wtime() - t0;  // one fused pass
}

// The pair pass over the thread's pair blocks, a barrier, the gather over
// its gather blocks.
void EngineCore::TwoPasses(std::size_t thread, bool first, double t0) {
  const double busy_start = omp_get_wtime();
  ComputePairForces(pair_blocks_[thread], pair_blocks_[thread + 1]);
  pair_busy_[thread] += omp_get_wtime() - busy_start;
  // Every pair force is written before any thread gathers.
  TeamBarrier();
  double t1 = 0.0;
  if (thread == 0) t1 = omp_get_wtime();
  const double gather_start = omp_get_wtime();
  GatherIntegrate(first, gather_blocks_[thread], gather_blocks_[thread + 1]);
  gather_busy_[thread] += omp_get_wtime() - gather_start;
  TeamBarrier();
  if (thread == 0) {
    phase_times_.pair_forces_s += t1 - t0;
    phase_times_.gather_integrate_s += omp_get_wtime() - t1;
  }
}

// Thread 0, after StepInTeam: the step's reductions and guard rails.
StepStatus EngineCore::FinishStep() {
  const double t0 = omp_get_wtime();
  Measure();
  phase_times_.measure_s += omp_get_wtime() - t0;
  first_step_ = false;
  std::string message;
  if (!CheckGuards(&message)) {
    failure_ = message;
    return {false, message};
  }
  ++step_;
  return {};
}

template <class AfterStep>
void EngineCore::StepLoop(AfterStep&& after_step) {
  // A sink or callback that steps the engine again would re-enter the
  // team's barrier: refused.
  if (in_step_loop_) throw std::logic_error("DEM engine: Run or Advance called from inside a Run or Advance");
  in_step_loop_ = true;
  struct Leave {
    bool& flag;
    ~Leave() { flag = false; }
  } leave{in_step_loop_};
  if (!failure_.empty()) {
    after_step(StepStatus{false, failure_});
    return;
  }
  RebuildShared shared;
  std::exception_ptr error;
  bool stop = false;  // written by thread 0 before a barrier, read after it
  int got = 1;
  team_barrier_.Reset(team_);
  // One team for all the steps (one fork per call, not per step); the
  // team's barriers spin before they sleep (spin_barrier.h).
#pragma omp parallel num_threads(team_) if (team_ > 1)
  {
    const bool lead = omp_get_thread_num() == 0;
    if (lead) got = omp_get_num_threads();
#pragma omp barrier
    // Every pass splits the blocks over team_ threads: a smaller team
    // (OMP_THREAD_LIMIT, a nested region) would leave blocks out.
    while (got == team_ && !stop) {
      StepInTeam(shared);
      if (lead) {
        try {
          const StepStatus status = FinishStep();
          if (!after_step(status) || !status.ok) stop = true;
        } catch (...) {
          error = std::current_exception();
          stop = true;
        }
      }
      TeamBarrier();
    }
  }
  if (got != team_) ThrowTeamTooSmall(got);
  if (error) std::rethrow_exception(error);
}

StepStatus EngineCore::Advance(std::int64_t steps, const std::function<void()>& after_step) {
  StepStatus result;
  if (steps <= 0) return result;
  std::int64_t done = 0;
  StepLoop([&](const StepStatus& s) {
    result = s;
    if (!s.ok) return false;
    if (after_step) after_step();
    return ++done < steps;
  });
  return result;
}

RunSummary EngineCore::Run(const StopRules& rules, RecordSink* sink) {
  rules.Validate().ThrowIfAny();
  RunSummary summary;
  summary.time_step_s = dt_;
  summary.steps_per_contact = steps_per_contact();
  const double interval = config_.output_interval_s;
  const std::size_t num_walls = walls_.size();
  const std::size_t num_heights = height_now_.size();
  const std::size_t num_spheres = coordination_now_.size();
  std::vector<Vec3> sum_wall(num_walls);
  std::vector<double> sum_height(num_heights), sum_coord(num_spheres);
  std::vector<std::int64_t> coord_steps(num_spheres);
  EnergyAudit sum_energy;
  double sum_contacts = 0.0;
  std::int64_t steps_in = 0;
  double first_t = 0.0, last_t = 0.0;
  std::int64_t sample_index = 0;
  double next_end = (std::floor(time_s() / interval + 0.5) + 1.0) * interval;

  auto emit = [&]() {
    if (steps_in == 0) return;
    const double inv = 1.0 / static_cast<double>(steps_in);
    Sample s;
    s.index = sample_index++;
    s.end_time_s = last_t + 0.5 * dt_;
    s.interval_s = last_t - first_t + dt_;
    s.steps_averaged = steps_in;
    for (std::size_t w = 0; w < num_walls; ++w) {
      const Vec3 f = inv * sum_wall[w];
      s.readings.push_back({wall_names_[w] + ".force", "wall_force", "N", 3, {f.x, f.y, f.z}});
    }
    for (std::size_t h = 0; h < num_heights; ++h) {
      s.readings.push_back({config_.probes.contact_heights[h].name, "contact_height", "m", 1,
                            {inv * sum_height[h], 0.0, 0.0}});
    }
    for (std::size_t k = 0; k < num_spheres; ++k) {
      const double z = coord_steps[k] > 0 ? sum_coord[k] / static_cast<double>(coord_steps[k])
                                          : std::numeric_limits<double>::quiet_NaN();
      s.readings.push_back({config_.probes.coordination[k].name, "coordination", "-", 1, {z, 0.0, 0.0}});
    }
    s.energy.kinetic_J = inv * sum_energy.kinetic_J;
    s.energy.gravitational_J = inv * sum_energy.gravitational_J;
    s.energy.elastic_J = inv * sum_energy.elastic_J;
    s.energy.friction_dissipated_J = inv * sum_energy.friction_dissipated_J;
    s.energy.damping_dissipated_J = inv * sum_energy.damping_dissipated_J;
    s.energy.closure_error_J = inv * sum_energy.closure_error_J;
    s.energy.gravity_work_J = inv * sum_energy.gravity_work_J;
    s.readings.push_back({"kinetic_energy", "kinetic_energy", "J", 1, {s.energy.kinetic_J, 0.0, 0.0}});
    s.contacts_per_particle = inv * sum_contacts;
    if (sink != nullptr) sink->OnSample(s);
    ++summary.samples;
    std::fill(sum_wall.begin(), sum_wall.end(), Vec3{});
    std::fill(sum_height.begin(), sum_height.end(), 0.0);
    std::fill(sum_coord.begin(), sum_coord.end(), 0.0);
    std::fill(coord_steps.begin(), coord_steps.end(), 0);
    sum_energy = EnergyAudit{};
    sum_contacts = 0.0;
    steps_in = 0;
  };

  double ke_reference = -1.0;
  double rest_since = -1.0;
  double t = time_s();  // at the start of the step just made
  StepLoop([&](const StepStatus& status) {
    if (!status.ok) {
      emit();
      summary.reason = StopReason::kBlowUp;
      summary.message = status.message;
      return false;
    }
    if (steps_in == 0) first_t = t;
    last_t = t;
    ++steps_in;
    for (std::size_t w = 0; w < num_walls; ++w) sum_wall[w] += wall_force_now_[w];
    for (std::size_t h = 0; h < num_heights; ++h) sum_height[h] += height_now_[h];
    for (std::size_t k = 0; k < num_spheres; ++k) {
      if (std::isfinite(coordination_now_[k])) {
        sum_coord[k] += coordination_now_[k];
        ++coord_steps[k];
      }
    }
    sum_energy.kinetic_J += energy_.kinetic_J;
    sum_energy.gravitational_J += energy_.gravitational_J;
    sum_energy.elastic_J += energy_.elastic_J;
    sum_energy.friction_dissipated_J += energy_.friction_dissipated_J;
    sum_energy.damping_dissipated_J += energy_.damping_dissipated_J;
    sum_energy.closure_error_J += energy_.closure_error_J;
    sum_energy.gravity_work_J += energy_.gravity_work_J;
    sum_contacts += contacts_per_particle();
    if (t + 0.5 * dt_ >= next_end - 1e-9 * dt_) {
      emit();
      next_end += interval;
    }

    // At rest: kinetic energy below a fraction of the reference for a while.
    const double ke = energy_.kinetic_J;
    if (ke_reference < 0.0) ke_reference = ke;  // the initial value
    const double reference = ke_reference > 0.0 ? ke_reference : peak_kinetic_;
    peak_kinetic_ = std::max(peak_kinetic_, ke);
    if (rules.at_rest_fraction > 0.0 && reference > 0.0 && ke < rules.at_rest_fraction * reference) {
      if (rest_since < 0.0) rest_since = t;
      if (t - rest_since >= rules.at_rest_duration_s) {
        emit();
        summary.reason = StopReason::kAtRest;
        summary.at_rest = true;
        summary.message = "at rest at t = " + FormatNumber(t, 6) + " s: kinetic energy " + FormatNumber(ke, 6) +
                          " J below " + FormatNumber(rules.at_rest_fraction, 6) + " x " + FormatNumber(reference, 6) +
                          " J for " + FormatNumber(t - rest_since, 6) + " s";
        return false;
      }
    } else {
      rest_since = -1.0;
    }
    if (time_s() + 0.5 * dt_ >= rules.end_time_s) {
      emit();
      summary.reason = StopReason::kTimeLimit;
      summary.message = "time limit reached at t = " + FormatNumber(t, 6) + " s";
      return false;
    }
    t = time_s();
    return true;
  });
  summary.steps = step_;
  summary.time_s = time_s();
  summary.neighbour_rebuilds = rebuilds_;
  summary.reorders = reorders_;
  return summary;
}

}  // namespace impactfit::dem
