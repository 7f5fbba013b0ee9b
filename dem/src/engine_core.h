// The engine's implementation (private to dem/): EngineCore holds the state
// and runs the steps; the public Engine (engine.h) owns one and forwards to
// it. Which file does what:
//
//   engine.cc            the public Engine: forwarding only
//   engine_setup.cc      construction (input checks, masses, time step, walls)
//   neighbour_list.cc    the rebuild of the neighbour lists, phase by phase
//   reorder.cc           the sort of the grains by cell (every k rebuilds)
//   pair_forces.cc       the pair pass: selection, contact law, scatter
//   gather_integrate.cc  the gather pass: reverse sums, then kick-drift
//   wall_contacts.cc     the gather's grain-wall contacts
//   probes.cc            block sums into energies and probes; guard rails
//   stepping.cc          a step by the team, the step loop, Advance, Run
//   avx512_kernels.cc    every AVX-512 kernel (the scalar code never has #if)
//
// Neighbour search. A cell list (cells at least as wide as the largest
// cut-off 2·r_max + skin) builds a half Verlet list over a half stencil (a
// grain's own cell, later slots only, and the 13 cells after it, scanned as
// 6 runs of cells contiguous in memory from a packed single-precision copy of
// positions and radii in cell order (structure of arrays; 16 candidates at a
// time with AVX-512 when the CPU has it, the same test as the scalar loop),
// with the cut-off widened by a bound on the rounding): each pair closer
// than r_i + r_j + skin is listed once, in the row of its "owner" i, in a
// fixed order; grain-wall candidates likewise. The lists are rebuilt (in
// parallel, per block) when a grain has moved more than skin/2 since the
// last build; every `reorder_every_rebuilds` rebuilds the grains are first
// sorted by cell (a stable counting sort, cell rows x-major), so that
// neighbours are near in memory. The contact history (tangential spring) of
// every pair in contact is carried over through rebuilds and reorders
// (looked up by the pair's previous slots, with the sign flipped if the
// owner changed).
//
// Force pass. Per block of grains, the overlapping pairs are gathered into a
// structure-of-arrays batch and the contact law is evaluated on it with SIMD
// (contact_law.h is branch-free for this); each pair force is summed into the
// owner's force in list order and written into the pair's reverse slot (the
// reverse slots list, per grain, the pairs where it is the second grain, in
// pair-list order; a slot not in contact holds +0). The overlap test that
// picks the batch's pairs is pre-tested 16 pairs at a time with AVX-512 when
// the CPU has it (single precision, from a packed x, y, z, r copy: one
// 16-byte load per grain, transposed; a cut widened by a bound on the
// rounding; compress-stores), then decided exactly (scalar and branch-free
// otherwise; the same pairs in the same order either way). The gather pass
// then, per block, subtracts for each grain its reverse slots in order (all
// of them in sequence in a dense block; in a block that was sparse at the
// previous step only those whose contact flag is set, found 8 flags at a
// time, and none when the block's flags are all clear: f - (+0) = f, so the
// same bits), adds its wall contacts (the block's candidates in list order),
// and integrates the block: the kick and drift run over the block's 3·m
// contiguous position/velocity/force components with SIMD (the Vec3 arrays
// viewed as flat double arrays; with AVX-512, 8 grains at a time with the
// per-grain energy terms formed in the same pass), the per-grain sums in the
// scalar order.
//
// Threads. One thread team runs all the steps of a Run or Advance (one fork
// per call; the team synchronises through a barrier that spins before it
// sleeps, spin_barrier.h; the bookkeeping between steps runs on thread 0),
// each thread over one contiguous range of blocks in both passes,
// re-balanced at every list rebuild from each thread's busy time since the
// last one (block_balance.h). The rebuild runs in the same team: the
// hand-over of the contact history over the passes' ranges (its cost follows
// the contacts), every other phase over an even split (its cost follows the
// grains), the running sums and the reorder by all threads, the sizing and
// the cell sort's scatter on thread 0 between barriers. By default the two
// passes are fused: a thread gathers each of its blocks as soon as the pair
// blocks it depends on (itself and the owners of its grains' reverse pairs,
// recorded at each rebuild) are done, while their data are still in its
// cache, and only the few blocks that depend on another thread's range wait
// for the barrier (EngineConfig::fused_passes; two passes with a barrier
// between otherwise).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "impactfit/core/format.h"
#include "impactfit/dem/config.h"
#include "impactfit/dem/engine.h"
#include "impactfit/dem/record_sink.h"
#include "impactfit/dem/vec3.h"
#include "impactfit/dem/wall.h"
#include "spin_barrier.h"
#include "wall_geometry.h"

namespace impactfit::dem {

inline constexpr std::size_t kBlockSize = Engine::kBlockSize;

// A position in single precision (the skin test's reference positions).
struct FloatVec3 {
  float x, y, z;
};
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are viewed as flat double arrays");
static_assert(sizeof(FloatVec3) == 3 * sizeof(float), "float Vec3 arrays are viewed as flat");

// Per-thread scratch of the force pass: one block's overlapping pairs in
// structure-of-arrays form (see ComputePairForces).
struct ContactBatch {
  std::vector<std::uint32_t> pair, owner;
  std::vector<double> dx, dy, dz, rs, rr, rmin, meff, vx, vy, vz, sx, sy, sz;
  std::vector<double> fx, fy, fz, overlap, elastic, friction, damping;
  // Grows (never shrinks) to hold n pairs; sizes are capacities here.
  void Reserve(std::size_t n) {
    if (n <= pair.size()) return;
    const std::size_t c = n + n / 4 + 16;
    pair.resize(c);
    owner.resize(c);
    for (auto* v : {&dx, &dy, &dz, &rs, &rr, &rmin, &meff, &vx, &vy, &vz, &sx, &sy, &sz, &fx, &fy,
                    &fz, &overlap, &elastic, &friction, &damping}) {
      v->resize(c);
    }
  }
  std::size_t Bytes() const { return pair.size() * (2 * sizeof(std::uint32_t) + 20 * sizeof(double)); }
};

// Per-thread scratch of the integration of one block: per-component copies
// of the grain's mass and inverse mass, the gravity pattern (gx, gy, gz
// repeated), and the terms of the per-grain sums (see IntegrateBlock).
struct IntegrateScratch {
  std::vector<double> g3, mass3, inv_mass3, v2, gx, d2;
  void Prepare(const Vec3& g);  // sizes for 3·kBlockSize components
  std::size_t Bytes() const { return 6 * g3.capacity() * sizeof(double); }
};

// Heap bytes of a vector (its capacity).
template <class T>
std::size_t Bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

class EngineCore {
 public:
  // The public Engine's constructor and members (engine.h).
  EngineCore(const EngineConfig& config, const std::vector<ParticleInit>& particles,
             const std::vector<Wall>& walls);
  RunSummary Run(const StopRules& rules, RecordSink* sink);
  StepStatus Advance(std::int64_t steps, const std::function<void()>& after_step);

  double time_step_s() const { return dt_; }
  double shortest_contact_duration_s() const { return shortest_contact_s_; }
  double steps_per_contact() const { return shortest_contact_s_ / dt_; }
  double mean_diameter_m() const { return mean_diameter_m_; }
  double time_s() const { return static_cast<double>(step_) * dt_; }
  std::int64_t step() const { return step_; }
  std::size_t size() const { return n_; }
  Vec3 position(std::size_t id) const { return pos_[slot_of_id_[id]]; }
  Vec3 velocity(std::size_t id) const { return vel_[slot_of_id_[id]]; }
  Vec3 force(std::size_t id) const { return force_[slot_of_id_[id]]; }
  const EnergyAudit& energy() const { return energy_; }
  Vec3 wall_force_N(std::size_t wall) const { return wall_force_now_[wall]; }
  std::int64_t contacts() const { return contacts_now_; }
  double contacts_per_particle() const {
    return static_cast<double>(contacts_now_) / static_cast<double>(n_);
  }
  std::size_t neighbour_pairs() const { return nbr_j_.size(); }
  std::int64_t neighbour_rebuilds() const { return rebuilds_; }
  bool vector_pair_selection() const { return avx512_select_; }
  std::int64_t reorders() const { return reorders_; }
  const PhaseTimes& phase_times() const { return phase_times_; }
  const std::vector<std::size_t>& pair_block_bounds() const { return pair_blocks_; }
  const std::vector<std::size_t>& gather_block_bounds() const { return gather_blocks_; }
  double bytes_per_particle() const;

 private:
  struct BlockSums {
    double kinetic = 0, gravitational = 0, elastic = 0, friction = 0, damping = 0;
    double max_disp2 = 0;
    std::int64_t contacts = 0;
    // First guard trip in the block (pair list index or wall list index).
    bool tripped = false;
    std::uint32_t trip_a = 0, trip_b = 0;  // particle slots; trip_b = a wall index if trip_wall
    bool trip_wall = false;
    double trip_ratio = 0;
  };

  // What the rebuild's threads share (beyond the members): set by thread 0
  // or by each thread for its slot, read after a barrier.
  struct RebuildShared {
    bool reorder = false, save_history = false, team_reorder = false;
    std::vector<Vec3> box;                           // per thread: its grains' lo, hi
    std::vector<std::uint32_t> first_of, after_of;   // per thread and block
    std::vector<std::uint32_t> totals;               // per thread: 2 running-sum totals
  };
  // One thread's view of the rebuild: its ranges, and its copies of the grid
  // (the box, from the team's boxes; the cells, from the members thread 0
  // sets) and of the cell-order floats, set by the phases that make them
  // ready.
  struct RebuildThread {
    std::size_t thread = 0, team = 1;
    // The thread's blocks in the step's passes [b_lo, b_hi) (for the
    // hand-over of the history, whose cost follows the contacts as the
    // passes' does), and an even share of the blocks [e_lo, e_hi) with their
    // grains [k_lo, k_hi) (for every other phase, whose cost follows the
    // grains or the listed pairs: at impact the passes' split gives one
    // thread nearly two thirds of the grains).
    std::size_t b_lo = 0, b_hi = 0, e_lo = 0, e_hi = 0, k_lo = 0, k_hi = 0;
    Vec3 lo, hi;
    std::int64_t nx = 1, ny = 1, nz = 1;
    double inv_cell = 0.0, slack = 0.0;
    float *px = nullptr, *py = nullptr, *pz = nullptr, *pr = nullptr;
  };
  // What the gather's wall contacts of one block add to the block's sums.
  struct WallSums {
    double elastic = 0.0, friction = 0.0, damping = 0.0;
    std::int64_t contacts = 0;
  };

  // The neighbour lists' rebuild by a team of its own (the constructor).
  void Rebuild();
  // The rebuild, called by every thread of the current team (team_ of
  // them, or one thread outside any team), all with the same `shared`: the
  // phases below in order, each ending where the next needs the team's
  // results (barriers inside). Every phase writes what a serial rebuild
  // writes, in the same order: the lists do not depend on the thread count.
  void RebuildInTeam(RebuildShared& shared);
  // Thread 0: the rebuild's counters and sizes, whether it reorders.
  void BeginRebuild(RebuildShared& shared);
  // 1. The history of the contacts (only those in contact), by slot.
  void SaveHistory(const RebuildThread& t, std::vector<std::uint32_t>& totals);
  // 2. The grid over the particles' bounding box.
  void SizeGrid(RebuildThread& t, std::vector<Vec3>& box);
  // 3. The stable counting sort of the slots by cell (and the reorder).
  void SortByCell(RebuildThread& t, bool reorder, bool team_reorder);
  // 4. The half list over a half stencil, and the lists' sizes.
  void ListPairs(RebuildThread& t, std::vector<std::uint32_t>& totals);
  void SizeLists();
  // 5. The lists' copy, carrying the history over from the previous slots.
  void HandOverHistory(const RebuildThread& t);
  // 6. The reverse slots and the gather's dependencies.
  void BuildReverseSlots(const RebuildThread& t, RebuildShared& shared);
  // Thread 0: the dependencies merged, the block ranges re-balanced.
  void FinishRebuild(const RebuildShared& shared);
  // Thread t's reverse-slot counts (phase 6).
  std::uint32_t* RevCount(std::size_t t);

  void Reorder();
  // Reorder's permutation by the threads of the rebuild's team, each for
  // the slots [lo, hi), out of place through the pair springs, reverse
  // forces and pair owners (rewritten by the rebuild after it; each at
  // least 2 n_, 2 n_ and n_ long). Contains barriers.
  void ReorderInTeam(std::size_t lo, std::size_t hi);
  // Inside a parallel region: the calling thread's range of blocks in the
  // step's passes (pair_blocks_), or an even split before the first one.
  std::pair<std::size_t, std::size_t> ThreadBlocks() const;

  // The two passes of a step over the blocks [first_block, last_block),
  // called by the threads of StepInTeam's team (which orders them: fused, or
  // two passes with a barrier between).
  void ComputePairForces(std::size_t first_block, std::size_t last_block);
  // Block `blk`'s overlapping pairs into the batch (resetting those that
  // opened; their lost spring energy into `friction`); returns their number.
  std::size_t SelectPairs(std::size_t blk, ContactBatch& batch, double& friction);
  void GatherIntegrate(bool first, std::size_t first_block, std::size_t last_block);
  // The gather of block b's reverse slots into its grains' forces.
  std::int64_t SubtractReverseForces(std::size_t b, std::size_t begin, std::size_t end);
  // Block b's grain-wall contacts, into its forces and sums.
  WallSums WallContacts(std::size_t b, std::size_t begin, std::size_t end, bool& tripped,
                        std::uint8_t* wall_count);
  // Block b's coordination-sphere counts.
  void SumCoordination(std::size_t b, std::size_t begin, std::size_t end, const std::uint8_t* wall_count);
  // The kick-drift of block b's grains [begin, end), with its sums.
  void IntegrateGrains(IntegrateScratch& scratch, std::size_t begin, std::size_t end, double k1,
                       double k2, double& kinetic, double& grav, double& max_disp2);

  bool CheckGuards(std::string* message);
  void Measure();
  std::size_t num_blocks() const { return (n_ + kBlockSize - 1) / kBlockSize; }
  // Steps with one thread team for all the steps: each step by the team
  // (StepInTeam), then on thread 0 its reductions and guard rails
  // (FinishStep) and `after_step` with the step's status, until that
  // returns false (it is not called again after a failed step: the loop
  // ends). An exception from after_step ends the loop and is rethrown; a
  // call from inside a StepLoop (a sink stepping its engine) throws
  // std::logic_error. (An allocation failure of the rebuild inside the
  // team ends the process: no exception can leave an OpenMP region.)
  template <class AfterStep>
  void StepLoop(AfterStep&& after_step);
  void StepInTeam(RebuildShared& shared);
  void FusedPasses(std::size_t thread, bool first, double t0);
  void TwoPasses(std::size_t thread, bool first, double t0);
  StepStatus FinishStep();
  void TeamBarrier() { team_barrier_.Wait(); }
  [[noreturn]] void ThrowTeamTooSmall(int got) const;
  // Construction, after the checks: particles, the contact rules and the
  // time step, the walls and the probes' storage.
  void InitParticles(const std::vector<ParticleInit>& particles);
  void InitTimeStep(const std::vector<Wall>& walls);
  void InitWalls(const std::vector<Wall>& walls);

  EngineConfig config_;
  std::size_t n_ = 0;
  int threads_ = 1;
  int team_ = 1;  // threads actually used: min(threads_, blocks)
  double dt_ = 0.0;
  double shortest_contact_s_ = 0.0;
  double mean_diameter_m_ = 0.0;
  double max_radius_m_ = 0.0;
  double min_radius_m_ = 0.0;
  StiffnessCoefficients kn_rule_, kt_rule_;
  double zeta_n_ = 0.0, zeta_t_ = 0.0;
  bool damping_ = false;
  std::int64_t step_ = 0;
  bool first_step_ = true;
  std::int64_t rebuilds_ = 0, reorders_ = 0;

  // Particles (structure of arrays), in slot order.
  std::vector<Vec3> pos_, vel_, force_;
  std::vector<FloatVec3> ref_pos_;         // positions at the last build (for the skin test)
  // Single-precision copy for the AVX-512 pair pass's pre-test, 4 floats per
  // grain (x, y, z, r: one 16-byte load per grain; n_ + 16 grains, the last
  // 16 padding; empty on the scalar path): positions now (written by every
  // step) and radii (by every build).
  std::vector<float> xyzr_f_;
  float select_slack_ = 0.0f;  // the pre-test's widening of r_i + r_j (Rebuild)
  std::vector<double> radius_, inv_mass_;
  std::vector<std::uint32_t> id_;          // input index of the particle in each slot
  std::vector<std::uint32_t> slot_of_id_;  // inverse of id_
  std::vector<std::uint8_t> grain_contacts_;  // grain-grain contacts, saturating at 255
  std::vector<std::uint8_t> mark_;         // scratch for in-place permutations

  // Half neighbour list (CSR by owner slot) with per-pair state.
  std::vector<std::uint32_t> nbr_offset_, nbr_j_;
  std::vector<std::uint8_t> pair_contact_;
  std::vector<Vec3> pair_spring_;
  std::vector<std::uint32_t> pair_owner_;  // the row (grain i) of each listed pair
  bool avx512_select_ = false;             // the pair selection's AVX-512 path (run-time check)
  // Reverse slots (CSR by the pair's second grain, in pair-list order): the
  // slot of each pair, and per slot the pair's force on its owner (+0 when
  // not in contact) and whether it is in contact.
  std::vector<std::uint32_t> rev_offset_, rev_slot_;
  std::vector<Vec3> rev_force_;
  std::vector<std::uint8_t> rev_contact_;
  // History of the contacts at the last rebuild (CSR by owner slot), for the hand-over.
  std::vector<std::uint32_t> old_contact_offset_, old_contact_other_;
  std::vector<Vec3> old_contact_spring_;

  // Grain-wall candidate list (CSR by slot) with per-contact state.
  std::vector<WallGeometry> walls_;
  std::vector<std::string> wall_names_;
  std::vector<std::uint32_t> wall_offset_, old_wall_offset_;
  // The rebuild's reverse-slot counts of threads 3, 4, ... (threads 1 and 2
  // count in the two saved-offset arrays, dead by then).
  std::vector<std::uint32_t> rev_count_;
  std::vector<std::uint16_t> wall_id_, old_wall_id_;
  std::vector<std::uint32_t> wall_owner_;  // slot of each candidate's grain
  std::vector<std::uint8_t> wall_contact_;
  std::vector<Vec3> wall_spring_, old_wall_spring_;

  // Per-block row buffers of the rebuild (capacity kept between rebuilds).
  std::vector<std::vector<std::uint32_t>> block_nbr_buf_;
  std::vector<std::vector<std::uint16_t>> block_wall_buf_;
  std::vector<ContactBatch> batches_;  // one per thread
  std::vector<IntegrateScratch> integrate_scratch_;  // one per thread
  // Cell list.
  std::vector<std::uint32_t> cell_of_, cell_start_, cell_items_, old_slot_of_new_;
  // Grains in cell order, single precision, structure of arrays: x, y, z
  // (position - grid origin) and radius, n_ floats each.
  std::vector<float> cell_xyzr_;
  Vec3 grid_origin_;
  double cell_size_ = 0.0;
  std::int64_t grid_dims_[3] = {1, 1, 1};

  // Per-block reductions (fixed blocks => deterministic sums).
  std::vector<BlockSums> block_;
  // Thread t runs blocks [pair_blocks_[t], pair_blocks_[t + 1]) in the pair
  // pass and [gather_blocks_[t], gather_blocks_[t + 1]) in the gather pass;
  // *_busy_[t] is its time in that pass since the ranges were set (at the
  // last rebuild: BalanceBlocks, block_balance.h).
  std::vector<std::size_t> pair_blocks_, gather_blocks_;
  std::vector<double> pair_busy_, gather_busy_;
  // Per block, the first and last pair-pass blocks its gather depends on
  // (fused passes; Rebuild), and per thread the blocks left for after the
  // barrier.
  std::vector<std::uint32_t> gather_first_, gather_after_;
  std::vector<std::vector<std::size_t>> deferred_;
  std::vector<Vec3> block_wall_force_;    // [block * walls + w]
  std::vector<double> block_height_;      // [block * height probes + h]
  std::vector<std::int64_t> block_sphere_;  // [block * spheres + s] * 2: grains, contacts
  std::vector<std::size_t> height_wall_;  // wall index of each contact-height probe

  // Values at the last step.
  EnergyAudit energy_;
  double initial_total_J_ = 0.0, initial_gravitational_J_ = 0.0;
  std::vector<Vec3> wall_force_now_;
  std::vector<double> height_now_;
  std::vector<double> coordination_now_;
  std::int64_t contacts_now_ = 0;
  double friction_total_ = 0.0, damping_total_ = 0.0;
  double max_disp2_ = 0.0;      // largest squared displacement since the last build
  double peak_kinetic_ = 0.0;
  std::vector<std::int64_t> sphere_scratch_;
  std::string failure_;            // guard-rail message once tripped
  PhaseTimes phase_times_;
  SpinBarrier team_barrier_;       // the step team's barrier (StepLoop)
  bool in_step_loop_ = false;      // StepLoop running (a re-entry is refused)
};

}  // namespace impactfit::dem
