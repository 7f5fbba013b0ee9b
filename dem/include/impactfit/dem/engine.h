// The DEM engine: translating spheres (rotations inhibited), the linear
// contact law of contact_law.h, fixed walls, gravity, velocity Verlet.
//
// Time stepping. Velocity Verlet with the final half kick of step n fused
// with the first half kick of step n+1 (kick-drift-kick written as leapfrog):
// between steps the state is (x_{n+1}, v_{n+1/2}). A step computes the forces
// F_n at x_n with the half-step velocities v_{n-1/2} (so that the tangential
// displacement increment v_t·dt is exactly the relative motion of the last
// drift, as in LAMMPS), then per grain v_n = v_{n-1/2} + dt/2·a_n (where the
// probes and the energy audit are measured), v_{n+1/2} = v_n + dt/2·a_n and
// x_{n+1} = x_n + dt·v_{n+1/2}. dt = safety·sqrt(m_min/k_max).
//
// Neighbour search and forces. A cell list builds a half Verlet list (each
// pair closer than r_i + r_j + skin listed once), rebuilt when a grain has
// moved more than skin/2 since the last build; the contact history
// (tangential spring) is carried over through rebuilds and reorders. The
// pair forces are computed per block of grains with SIMD (AVX-512 where the
// CPU has it), then gathered per grain in a fixed order; one thread team
// runs all the steps of a Run or Advance. How, and in which source file:
// dem/src/engine_core.h.
//
// Determinism. Results are bitwise identical for any number of threads: the
// grains are split into fixed blocks of kBlockSize (independent of the thread
// count); each pair force is computed once, by the block of its owner; each
// grain sums its pair forces in a fixed order; every reduction (energies,
// wall forces, probes) is summed per block and the block sums are added in
// block order. Threads only decide which block runs where, never the order
// of any floating-point sum. (The SIMD width does not matter either: each
// lane runs the scalar arithmetic and FMA contraction is off; no reduction
// is vectorised.)
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "impactfit/dem/config.h"
#include "impactfit/dem/record_sink.h"
#include "impactfit/dem/vec3.h"
#include "impactfit/dem/wall.h"

namespace impactfit::dem {

class EngineCore;  // the implementation (dem/src/engine_core.h)

struct ParticleInit {
  Vec3 position_m;
  Vec3 velocity_m_per_s;
  double radius_m = 0.0;
};

enum class StopReason { kTimeLimit, kAtRest, kBlowUp };
std::string_view ToString(StopReason reason);

struct RunSummary {
  StopReason reason = StopReason::kTimeLimit;
  std::string message;  // one line; for kBlowUp names step, particle, cause
  bool at_rest = false;
  std::int64_t steps = 0;
  double time_s = 0.0;
  double time_step_s = 0.0;
  double steps_per_contact = 0.0;
  std::int64_t neighbour_rebuilds = 0;
  std::int64_t reorders = 0;
  std::int64_t samples = 0;
};

// Wall-clock time spent in each phase of the step, summed over steps [s].
struct PhaseTimes {
  double rebuild_s = 0.0;           // neighbour lists (and reorders)
  double pair_forces_s = 0.0;       // grain-grain contact forces
  double gather_integrate_s = 0.0;  // force gather, grain-wall forces, integration
  double measure_s = 0.0;           // block reductions
};

// Result of Advance(): ok, or the guard-rail message.
struct StepStatus {
  bool ok = true;
  std::string message;
};

class Engine {
 public:
  // The grains are split into fixed blocks of kBlockSize grains in slot
  // order, whatever the thread count (see Determinism).
  static constexpr std::size_t kBlockSize = 128;

  // Throws impactfit::InputError listing every violation of the config, the
  // particles (finite, positive radii) and the walls (names unique, normals
  // non-zero, probe walls exist). Excessive initial overlaps trip the guard
  // rail at step 0.
  Engine(const EngineConfig& config, const std::vector<ParticleInit>& particles,
         const std::vector<Wall>& walls);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // Steps until a stop rule fires or the guard rails trip; samples go to
  // `sink` (may be null). Failure is a result (reason kBlowUp), not a throw.
  RunSummary Run(const StopRules& rules, RecordSink* sink);
  // Advances `steps` steps without sampling (for tests and benchmarks).
  StepStatus Advance(std::int64_t steps);
  // The same, calling after_step() after each step, on one thread between
  // steps (the engine's values are then the step's): one thread team for
  // all the steps, where a loop over Advance(1) forks one per step.
  StepStatus Advance(std::int64_t steps, const std::function<void()>& after_step);

  double time_step_s() const;
  // Shortest normal contact duration pi·sqrt(m_eff/k_n) over the extreme
  // pairs (smallest/largest grains, and grains on a wall), and its ratio to dt.
  double shortest_contact_duration_s() const;
  double steps_per_contact() const;
  double mean_diameter_m() const;
  double time_s() const;
  std::int64_t step() const;
  std::size_t size() const;

  // State by the particle's index in the constructor's input. The position
  // is at time_s(); the velocity is the leapfrog half-step velocity, at
  // time_s() - dt/2 (exact in free flight).
  Vec3 position(std::size_t id) const;
  Vec3 velocity(std::size_t id) const;
  // Total force (contacts and gravity) on the particle at the last step.
  Vec3 force(std::size_t id) const;
  // Values at the last completed step (time_s() - dt).
  const EnergyAudit& energy() const;
  Vec3 wall_force_N(std::size_t wall) const;
  std::int64_t contacts() const;
  double contacts_per_particle() const;
  std::size_t neighbour_pairs() const;
  std::int64_t neighbour_rebuilds() const;
  // True when the pair pass runs its AVX-512 overlap test (config.h).
  bool vector_pair_selection() const;
  std::int64_t reorders() const;
  const PhaseTimes& phase_times() const;
  // The blocks (of kBlockSize grains, in slot order) each thread runs in the
  // pair pass and in the gather pass: thread t has [b[t], b[t + 1]).
  const std::vector<std::size_t>& pair_block_bounds() const;
  const std::vector<std::size_t>& gather_block_bounds() const;
  // Heap bytes held by the engine (vector capacities), per particle.
  double bytes_per_particle() const;

 private:
  std::unique_ptr<EngineCore> core_;
};

}  // namespace impactfit::dem
