#include "impactfit/dem/engine.h"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "impactfit/core/simd.h"
#include "impactfit/dem/block_balance.h"


// The overlap test of the pair pass with AVX-512 gathers and compress-stores
// (x86-64 with GCC or Clang; chosen at run time when the CPU has AVX-512
// F/VL/BW, scalar otherwise). It evaluates the same IEEE expressions as the
// scalar loop (|xi - xj|^2 < (ri + rj)^2, no FMA), so it selects the same pairs
// in the same order: the results do not depend on the path.
#if defined(__GNUC__) && defined(__x86_64__)
#define IMPACTFIT_AVX512_SELECT 1
#include <immintrin.h>
#endif

namespace impactfit::dem {
namespace {

constexpr double kPi = std::numbers::pi;

std::string Num(double x, int precision = 6) {
  std::ostringstream s;
  s.precision(precision);
  s << x;
  return s.str();
}

template <class T>
std::size_t Bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

Vec3 Normalized(const Vec3& a) { return (1.0 / Norm(a)) * a; }

// Resizes, growing the capacity with 1/16 headroom so that later rebuilds
// rarely reallocate (the list sizes drift slowly; more headroom would be
// memory held for nothing).
template <class T>
void GrowTo(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 16 + 16);
  v.resize(n);
}

// Copies the (other, spring) of the listed pairs [p, p_end) whose contact
// flag (0 or 1) is set to the saved slots [q, q_end), in order, without a
// branch per pair: each pair is written at the next free slot, which
// advances only past a contact; the loop stops at the last contact, so no
// write lands at or past q_end (another block's slots).
template <class Id>
void SaveContacts(std::uint32_t p, std::uint32_t p_end, std::uint32_t q, std::uint32_t q_end,
                  const std::uint8_t* __restrict flag, const Id* __restrict other,
                  const Vec3* __restrict spring, Id* __restrict saved_other,
                  Vec3* __restrict saved_spring) {
  for (; p < p_end && q < q_end; ++p) {
    saved_other[q] = other[p];
    saved_spring[q] = spring[p];
    q += flag[p];
  }
}

// Inside a parallel region, every thread of the team: turns the counts
// c[i + 1] and d[i + 1] of the calling thread's items [lo, hi) into running
// sums over all items (c[0] and d[0] stay as they are, 0), given that the
// threads' ranges follow one another in thread order and cover the items.
// Each thread sums its range, then adds the totals of the threads before it
// while it writes its range (exact integer sums: the serial result). Ends
// with a barrier (`barrier`, the team's). `totals` holds 2 slots per
// thread; d may be null.
void TeamRunningSums(std::uint32_t* c, std::uint32_t* d, std::size_t lo, std::size_t hi,
                     std::vector<std::uint32_t>& totals, SpinBarrier& barrier) {
  const auto thread = static_cast<std::size_t>(omp_get_thread_num());
  std::uint32_t sc = 0, sd = 0;
  for (std::size_t i = lo; i < hi; ++i) sc += c[i + 1];
  if (d != nullptr) {
    for (std::size_t i = lo; i < hi; ++i) sd += d[i + 1];
  }
  totals[2 * thread] = sc;
  totals[2 * thread + 1] = sd;
  barrier.Wait();
  std::uint32_t rc = 0, rd = 0;
  for (std::size_t t = 0; t < thread; ++t) {
    rc += totals[2 * t];
    rd += totals[2 * t + 1];
  }
  for (std::size_t i = lo; i < hi; ++i) {
    rc += c[i + 1];
    c[i + 1] = rc;
  }
  if (d != nullptr) {
    for (std::size_t i = lo; i < hi; ++i) {
      rd += d[i + 1];
      d[i + 1] = rd;
    }
  }
  barrier.Wait();
}

// a_new[k] = a_old[order[k]], in place by following the permutation's cycles.
template <class T>
void PermuteInPlace(std::vector<T>& a, const std::vector<std::uint32_t>& order,
                    std::vector<std::uint8_t>& done) {
  const std::size_t n = a.size();
  done.assign(n, 0);
  for (std::size_t s = 0; s < n; ++s) {
    if (done[s]) continue;
    const T first = a[s];
    std::size_t k = s;
    for (;;) {
      const std::size_t src = order[k];
      done[k] = 1;
      if (src == s) {
        a[k] = first;
        break;
      }
      a[k] = a[src];
      k = src;
    }
  }
}

// Distance from a grain centre to a wall and the unit normal from the wall to
// the centre; false when undefined (a centre exactly on a plate's edge).
[[gnu::always_inline]] inline bool WallContact(const WallGeometry& w, const Vec3& x, Vec3* normal,
                                               double* dist) {
  const Vec3 local = x - w.point;
  const double dn = Dot(local, w.normal);
  if (!w.bounded) {
    *normal = w.normal;
    *dist = dn;
    return true;
  }
  const double du = Dot(local, w.u);
  const double dv = Dot(local, w.v);
  const double cu = std::clamp(du, w.u_min, w.u_max);
  const double cv = std::clamp(dv, w.v_min, w.v_max);
  if (cu == du && cv == dv) {
    *normal = dn >= 0.0 ? w.normal : -w.normal;
    *dist = std::abs(dn);
    return true;
  }
  const Vec3 diff = local - (cu * w.u + cv * w.v);
  const double d = Norm(diff);
  if (d <= 0.0) return false;
  *normal = (1.0 / d) * diff;
  *dist = d;
  return true;
}

}  // namespace

std::string_view ToString(StopReason reason) {
  switch (reason) {
    case StopReason::kTimeLimit:
      return "time limit";
    case StopReason::kAtRest:
      return "at rest";
    case StopReason::kBlowUp:
      return "blow-up";
  }
  return "?";
}

Engine::Engine(const EngineConfig& config, const std::vector<ParticleInit>& particles,
               const std::vector<Wall>& walls)
    : config_(config) {
  Violations v = config.Validate();
  if (particles.empty()) v.Add("particles = 0 grains; must hold at least one grain");
  if (particles.size() >= std::numeric_limits<std::uint32_t>::max()) {
    v.Add("particles = " + std::to_string(particles.size()) + " grains; must be < 2^32 - 1");
  }
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const auto& p = particles[i];
    const std::string f = "particles[" + std::to_string(i) + "]";
    if (!(std::isfinite(p.radius_m) && p.radius_m > 0.0)) {
      v.Add(f + ".radius_m = " + Num(p.radius_m) + "; must be finite and > 0");
    }
    if (!IsFinite(p.position_m)) v.Add(f + ".position_m = non-finite; must be finite");
    if (!IsFinite(p.velocity_m_per_s)) v.Add(f + ".velocity_m_per_s = non-finite; must be finite");
  }
  std::set<std::string> wall_names;
  if (walls.size() > 65535) v.Add("walls = " + std::to_string(walls.size()) + "; must be <= 65535");
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const Wall& w = walls[k];
    const std::string f = "walls[" + std::to_string(k) + "]";
    if (w.name.empty()) {
      v.Add(f + ".name = \"\"; must be a non-empty name");
    } else if (!wall_names.insert(w.name).second) {
      v.Add(f + ".name = \"" + w.name + "\"; must be unique among walls");
    }
    const double nn = Norm(w.normal);
    if (!(std::isfinite(nn) && nn > 0.0)) v.Add(f + ".normal = zero or non-finite; must be a non-zero vector");
    if (!IsFinite(w.point_m)) v.Add(f + ".point_m = non-finite; must be finite");
    if (!(std::isfinite(w.friction) && w.friction >= 0.0)) {
      v.Add(f + ".friction = " + Num(w.friction) + "; must be finite and >= 0");
    }
    if (w.bounded) {
      const double nu = Norm(w.u_axis);
      if (!(std::isfinite(nu) && nu > 0.0)) {
        v.Add(f + ".u_axis = zero or non-finite; must be a non-zero vector in the plane");
      } else if (nn > 0.0 && std::abs(Dot(w.u_axis, w.normal)) > 1e-9 * nu * nn) {
        v.Add(f + ".u_axis = not perpendicular to the normal; must lie in the wall's plane");
      }
      if (!(w.u_min_m < w.u_max_m)) {
        v.Add(f + ".u_min_m = " + Num(w.u_min_m) + ", u_max_m = " + Num(w.u_max_m) +
              "; must satisfy u_min_m < u_max_m");
      }
      if (!(w.v_min_m < w.v_max_m)) {
        v.Add(f + ".v_min_m = " + Num(w.v_min_m) + ", v_max_m = " + Num(w.v_max_m) +
              "; must satisfy v_min_m < v_max_m");
      }
    }
  }
  for (std::size_t k = 0; k < config.probes.contact_heights.size(); ++k) {
    const auto& p = config.probes.contact_heights[k];
    if (wall_names.count(p.wall) == 0) {
      v.Add("probes.contact_heights[" + std::to_string(k) + "].wall = \"" + p.wall +
            "\"; must name one of the walls");
    }
  }
  v.ThrowIfAny();

  n_ = particles.size();
  threads_ = config.threads > 0 ? config.threads : omp_get_max_threads();
  // No more threads than blocks: a one-block system runs serially, without
  // the cost of a thread team at every step.
  team_ = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads_), num_blocks()));

  const double density = config.material.density_kg_per_m3;
  pos_.resize(n_);
  vel_.resize(n_);
  force_.resize(n_);
  ref_pos_.resize(n_);
  radius_.resize(n_);
  inv_mass_.resize(n_);
  id_.resize(n_);
  slot_of_id_.resize(n_);
  grain_contacts_.assign(n_, 0);
#if IMPACTFIT_AVX512_SELECT
  avx512_select_ = config.vector_pair_selection && __builtin_cpu_supports("avx512f") &&
                   __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
                   __builtin_cpu_supports("popcnt");
#endif
  double r_min = std::numeric_limits<double>::infinity();
  double sum_d = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    pos_[i] = particles[i].position_m;
    vel_[i] = particles[i].velocity_m_per_s;
    radius_[i] = particles[i].radius_m;
    const double r = radius_[i];
    inv_mass_[i] = 1.0 / (density * 4.0 / 3.0 * kPi * r * r * r);
    id_[i] = static_cast<std::uint32_t>(i);
    slot_of_id_[i] = static_cast<std::uint32_t>(i);
    r_min = std::min(r_min, r);
    max_radius_m_ = std::max(max_radius_m_, r);
    sum_d += 2.0 * r;
  }
  mean_diameter_m_ = sum_d / static_cast<double>(n_);

  const MaterialConfig& m = config.material;
  kn_rule_ = MakeStiffness(m.stiffness_rule, m.normal_stiffness_per_diameter_Pa, mean_diameter_m_);
  kt_rule_ = MakeStiffness(m.stiffness_rule, m.shear_stiffness_per_diameter_Pa, mean_diameter_m_);
  zeta_n_ = DampingRatioFromRestitution(m.normal_restitution);
  zeta_t_ = DampingRatioFromRestitution(m.tangential_restitution);
  damping_ = zeta_n_ > 0.0 || zeta_t_ > 0.0;

  // Time step and contact duration over the extreme pairs.
  const double r_max = max_radius_m_;
  auto mass = [&](double r) { return density * 4.0 / 3.0 * kPi * r * r * r; };
  const double k_max = std::max({kn_rule_.Evaluate(r_max, r_max), kn_rule_.Evaluate(r_min, r_min),
                                 kn_rule_.Evaluate(r_min, r_max)});
  dt_ = config.time_step_safety * std::sqrt(mass(r_min) / k_max);
  shortest_contact_s_ = std::numeric_limits<double>::infinity();
  const double radii[2] = {r_min, r_max};
  for (double a : radii) {
    for (double b : radii) {
      const double meff = mass(a) * mass(b) / (mass(a) + mass(b));
      shortest_contact_s_ = std::min(shortest_contact_s_, kPi * std::sqrt(meff / kn_rule_.Evaluate(a, b)));
    }
    if (!walls.empty()) {
      shortest_contact_s_ = std::min(shortest_contact_s_, kPi * std::sqrt(mass(a) / kn_rule_.EvaluateWall(a)));
    }
  }

  for (const Wall& w : walls) {
    WallGeometry g{};
    g.point = w.point_m;
    g.normal = Normalized(w.normal);
    g.bounded = w.bounded;
    g.friction = w.friction;
    if (w.bounded) {
      g.u = Normalized(w.u_axis);
      g.v = Cross(g.normal, g.u);
      g.u_min = w.u_min_m;
      g.u_max = w.u_max_m;
      g.v_min = w.v_min_m;
      g.v_max = w.v_max_m;
    }
    walls_.push_back(g);
    wall_names_.push_back(w.name);
  }
  for (const auto& p : config.probes.contact_heights) {
    height_wall_.push_back(static_cast<std::size_t>(
        std::find(wall_names_.begin(), wall_names_.end(), p.wall) - wall_names_.begin()));
  }

  const std::size_t nb = num_blocks();
  block_.resize(nb);
  block_wall_force_.resize(nb * walls_.size());
  block_height_.resize(nb * height_wall_.size());
  block_sphere_.resize(nb * config.probes.coordination.size() * 2);
  wall_force_now_.resize(walls_.size());
  height_now_.resize(height_wall_.size());
  coordination_now_.resize(config.probes.coordination.size());
  nbr_offset_.assign(n_ + 1, 0);
  wall_offset_.assign(n_ + 1, 0);
  integrate_scratch_.resize(static_cast<std::size_t>(team_));
  for (IntegrateScratch& sc : integrate_scratch_) sc.Prepare(config_.gravity_m_per_s2);
  Rebuild();
}

#if IMPACTFIT_AVX512_SELECT
namespace {
// The candidate test of the list build over the slots [begin, end) of a run
// of cells, 16 at a time: the same single-precision expressions as the
// scalar loop in Rebuild, |x_i - x_k|^2 < (r_i' + r_k)^2 with the squares
// summed (dx dx + dy dy) + dz dz, and, for the grain's own cell, only the
// grains after it (items[k] > i). Writes the hits' slots at `out` in order
// (storing 16 lanes: out has room past the bound) and returns their number.
__attribute__((target("avx512f,avx512vl,avx512bw,popcnt"))) std::size_t ScanCellRunAvx512(
    std::uint32_t begin, std::uint32_t end, bool later_only, const float* __restrict px,
    const float* __restrict py, const float* __restrict pz, const float* __restrict pr,
    const std::uint32_t* __restrict items, std::uint32_t i, float xi, float yi, float zi, float ri,
    std::uint32_t* __restrict out) {
  const __m512 vx = _mm512_set1_ps(xi), vy = _mm512_set1_ps(yi), vz = _mm512_set1_ps(zi);
  const __m512 vr = _mm512_set1_ps(ri);
  const __m512i vi = _mm512_set1_epi32(static_cast<int>(i));
  std::size_t m = 0;
  for (std::uint32_t k = begin; k < end; k += 16) {
    const std::uint32_t rem = end - k;
    const __mmask16 live = rem >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << rem) - 1u);
    const __m512 dx = _mm512_sub_ps(vx, _mm512_maskz_loadu_ps(live, px + k));
    const __m512 dy = _mm512_sub_ps(vy, _mm512_maskz_loadu_ps(live, py + k));
    const __m512 dz = _mm512_sub_ps(vz, _mm512_maskz_loadu_ps(live, pz + k));
    const __m512 cut = _mm512_add_ps(vr, _mm512_maskz_loadu_ps(live, pr + k));
    const __m512 d2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)),
                                    _mm512_mul_ps(dz, dz));
    __mmask16 hit = _mm512_mask_cmp_ps_mask(live, d2, _mm512_mul_ps(cut, cut), _CMP_LT_OQ);
    const __m512i slots = _mm512_maskz_loadu_epi32(live, items + k);
    if (later_only) hit = static_cast<__mmask16>(hit & _mm512_cmpgt_epu32_mask(slots, vi));
    _mm512_storeu_si512(out + m, _mm512_maskz_compress_epi32(hit, slots));
    m += static_cast<std::size_t>(__builtin_popcount(hit));
  }
  return m;
}
}  // namespace
#endif

std::pair<std::size_t, std::size_t> Engine::ThreadBlocks() const {
  const std::size_t thread = static_cast<std::size_t>(omp_get_thread_num());
  const std::size_t team = static_cast<std::size_t>(omp_get_num_threads());
  if (pair_blocks_.size() == team + 1 && pair_blocks_.back() == num_blocks()) {
    return {pair_blocks_[thread], pair_blocks_[thread + 1]};
  }
  return {num_blocks() * thread / team, num_blocks() * (thread + 1) / team};
}

void Engine::ThrowTeamTooSmall(int got) const {
  throw std::runtime_error("DEM engine: OpenMP gave " + std::to_string(got) + " threads of the " +
                           std::to_string(team_) +
                           " requested (check OMP_THREAD_LIMIT and OMP_DYNAMIC, or run with fewer threads)");
}

void Engine::Rebuild() {
  RebuildShared shared;
  team_barrier_.Reset(team_);
  int got = 1;
#pragma omp parallel num_threads(team_) if (team_ > 1)
  {
    if (omp_get_thread_num() == 0) got = omp_get_num_threads();
#pragma omp barrier
    if (got == team_) RebuildInTeam(shared);
  }
  if (got != team_) ThrowTeamTooSmall(got);
}

void Engine::RebuildInTeam(RebuildShared& sh) {
  const std::size_t thread = static_cast<std::size_t>(omp_get_thread_num());
  const double skin = config_.skin_m;
  const std::size_t team = static_cast<std::size_t>(team_);
  const std::size_t nb = num_blocks();
  const std::size_t num_walls = walls_.size();
  const WallGeometry* walls = walls_.data();
  // Reorder (below) permutes the grains in place: the pointers stay valid.
  const double* rad = radius_.data();
  const Vec3* pos = pos_.data();
  if (thread == 0) {
    ++rebuilds_;
    sh.reorder = config_.reorder_every_rebuilds > 0 && (rebuilds_ - 1) % config_.reorder_every_rebuilds == 0;
    sh.save_history = !nbr_j_.empty() || !wall_id_.empty();
    old_contact_offset_.assign(n_ + 1, 0);
    old_wall_offset_.assign(n_ + 1, 0);
    block_nbr_buf_.resize(nb);
    block_wall_buf_.resize(nb);
    sh.box.resize(2 * team);
    sh.first_of.resize(team * nb);
    sh.after_of.resize(team * nb);
    if (team > 2) rev_count_.resize((team - 2) * (n_ + 1));
    sh.totals.resize(2 * team);
    // The reorder by the whole team, out of place through lists the
    // rebuild rewrites anyway (ReorderInTeam), when they are long enough
    // (not at the first build, nor in a scene with fewer than 2 listed
    // pairs per grain); else by one thread in place.
    sh.team_reorder = sh.reorder && team > 1 && pair_spring_.size() >= 2 * n_ &&
                      rev_force_.size() >= 2 * n_ && pair_owner_.size() >= n_;
    if (sh.team_reorder) ++reorders_;
  }
  TeamBarrier();
  const bool reorder = sh.reorder, save_history = sh.save_history, team_reorder = sh.team_reorder;
  std::vector<Vec3>& box = sh.box;
  std::vector<std::uint32_t>& first_of = sh.first_of;
  std::vector<std::uint32_t>& after_of = sh.after_of;
  std::vector<std::uint32_t>& totals = sh.totals;
  // Each thread's copies of the grid (the box, from the team's boxes; the
  // cells, from the members thread 0 sets) and of the cell-order floats,
  // set after the barriers that make them ready.
  Vec3 lo, hi;
  std::int64_t nx = 1, ny = 1, nz = 1;
  double inv_cell = 0.0, slack = 0.0;
  float *px = nullptr, *py = nullptr, *pz = nullptr, *pr = nullptr;
  // Thread t's reverse-slot counts: the two saved-offset arrays (dead once
  // the history is handed over) for threads 0 and 1, scratch for more.
  auto rev_count = [&](std::size_t t) {
    return t == 0 ? old_contact_offset_.data()
           : t == 1 ? old_wall_offset_.data()
                    : rev_count_.data() + (t - 2) * (n_ + 1);
  };
  auto cell_coords = [&](const Vec3& x, std::int64_t c[3]) {
    c[0] = std::clamp(static_cast<std::int64_t>((x.x - lo.x) * inv_cell), std::int64_t{0}, nx - 1);
    c[1] = std::clamp(static_cast<std::int64_t>((x.y - lo.y) * inv_cell), std::int64_t{0}, ny - 1);
    c[2] = std::clamp(static_cast<std::int64_t>((x.z - lo.z) * inv_cell), std::int64_t{0}, nz - 1);
  };
  // Writes row i's pairs into `rows` from `used` on and returns their
  // number. The candidate runs are listed first (their total bounds the
  // row; `rows` is grown to hold it, never shrunk), then scanned with a
  // branch-free append.
  struct CellRun {
    std::uint32_t begin, end;
    bool later_only;  // own cell: only slots after i (earlier ones list the pair)
  };
  auto scan_row = [&](std::size_t i, std::vector<std::uint32_t>& rows, std::size_t used) -> std::size_t {
    const std::uint32_t* __restrict start = cell_start_.data();
    const std::uint32_t* __restrict items = cell_items_.data();
    std::int64_t c[3];
    cell_coords(pos[i], c);
    auto cell_index = [&](std::int64_t ix, std::int64_t iy, std::int64_t iz) {
      return static_cast<std::size_t>((ix * ny + iy) * nz + iz);
    };
    CellRun runs[6];
    int num_runs = 0;
    std::size_t bound = 0;
    auto add = [&](std::size_t cell_lo, std::size_t cell_hi, bool later_only) {
      runs[num_runs++] = {start[cell_lo], start[cell_hi + 1], later_only};
      bound += start[cell_hi + 1] - start[cell_lo];
    };
    const std::size_t own = cell_index(c[0], c[1], c[2]);
    const std::int64_t z_lo = std::max<std::int64_t>(c[2] - 1, 0);
    const std::int64_t z_hi = std::min<std::int64_t>(c[2] + 1, nz - 1);
    add(own, own, true);
    if (c[2] + 1 < nz) add(own + 1, own + 1, false);
    if (c[1] + 1 < ny) add(cell_index(c[0], c[1] + 1, z_lo), cell_index(c[0], c[1] + 1, z_hi), false);
    if (c[0] + 1 < nx) {
      for (std::int64_t iy = std::max<std::int64_t>(c[1] - 1, 0); iy <= std::min<std::int64_t>(c[1] + 1, ny - 1); ++iy) {
        add(cell_index(c[0] + 1, iy, z_lo), cell_index(c[0] + 1, iy, z_hi), false);
      }
    }
    const float xi = static_cast<float>(pos[i].x - lo.x);
    const float yi = static_cast<float>(pos[i].y - lo.y);
    const float zi = static_cast<float>(pos[i].z - lo.z);
    const float ri = static_cast<float>(rad[i] + skin + slack);
    // Room for a whole vector past the bound (the AVX-512 scan stores 16).
    if (rows.size() < used + bound + 16) rows.resize(2 * (used + bound + 16));
    std::uint32_t* __restrict out = rows.data() + used;
    std::size_t m = 0;
#if IMPACTFIT_AVX512_SELECT
    if (avx512_select_) {
      for (int r = 0; r < num_runs; ++r) {
        m += ScanCellRunAvx512(runs[r].begin, runs[r].end, runs[r].later_only, px, py, pz, pr, items,
                               static_cast<std::uint32_t>(i), xi, yi, zi, ri, out + m);
      }
    } else
#endif
    {
      for (int r = 0; r < num_runs; ++r) {
        const bool later_only = runs[r].later_only;
        for (std::uint32_t k = runs[r].begin; k < runs[r].end; ++k) {
          const float dx = xi - px[k], dy = yi - py[k], dz = zi - pz[k];
          const float cut = ri + pr[k];
          const bool hit = dx * dx + dy * dy + dz * dz < cut * cut && (!later_only || items[k] > i);
          out[m] = items[k];
          m += hit ? 1 : 0;
        }
      }
    }
    return m;
  };
  // Appends grain i's wall candidates (walls within r_i + skin) to `out` at
  // m, in wall order, without a branch on the test (every wall is written,
  // m moves on only for a candidate: in a narrow channel a fifth or so of
  // the grains lie near a wall, so a branch would be mispredicted often);
  // returns the new m. `out` has room for every wall.
  auto scan_walls = [&](std::size_t i, std::uint16_t* __restrict out, std::size_t m) {
    const Vec3 x = pos[i];
    const double cut = rad[i] + skin;
    for (std::size_t w = 0; w < num_walls; ++w) {
      const WallGeometry& geo = walls[w];
      bool hit;
      if (!geo.bounded) {
        hit = Dot(x - geo.point, geo.normal) < cut;  // WallContact's distance to a plane
      } else {
        Vec3 normal;
        double dist;
        hit = WallContact(geo, x, &normal, &dist) && dist < cut;
      }
      out[m] = static_cast<std::uint16_t>(w);
      m += hit ? 1 : 0;
    }
    return m;
  };

  // Every thread of the team runs this function. The hand-over of the
  // history (step 5) runs over the thread's blocks of the step's passes
  // (ThreadBlocks: their lists come from and stay in its cache, and its
  // cost, like the passes', follows the contacts); every other step over
  // an even split of the blocks (its cost follows the grains and the
  // listed pairs); the running sums and the reorder by all threads; the
  // sizing and the cell sort's counts and scatter on thread 0 between
  // barriers. Every step writes what a serial rebuild writes, in the same
  // order: the lists do not depend on the thread count.
  {
    // The thread's blocks in the step's passes (for the hand-over of the
    // history, whose cost follows the contacts as the passes' does), and an
    // even share of the blocks (for every other step, whose cost follows the
    // grains or the listed pairs: at impact the passes' split gives one
    // thread nearly two thirds of the grains).
    const auto [b_lo, b_hi] = ThreadBlocks();
    const std::size_t e_lo = nb * thread / team, e_hi = nb * (thread + 1) / team;
    const std::size_t k_lo = std::min(e_lo * kBlockSize, n_), k_hi = std::min(e_hi * kBlockSize, n_);

    // 1. Save the history of the contacts (only those in contact), by slot.
    if (save_history) {
      for (std::size_t i = k_lo; i < k_hi; ++i) {
        std::uint32_t c = 0;
        for (std::uint32_t p = nbr_offset_[i]; p < nbr_offset_[i + 1]; ++p) c += pair_contact_[p];
        old_contact_offset_[i + 1] = c;
        std::uint32_t w = 0;
        for (std::uint32_t p = wall_offset_[i]; p < wall_offset_[i + 1]; ++p) w += wall_contact_[p];
        old_wall_offset_[i + 1] = w;
      }
      TeamRunningSums(old_contact_offset_.data(), old_wall_offset_.data(), k_lo, k_hi, totals, team_barrier_);
      // The saved lists sized by two threads (growing one may move it).
      if (thread == 0) {
        GrowTo(old_contact_other_, old_contact_offset_[n_]);
        GrowTo(old_wall_id_, old_wall_offset_[n_]);
      }
      if (thread == team - 1) {
        GrowTo(old_contact_spring_, old_contact_offset_[n_]);
        GrowTo(old_wall_spring_, old_wall_offset_[n_]);
      }
      TeamBarrier();
      const std::uint32_t* __restrict nbr_offset = nbr_offset_.data();
      const std::uint32_t* __restrict old_contact_offset = old_contact_offset_.data();
      const std::uint32_t* __restrict wall_offset = wall_offset_.data();
      const std::uint32_t* __restrict old_wall_offset = old_wall_offset_.data();
      for (std::size_t bs = e_lo; bs < e_hi; ++bs) {
        const std::size_t begin = bs * kBlockSize;
        const std::size_t end = std::min(begin + kBlockSize, n_);
        // A block's contacts are contiguous in the saved lists.
        SaveContacts(nbr_offset[begin], nbr_offset[end], old_contact_offset[begin], old_contact_offset[end],
                     pair_contact_.data(), nbr_j_.data(), pair_spring_.data(), old_contact_other_.data(),
                     old_contact_spring_.data());
        SaveContacts(wall_offset[begin], wall_offset[end], old_wall_offset[begin], old_wall_offset[end],
                     wall_contact_.data(), wall_id_.data(), wall_spring_.data(), old_wall_id_.data(),
                     old_wall_spring_.data());
      }
    }

    // 2. Grid over the particles' bounding box (each thread's box, then
    // theirs: min and max are exact in any order).
    if (k_lo < k_hi) {
      Vec3 tlo = pos[k_lo], thi = pos[k_lo];
      for (std::size_t i = k_lo + 1; i < k_hi; ++i) {
        tlo = {std::min(tlo.x, pos[i].x), std::min(tlo.y, pos[i].y), std::min(tlo.z, pos[i].z)};
        thi = {std::max(thi.x, pos[i].x), std::max(thi.y, pos[i].y), std::max(thi.z, pos[i].z)};
      }
      box[2 * thread] = tlo;
      box[2 * thread + 1] = thi;
    } else {
      box[2 * thread] = box[2 * thread + 1] = pos[0];
    }
    TeamBarrier();
    lo = box[0];
    hi = box[1];
    for (std::size_t t = 1; t < team; ++t) {
      const Vec3 a = box[2 * t], b = box[2 * t + 1];
      lo = {std::min(lo.x, a.x), std::min(lo.y, a.y), std::min(lo.z, a.z)};
      hi = {std::max(hi.x, b.x), std::max(hi.y, b.y), std::max(hi.z, b.z)};
    }
    // Rounding of the scan's floats: each coordinate (|x| <= extent) and
    // radius carries a relative error <= 2^-24, the difference and the sum
    // a few more; 8 x extent x 2^-24 bounds them all with room to spare.
    const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 2.0 * max_radius_m_ + skin});
    slack = 8.0 * (extent + 2.0 * max_radius_m_ + skin) * 0x1p-24;
    if (thread == 0) {
      cell_size_ = 2.0 * max_radius_m_ + skin;
      const double max_cells = std::max(2.0 * static_cast<double>(n_), 64.0);
      for (;;) {
        const double e[3] = {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
        double total = 1.0;
        for (int a = 0; a < 3; ++a) {
          grid_dims_[a] = static_cast<std::int64_t>(std::floor(e[a] / cell_size_)) + 1;
          total *= static_cast<double>(grid_dims_[a]);
        }
        if (total <= max_cells) break;
        cell_size_ *= 1.25;  // a sparse scene (grains flung far): coarser cells stay correct
      }
      grid_origin_ = lo;
      GrowTo(cell_of_, n_);
      GrowTo(cell_start_, static_cast<std::size_t>(grid_dims_[0] * grid_dims_[1] * grid_dims_[2]) + 1);
    }
    TeamBarrier();
    nx = grid_dims_[0];
    ny = grid_dims_[1];
    nz = grid_dims_[2];
    inv_cell = 1.0 / cell_size_;

    // 3. Stable counting sort of the slots by cell (x slowest, z fastest):
    // the cells in parallel, the counts and the scatter in slot order.
    for (std::size_t i = k_lo; i < k_hi; ++i) {
      std::int64_t c[3];
      cell_coords(pos[i], c);
      cell_of_[i] = static_cast<std::uint32_t>((c[0] * ny + c[1]) * nz + c[2]);
    }
    TeamBarrier();
    if (thread == 0) {
      const std::size_t num_cells = static_cast<std::size_t>(nx * ny * nz);
      std::fill(cell_start_.begin(), cell_start_.end(), 0u);
      for (std::size_t i = 0; i < n_; ++i) ++cell_start_[cell_of_[i] + 1];
      for (std::size_t c = 0; c < num_cells; ++c) cell_start_[c + 1] += cell_start_[c];
      GrowTo(cell_items_, n_);
      for (std::size_t i = 0; i < n_; ++i) {
        cell_items_[cell_start_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
      }
      for (std::size_t c = num_cells; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
      cell_start_[0] = 0;
      GrowTo(old_slot_of_new_, n_);
      if (reorder) {
        std::copy(cell_items_.begin(), cell_items_.end(), old_slot_of_new_.begin());
        if (!team_reorder) Reorder();
      }
      nbr_offset_.assign(n_ + 1, 0);
      wall_offset_.assign(n_ + 1, 0);
      GrowTo(cell_xyzr_, 4 * n_);
      // The pair pass's single-precision pre-test (SelectCandidatesAvx512)
      // works on absolute coordinates, which stay within skin/2 of this box
      // until the next build: |x| <= X. Each coordinate and radius then
      // carries an error <= 2^-24 X (2^-24 r), a difference <= 3 x 2^-24 X
      // more, the distance <= 7 x 2^-24 X, and the squares and the sums a
      // few 2^-24 relative: a cut widened by 32 x 2^-24 (X + 2 r_max) keeps
      // every pair that overlaps.
      const double x_abs = std::max({std::abs(lo.x), std::abs(lo.y), std::abs(lo.z), std::abs(hi.x),
                                     std::abs(hi.y), std::abs(hi.z)}) + skin;
      select_slack_ = static_cast<float>(32.0 * (x_abs + 2.0 * max_radius_m_) * 0x1p-24);
    }
    TeamBarrier();
    px = cell_xyzr_.data();
    py = px + n_;
    pz = py + n_;
    pr = pz + n_;
    if (team_reorder) ReorderInTeam(k_lo, k_hi);
    for (std::size_t k = k_lo; k < k_hi; ++k) {
      (reorder ? cell_items_ : old_slot_of_new_)[k] = static_cast<std::uint32_t>(k);
    }

    // 4. Half list over a half stencil: the particle's own cell (later
    // slots only) and the 13 cells after it in lexicographic (dx, dy, dz)
    // order, scanned as 6 runs of cells contiguous in memory (z is the
    // fastest cell index): (0,0,+1); (0,+1,-1..+1); (+1,dy,-1..+1) for dy =
    // -1, 0, +1. Each pair is listed once, in the row of its "owner" i (j
    // may be < i). The candidates are read from a packed single-precision
    // copy in cell order (positions relative to the grid origin), written
    // here by each thread for its share of the cell order; the test's
    // cut-off is widened by a bound on the rounding, so every pair within
    // r_i + r_j + skin is listed (a few more pairs do not change any
    // result: a pair not in contact contributes exactly nothing).
    for (std::size_t k = k_lo; k < k_hi; ++k) {
      const std::uint32_t j = cell_items_[k];
      px[k] = static_cast<float>(pos[j].x - lo.x);
      py[k] = static_cast<float>(pos[j].y - lo.y);
      pz[k] = static_cast<float>(pos[j].z - lo.z);
      pr[k] = static_cast<float>(rad[j]);
    }
    TeamBarrier();
    // One candidate scan per rebuild: each block lists its rows into its
    // own buffer (thread-local buffers: the blocks' vectors, adjacent in
    // memory, are written once per block, not once per row), then the
    // buffers are concatenated in block order.
    {
      std::vector<std::uint32_t> rows;
      std::vector<std::uint16_t> wrows;
      for (std::size_t b = e_lo; b < e_hi; ++b) {
        std::size_t used = 0;
        const std::size_t end = std::min((b + 1) * kBlockSize, n_);
        if (wrows.size() < kBlockSize * num_walls) wrows.resize(kBlockSize * num_walls);
        std::size_t wm = 0;
        for (std::size_t i = b * kBlockSize; i < end; ++i) {
          const std::size_t m = scan_row(i, rows, used);
          nbr_offset_[i + 1] = static_cast<std::uint32_t>(m);
          used += m;
          const std::size_t wbefore = wm;
          wm = scan_walls(i, wrows.data(), wm);
          wall_offset_[i + 1] = static_cast<std::uint32_t>(wm - wbefore);
        }
        block_nbr_buf_[b].assign(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(used));
        block_wall_buf_[b].assign(wrows.begin(), wrows.begin() + static_cast<std::ptrdiff_t>(wm));
      }
    }
    TeamRunningSums(nbr_offset_.data(), wall_offset_.data(), k_lo, k_hi, totals, team_barrier_);
    if (thread == 0) {
      const std::size_t num_pairs = nbr_offset_[n_];
      std::size_t max_block_pairs = 0;
      for (std::size_t b = 0; b < nb; ++b) {
        const std::size_t end = std::min((b + 1) * kBlockSize, n_);
        max_block_pairs = std::max<std::size_t>(max_block_pairs, nbr_offset_[end] - nbr_offset_[b * kBlockSize]);
      }
      batches_.resize(team);
      for (ContactBatch& batch : batches_) batch.Reserve(max_block_pairs);
      GrowTo(nbr_j_, num_pairs);
      GrowTo(pair_contact_, num_pairs);
      GrowTo(pair_owner_, num_pairs);
      GrowTo(pair_spring_, num_pairs);
      const std::size_t num_wall_pairs = wall_offset_[n_];
      GrowTo(wall_id_, num_wall_pairs);
      GrowTo(wall_owner_, num_wall_pairs);
      GrowTo(wall_contact_, num_wall_pairs);
      GrowTo(wall_spring_, num_wall_pairs);
      rev_offset_.assign(n_ + 1, 0);
      GrowTo(rev_slot_, num_pairs);
      GrowTo(rev_force_, num_pairs);
      // 8 bytes of padding: the gather reads the contact flags 8 at a time.
      GrowTo(rev_contact_, num_pairs + 8);
      // The single-precision copies the AVX-512 pair pass pre-tests with
      // (padded by 16 grains: it loads 16 consecutive grains at a time),
      // set below because a reorder has moved the grains; between builds
      // the integration keeps the positions current. Not kept on the scalar
      // path.
      if (avx512_select_) xyzr_f_.resize(4 * (n_ + 16), 0.0f);
    }
    TeamBarrier();

    // 5. Copy, carrying the history over from the pairs' previous slots.
    {
      const bool any_old = old_contact_offset_[n_] > 0;
      const std::uint32_t* __restrict old_offset = old_contact_offset_.data();
      const std::uint32_t* __restrict old_other = old_contact_other_.data();
      const Vec3* __restrict old_spring = old_contact_spring_.data();
      const std::uint32_t* __restrict old_slot = old_slot_of_new_.data();
      std::uint32_t* __restrict nbr_j = nbr_j_.data();
      std::uint32_t* __restrict owner = pair_owner_.data();
      std::uint8_t* __restrict contact = pair_contact_.data();
      Vec3* __restrict spring = pair_spring_.data();
      for (std::size_t b = b_lo; b < b_hi; ++b) {
        const std::size_t begin = b * kBlockSize;
        const std::size_t end = std::min(begin + kBlockSize, n_);
        const std::uint32_t* buf = block_nbr_buf_[b].data();
        const std::uint16_t* wbuf = block_wall_buf_[b].data();
        const std::uint32_t base = nbr_offset_[begin];
        const std::uint32_t wbase = wall_offset_[begin];
        for (std::size_t i = begin; i < end; ++i) {
          const std::uint32_t a = old_slot[i];
          const std::uint32_t a_lo = old_offset[a], a_hi = old_offset[a + 1];  // sized n_ + 1
          for (std::uint32_t p = nbr_offset_[i]; p < nbr_offset_[i + 1]; ++p) {
            const std::uint32_t j = buf[p - base];
            nbr_j[p] = j;
            owner[p] = static_cast<std::uint32_t>(i);
            contact[p] = 0;
            spring[p] = Vec3{};
            if (!any_old) continue;
            // The pair's saved contact, if any: in the row of a (the same
            // owner, usually) or else of bj (owners swapped: the spring
            // changes sign).
            const std::uint32_t bj = old_slot[j];
            bool found = false;
            for (std::uint32_t q = a_lo; q < a_hi; ++q) {
              if (old_other[q] == bj) {
                contact[p] = 1;
                spring[p] = old_spring[q];
                found = true;
                break;
              }
            }
            if (found) continue;
            for (std::uint32_t q = old_offset[bj]; q < old_offset[bj + 1]; ++q) {
              if (old_other[q] == a) {
                contact[p] = 1;
                spring[p] = -old_spring[q];
                break;
              }
            }
          }
          for (std::uint32_t wp = wall_offset_[i]; wp < wall_offset_[i + 1]; ++wp) {
            const std::uint16_t w = wbuf[wp - wbase];
            wall_id_[wp] = w;
            wall_owner_[wp] = static_cast<std::uint32_t>(i);
            wall_contact_[wp] = 0;
            wall_spring_[wp] = Vec3{};
            for (std::uint32_t q = old_wall_offset_[a]; q < old_wall_offset_[a + 1]; ++q) {
              if (old_wall_id_[q] == w) {
                wall_contact_[wp] = 1;
                wall_spring_[wp] = old_wall_spring_[q];
                break;
              }
            }
          }
        }
      }
    }
    TeamBarrier();

    // 6. Reverse slots: the pairs where a slot is the second grain, grouped
    // by that grain in pair-list order; the pair pass writes each contact
    // force into its pair's reverse slot, so that the gather reads them in
    // sequence. A counting sort by second grain: each thread counts the
    // pairs of its blocks (a contiguous part of the pair list), so a
    // grain's reverse slots hold thread 0's pairs first, then thread 1's,
    // each in list order: the serial order.
    const std::uint32_t p_lo = nbr_offset_[k_lo], p_hi = nbr_offset_[k_hi];
    {
      std::uint32_t* __restrict count = rev_count(thread);
      std::fill(count, count + n_, 0u);
      const std::uint32_t* __restrict nbr_j = nbr_j_.data();
      for (std::uint32_t p = p_lo; p < p_hi; ++p) ++count[nbr_j[p]];
    }
    TeamBarrier();
    // Per grain, the total and each thread's first slot within the grain's.
    for (std::size_t j = k_lo; j < k_hi; ++j) {
      std::uint32_t run = 0;
      for (std::size_t t = 0; t < team; ++t) {
        std::uint32_t& count = rev_count(t)[j];
        const std::uint32_t c = count;
        count = run;
        run += c;
      }
      rev_offset_[j + 1] = run;
    }
    TeamRunningSums(rev_offset_.data(), nullptr, k_lo, k_hi, totals, team_barrier_);
    // With them, the first and last pair block each gather block depends
    // on: itself and the owner blocks of the pairs whose second grain it
    // holds (they write its reverse slots and read its grains' positions,
    // which its gather moves).
    {
      std::uint32_t* __restrict count = rev_count(thread);
      const std::uint32_t* __restrict nbr_j = nbr_j_.data();
      const std::uint32_t* __restrict rev_offset = rev_offset_.data();
      std::uint32_t* __restrict rev_slot = rev_slot_.data();
      std::uint32_t* __restrict first = first_of.data() + thread * nb;
      std::uint32_t* __restrict after = after_of.data() + thread * nb;
      for (std::size_t b = 0; b < nb; ++b) {
        first[b] = after[b] = static_cast<std::uint32_t>(b);
      }
      for (std::size_t b = e_lo; b < e_hi; ++b) {
        const auto ob = static_cast<std::uint32_t>(b);
        const std::uint32_t q_end = nbr_offset_[std::min((b + 1) * kBlockSize, n_)];
        for (std::uint32_t p = nbr_offset_[b * kBlockSize]; p < q_end; ++p) {
          const std::uint32_t j = nbr_j[p];
          rev_slot[p] = rev_offset[j] + count[j]++;
          const std::size_t jb = j / kBlockSize;
          first[jb] = std::min(first[jb], ob);
          after[jb] = std::max(after[jb], ob);
        }
      }
    }
    // The reverse slots and grains of each thread's blocks.
    {
      Vec3* __restrict rf = rev_force_.data();
      std::uint8_t* __restrict rc = rev_contact_.data();
      FloatVec3* __restrict ref = ref_pos_.data();
      const bool float_copy = avx512_select_;
      float* __restrict xyzr = xyzr_f_.data();
      for (std::size_t q = rev_offset_[k_lo]; q < rev_offset_[k_hi]; ++q) {
        rf[q] = Vec3{};
        rc[q] = 0;
      }
      for (std::size_t i = k_lo; i < k_hi; ++i) {
        ref[i] = {static_cast<float>(pos[i].x), static_cast<float>(pos[i].y), static_cast<float>(pos[i].z)};
        if (float_copy) {
          float* g = xyzr + 4 * i;
          g[0] = ref[i].x;
          g[1] = ref[i].y;
          g[2] = ref[i].z;
          g[3] = static_cast<float>(rad[i]);
        }
      }
    }
  }
  TeamBarrier();
  if (thread == 0) {
    gather_first_.resize(nb);
    gather_after_.resize(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      std::uint32_t f = sh.first_of[b], a = sh.after_of[b];
      for (std::size_t t = 1; t < team; ++t) {
        f = std::min(f, sh.first_of[t * nb + b]);
        a = std::max(a, sh.after_of[t * nb + b]);
      }
      gather_first_[b] = f;
      gather_after_[b] = a;
    }
    max_disp2_ = 0.0;
    // Each pass's split moves only if its busiest thread ran 3 % over the mean.
    BalanceBlocks(pair_blocks_, pair_busy_, nb, team, 0.03);
    BalanceBlocks(gather_blocks_, gather_busy_, nb, team, 0.03);
    if (config_.fused_passes) gather_blocks_ = pair_blocks_;  // one split for the fused passes
    deferred_.resize(team);
  }
  TeamBarrier();
}

void Engine::ReorderInTeam(std::size_t lo, std::size_t hi) {
  const std::uint32_t* __restrict order = old_slot_of_new_.data();
  Vec3* __restrict a = pair_spring_.data();
  Vec3* __restrict b = rev_force_.data();
  std::uint32_t* __restrict u = pair_owner_.data();
  for (std::size_t k = lo; k < hi; ++k) {
    const std::uint32_t o = order[k];
    a[k] = pos_[o];
    a[n_ + k] = vel_[o];
    b[k] = force_[o];
    b[n_ + k] = {radius_[o], inv_mass_[o], 0.0};
    u[k] = id_[o];
  }
  TeamBarrier();
  for (std::size_t k = lo; k < hi; ++k) {
    pos_[k] = a[k];
    vel_[k] = a[n_ + k];
    force_[k] = b[k];
    radius_[k] = b[n_ + k].x;
    inv_mass_[k] = b[n_ + k].y;
    id_[k] = u[k];
    slot_of_id_[u[k]] = static_cast<std::uint32_t>(k);
  }
  TeamBarrier();
}

void Engine::Reorder() {
  ++reorders_;
  const auto& order = old_slot_of_new_;
  PermuteInPlace(pos_, order, mark_);
  PermuteInPlace(vel_, order, mark_);
  PermuteInPlace(force_, order, mark_);
  PermuteInPlace(radius_, order, mark_);
  PermuteInPlace(inv_mass_, order, mark_);
  PermuteInPlace(id_, order, mark_);
  for (std::size_t k = 0; k < n_; ++k) slot_of_id_[id_[k]] = static_cast<std::uint32_t>(k);
  // grain_contacts_ is recomputed every step; no need to carry it.
}

// The contact kernel over a batch of overlapping pairs, in structure-of-
// arrays form, so that the compiler evaluates several contacts per vector
// instruction (square roots and divisions included). Each lane runs exactly
// the scalar LinearContactForce, so results do not depend on the vector width
// (no FMA contraction: the build uses ISO C++, -ffp-contract=off) and the
// kernel stays the one tested in contact_law_test.cc.
// Cloned for AVX2 and AVX-512 with run-time dispatch (the binary still runs
// on any x86-64); -ffp-contract=off keeps every clone bit-identical.
template <bool kDamping>
IMPACTFIT_SIMD_CLONES void ContactBatchKernel(ContactBatch& b, std::size_t m, const StiffnessCoefficients& kn,
                        const StiffnessCoefficients& kt, double mu, double zn2, double zt2,
                        double dt) {
  double* __restrict dx = b.dx.data();
  double* __restrict dy = b.dy.data();
  double* __restrict dz = b.dz.data();
  double* __restrict rs = b.rs.data();
  double* __restrict rr = b.rr.data();
  double* __restrict meff = b.meff.data();
  double* __restrict vx = b.vx.data();
  double* __restrict vy = b.vy.data();
  double* __restrict vz = b.vz.data();
  double* __restrict sx = b.sx.data();
  double* __restrict sy = b.sy.data();
  double* __restrict sz = b.sz.data();
  double* __restrict fx = b.fx.data();
  double* __restrict fy = b.fy.data();
  double* __restrict fz = b.fz.data();
  double* __restrict overlap = b.overlap.data();
  double* __restrict elastic = b.elastic.data();
  double* __restrict friction = b.friction.data();
  double* __restrict damping = b.damping.data();
#pragma omp simd
  for (std::size_t k = 0; k < m; ++k) {
    const double dist = std::sqrt(dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]);
    const double inv = 1.0 / dist;
    const Vec3 n{inv * dx[k], inv * dy[k], inv * dz[k]};
    const double ov = rs[k] - dist;
    ContactCoefficients c;
    c.kn_N_per_m = kn.a_N_per_m2 * rr[k] + kn.b_N_per_m2 * rs[k] + kn.c_N_per_m;
    c.kt_N_per_m = kt.a_N_per_m2 * rr[k] + kt.b_N_per_m2 * rs[k] + kt.c_N_per_m;
    c.friction = mu;
    if constexpr (kDamping) {
      c.cn_N_s_per_m = zn2 * std::sqrt(meff[k] * c.kn_N_per_m);
      c.ct_N_s_per_m = zt2 * std::sqrt(meff[k] * c.kt_N_per_m);
    }
    Vec3 spring{sx[k], sy[k], sz[k]};
    ContactEnergy e;
    const Vec3 f = LinearContactForce(n, ov, {vx[k], vy[k], vz[k]}, c, dt, spring, e);
    fx[k] = f.x;
    fy[k] = f.y;
    fz[k] = f.z;
    sx[k] = spring.x;
    sy[k] = spring.y;
    sz[k] = spring.z;
    overlap[k] = ov;
    elastic[k] = e.elastic_J;
    friction[k] = e.friction_J;
    damping[k] = e.damping_J;
  }
}

#if IMPACTFIT_AVX512_SELECT
namespace {
// The (x, y, z, r) of 16 grains as four 16-lane vectors: x[l] = xyzr[4 g_l],
// and so on, for the grains g_0..g_15 of `ids`. One 16-byte load per grain
// and a 4 x 16 transpose: on this host 16 narrow loads and 12 permutes cost
// less than the 4 gathers of 16 floats they replace.
__attribute__((target("avx512f,avx512vl,avx512bw,popcnt"), always_inline)) inline void LoadXyzr16(
    const float* __restrict xyzr, const std::uint32_t* ids, __m512& x, __m512& y, __m512& z,
    __m512& r) {
  const float* g[16];
  for (int l = 0; l < 16; ++l) g[l] = xyzr + 4 * static_cast<std::size_t>(ids[l]);
  __m512 q[4];
  for (int k = 0; k < 4; ++k) {
    q[k] = _mm512_castps128_ps512(_mm_loadu_ps(g[4 * k]));
    q[k] = _mm512_insertf32x4(q[k], _mm_loadu_ps(g[4 * k + 1]), 1);
    q[k] = _mm512_insertf32x4(q[k], _mm_loadu_ps(g[4 * k + 2]), 2);
    q[k] = _mm512_insertf32x4(q[k], _mm_loadu_ps(g[4 * k + 3]), 3);
  }
  const __m512 a = q[0], b = q[1], c = q[2], d = q[3];
  // [x0..x7 | y0..y7] from a|b, [z0..z7 | r0..r7] likewise; then c|d; then
  // the halves joined.
  const __m512i pick_xy = _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 1, 5, 9, 13, 17, 21, 25, 29);
  const __m512i pick_zr = _mm512_setr_epi32(2, 6, 10, 14, 18, 22, 26, 30, 3, 7, 11, 15, 19, 23, 27, 31);
  const __m512 xy_ab = _mm512_permutex2var_ps(a, pick_xy, b), zr_ab = _mm512_permutex2var_ps(a, pick_zr, b);
  const __m512 xy_cd = _mm512_permutex2var_ps(c, pick_xy, d), zr_cd = _mm512_permutex2var_ps(c, pick_zr, d);
  const __m512i lo = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23);
  const __m512i hi = _mm512_setr_epi32(8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31);
  x = _mm512_permutex2var_ps(xy_ab, lo, xy_cd);
  y = _mm512_permutex2var_ps(xy_ab, hi, xy_cd);
  z = _mm512_permutex2var_ps(zr_ab, lo, zr_cd);
  r = _mm512_permutex2var_ps(zr_ab, hi, zr_cd);
}
}  // namespace

// Pairs [p_begin, p_end) of a block, 16 at a time: writes the slots and
// owners of the candidates (in pair order) at b_pair/b_owner and returns
// their number. A candidate is a pair that may overlap by the single-
// precision test |x_i - x_j|^2 < (r_i + r_j + slack)^2 on the copy xyzr
// (x, y, z, r per grain; the slack bounds its rounding: Rebuild), or that is
// flagged in contact (it may have just opened). Every overlapping pair is a
// candidate; the caller decides each candidate with the exact double-
// precision test. Owner i's data come from the 8 or 16 consecutive grains
// from the first owner on, loaded at once and permuted into the lanes, when
// the 16 pairs' owners span fewer than 16 slots (owners do not decrease
// along the list), from gathers otherwise; xyzr is padded by 16 grains.
__attribute__((target("avx512f,avx512vl,avx512bw,popcnt"))) std::size_t SelectCandidatesAvx512(
    std::uint32_t p_begin, std::uint32_t p_end, const std::uint32_t* __restrict nbr,
    const std::uint32_t* __restrict owner, std::uint32_t owner_end, const float* __restrict xyzr,
    float slack, const std::uint8_t* __restrict contact, std::uint32_t* __restrict b_pair,
    std::uint32_t* __restrict b_owner) {
  const __m512i four = _mm512_set1_epi32(4);
  const __m512i k32 = _mm512_set1_epi32(32);
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512 zero = _mm512_setzero_ps();
  const __m512 widen = _mm512_set1_ps(slack);
  alignas(64) std::uint32_t tail[16];
  std::size_t m = 0;
  for (std::uint32_t p = p_begin; p < p_end; p += 16) {
    const std::uint32_t rem = p_end - p;
    const std::uint32_t count = rem >= 16 ? 16 : rem;
    const __mmask16 live = rem >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << rem) - 1u);
    const __m512i jv = _mm512_maskz_loadu_epi32(live, nbr + p);
    const __m512i i = _mm512_maskz_loadu_epi32(live, owner + p);
    // The last, partial group reads its grains from a copy whose lanes past
    // the end repeat its last pair's second grain (masked off below; a grain
    // this block reads anyway, so no read of a grain that another thread's
    // fused gather may be moving).
    const std::uint32_t* ids = nbr + p;
    if (count < 16) {
      _mm512_store_si512(tail, _mm512_mask_mov_epi32(_mm512_set1_epi32(static_cast<int>(nbr[p + count - 1])),
                                                      live, jv));
      ids = tail;
    }
    __m512 xj, yj, zj, rj;
    LoadXyzr16(xyzr, ids, xj, yj, zj, rj);
    const std::uint32_t i0 = owner[p];
    const std::uint32_t span = owner[p + count - 1] - i0;
    __m512 xi, yi, zi, ri;
    // Lanes past the end hold i = 0: any index they produce is masked off.
    const __m512i t = _mm512_mullo_epi32(_mm512_sub_epi32(i, _mm512_set1_epi32(static_cast<int>(i0))), four);
    const __m512i t1 = _mm512_add_epi32(t, _mm512_set1_epi32(1));
    const __m512i t2 = _mm512_add_epi32(t, _mm512_set1_epi32(2));
    const __m512i t3 = _mm512_add_epi32(t, _mm512_set1_epi32(3));
    const float* src = xyzr + 4 * static_cast<std::size_t>(i0);
    // Near the block's end only the owners' own floats are loaded (4 (span
    // + 1) of them; masked loads touch nothing else): the grains after the
    // block may belong to another thread's blocks, which its fused gather
    // may be moving.
    const std::uint32_t owned = 4 * (span + 1);
    auto first_floats = [](std::uint32_t c) {
      return c >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << c) - 1u);
    };
    const bool inside = i0 + 16 <= owner_end;  // all 16 grains from i0 are the block's
    if (span < 8) {
      // 8 grains (32 floats) hold every owner: float t of them by t's low
      // 5 bits (two-source permutes: GCC 12's one-source form warns).
      const __m512 r0 = inside ? _mm512_loadu_ps(src) : _mm512_maskz_loadu_ps(first_floats(owned), src);
      const __m512 r1 = inside ? _mm512_loadu_ps(src + 16)
                               : _mm512_maskz_loadu_ps(first_floats(owned > 16 ? owned - 16 : 0), src + 16);
      xi = _mm512_permutex2var_ps(r0, t, r1);
      yi = _mm512_permutex2var_ps(r0, t1, r1);
      zi = _mm512_permutex2var_ps(r0, t2, r1);
      ri = _mm512_permutex2var_ps(r0, t3, r1);
    } else if (span < 16) {
      // 16 grains (64 floats): from r0|r1 for t < 32, from r2|r3 otherwise.
      const __m512 r0 = inside ? _mm512_loadu_ps(src) : _mm512_maskz_loadu_ps(first_floats(owned), src);
      const __m512 r1 = inside ? _mm512_loadu_ps(src + 16)
                               : _mm512_maskz_loadu_ps(first_floats(owned - 16), src + 16);
      const __m512 r2 = inside ? _mm512_loadu_ps(src + 32)
                               : _mm512_maskz_loadu_ps(first_floats(owned > 32 ? owned - 32 : 0), src + 32);
      const __m512 r3 = inside ? _mm512_loadu_ps(src + 48)
                               : _mm512_maskz_loadu_ps(first_floats(owned > 48 ? owned - 48 : 0), src + 48);
      xi = _mm512_mask_blend_ps(_mm512_cmpge_epi32_mask(t, k32), _mm512_permutex2var_ps(r0, t, r1),
                                _mm512_permutex2var_ps(r2, t, r3));
      yi = _mm512_mask_blend_ps(_mm512_cmpge_epi32_mask(t1, k32), _mm512_permutex2var_ps(r0, t1, r1),
                                _mm512_permutex2var_ps(r2, t1, r3));
      zi = _mm512_mask_blend_ps(_mm512_cmpge_epi32_mask(t2, k32), _mm512_permutex2var_ps(r0, t2, r1),
                                _mm512_permutex2var_ps(r2, t2, r3));
      ri = _mm512_mask_blend_ps(_mm512_cmpge_epi32_mask(t3, k32), _mm512_permutex2var_ps(r0, t3, r1),
                                _mm512_permutex2var_ps(r2, t3, r3));
    } else {
      const __m512i i4 = _mm512_mullo_epi32(i, four);
      xi = _mm512_mask_i32gather_ps(zero, live, i4, xyzr, 4);
      yi = _mm512_mask_i32gather_ps(zero, live, i4, xyzr + 1, 4);
      zi = _mm512_mask_i32gather_ps(zero, live, i4, xyzr + 2, 4);
      ri = _mm512_mask_i32gather_ps(zero, live, i4, xyzr + 3, 4);
    }
    const __m512 dx = _mm512_sub_ps(xi, xj);
    const __m512 dy = _mm512_sub_ps(yi, yj);
    const __m512 dz = _mm512_sub_ps(zi, zj);
    const __m512 d2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)),
                                    _mm512_mul_ps(dz, dz));
    const __m512 cut = _mm512_add_ps(_mm512_add_ps(ri, rj), widen);
    const __mmask16 near = _mm512_mask_cmp_ps_mask(live, d2, _mm512_mul_ps(cut, cut), _CMP_LT_OQ);
    const __m128i flags = _mm_maskz_loadu_epi8(live, contact + p);
    const __mmask16 cand = static_cast<__mmask16>(near | _mm_test_epi8_mask(flags, _mm_set1_epi8(1)));
    const __m512i slots = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(p)), lane);
    _mm512_mask_compressstoreu_epi32(b_pair + m, cand, slots);
    _mm512_mask_compressstoreu_epi32(b_owner + m, cand, i);
    m += static_cast<std::size_t>(__builtin_popcount(cand));
  }
  return m;
}
#endif

void Engine::ComputePairForces(std::size_t first_block, std::size_t last_block) {
  const double dt = dt_;
  const double mu = config_.material.grain_friction;
  const double guard = config_.max_overlap_fraction;
  const StiffnessCoefficients kn = kn_rule_, kt = kt_rule_;
  const bool damping = damping_;
  const double zn2 = 2.0 * zeta_n_, zt2 = 2.0 * zeta_t_;
  const Vec3* __restrict pos = pos_.data();
  const Vec3* __restrict vel = vel_.data();
  const double* __restrict rad = radius_.data();
  const double* __restrict inv_mass = inv_mass_.data();
  const std::uint32_t* __restrict offset = nbr_offset_.data();
  const std::uint32_t* __restrict nbr = nbr_j_.data();
  std::uint8_t* __restrict contact = pair_contact_.data();
  Vec3* __restrict spring = pair_spring_.data();
  const std::uint32_t* __restrict rev_slot = rev_slot_.data();
  Vec3* __restrict rev_force = rev_force_.data();
  std::uint8_t* __restrict rev_contact = rev_contact_.data();
  Vec3* __restrict own_force = force_.data();
  std::uint8_t* __restrict own_contacts = grain_contacts_.data();
  [[maybe_unused]] const std::uint32_t* __restrict owner = pair_owner_.data();
  [[maybe_unused]] const bool avx512 = avx512_select_;
  [[maybe_unused]] const float* __restrict xyzr = xyzr_f_.data();
  [[maybe_unused]] const float slack = select_slack_;
  const int thread = omp_get_thread_num();
  for (std::size_t blk = first_block; blk < last_block; ++blk) {
    BlockSums& s = block_[blk];
    ContactBatch& batch = batches_[static_cast<std::size_t>(thread)];
    double elastic = 0.0, friction = 0.0, damp = 0.0;
    s.tripped = false;
    const std::size_t begin = blk * kBlockSize;
    const std::size_t end = std::min(begin + kBlockSize, n_);
    // 1. Select the overlapping pairs of the block's rows into the batch;
    //    reset the pairs whose contact has just opened.
    std::uint32_t* __restrict b_pair = batch.pair.data();
    std::uint32_t* __restrict b_owner = batch.owner.data();
    double* __restrict b_dx = batch.dx.data();
    double* __restrict b_dy = batch.dy.data();
    double* __restrict b_dz = batch.dz.data();
    double* __restrict b_rs = batch.rs.data();
    double* __restrict b_rr = batch.rr.data();
    double* __restrict b_rmin = batch.rmin.data();
    double* __restrict b_meff = batch.meff.data();
    double* __restrict b_vx = batch.vx.data();
    double* __restrict b_vy = batch.vy.data();
    double* __restrict b_vz = batch.vz.data();
    double* __restrict b_sx = batch.sx.data();
    double* __restrict b_sy = batch.sy.data();
    double* __restrict b_sz = batch.sz.data();
    // A contact that opened: its remaining tangential spring energy is lost.
    auto open_contact = [&](std::uint32_t p, double ri, double rj) {
      const double rs = ri + rj;
      const double rr = ri * rj / rs;
      const double ktp = kt.a_N_per_m2 * rr + kt.b_N_per_m2 * rs + kt.c_N_per_m;
      friction += 0.5 * ktp * Norm2(spring[p]);
      spring[p] = Vec3{};
      contact[p] = 0;
      rev_force[rev_slot[p]] = Vec3{};
      rev_contact[rev_slot[p]] = 0;
    };
    for (std::size_t i = begin; i < end; ++i) {
      own_force[i] = Vec3{};
      own_contacts[i] = 0;
    }
    // The overlapping pair (p, owner i) as batch row k.
    auto fill = [&](std::size_t k, std::uint32_t p, std::uint32_t i, std::uint32_t j, const Vec3& d,
                    double ri, double rj, double rs) {
      b_pair[k] = p;
      b_owner[k] = i;
      b_dx[k] = d.x;
      b_dy[k] = d.y;
      b_dz[k] = d.z;
      b_rs[k] = rs;
      b_rr[k] = ri * rj / rs;
      b_rmin[k] = std::min(ri, rj);
      if (damping) b_meff[k] = 1.0 / (inv_mass[i] + inv_mass[j]);
      const Vec3 v = vel[i] - vel[j];
      b_vx[k] = v.x;
      b_vy[k] = v.y;
      b_vz[k] = v.z;
      b_sx[k] = spring[p].x;
      b_sy[k] = spring[p].y;
      b_sz[k] = spring[p].z;
    };
    std::size_t m = 0;
#if IMPACTFIT_AVX512_SELECT
    if (avx512) {
      // 1a. The candidates (a superset of the overlapping pairs, plus the
      //     pairs flagged in contact) by the single-precision pre-test; then
      //     each decided by the exact test, written to the batch (compacted
      //     in place: row m <= candidate k) and m moved on only if it
      //     overlaps; a flagged one that does not has just opened.
      const std::size_t num = SelectCandidatesAvx512(offset[begin], offset[end], nbr, owner,
                                                     static_cast<std::uint32_t>(end), xyzr, slack, contact,
                                                     b_pair, b_owner);
      for (std::size_t k = 0; k < num; ++k) {
        const std::uint32_t p = b_pair[k];
        const std::uint32_t i = b_owner[k];
        const std::uint32_t j = nbr[p];
        const Vec3 d = pos[i] - pos[j];
        const double ri = rad[i], rj = rad[j];
        const double rs = ri + rj;
        const bool overlapping = Norm2(d) < rs * rs;
        fill(m, p, i, j, d, ri, rj, rs);
        m += overlapping ? 1 : 0;
        if (!overlapping & (contact[p] != 0)) open_contact(p, ri, rj);
      }
    } else
#endif
    {
      // 1a. The overlapping pairs' slots and owners, in pair order,
      //     branch-free: every listed pair is written at slot m, and m moves
      //     on only for an overlapping one (in piles a third of the pairs
      //     overlap, so a branch on the test is mispredicted often). The rare
      //     branch left is the contact that has just opened.
      for (std::size_t i = begin; i < end; ++i) {
        const Vec3 xi = pos[i];
        const double ri = rad[i];
        for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) {
          const std::uint32_t j = nbr[p];
          const Vec3 d = xi - pos[j];
          const double rs = ri + rad[j];
          const bool overlapping = Norm2(d) < rs * rs;
          b_pair[m] = p;
          b_owner[m] = static_cast<std::uint32_t>(i);
          m += overlapping ? 1 : 0;
          if (!overlapping & (contact[p] != 0)) open_contact(p, ri, rad[j]);
        }
      }
      // 1b. The overlapping pairs' data into the batch.
      for (std::size_t k = 0; k < m; ++k) {
        const std::uint32_t p = b_pair[k];
        const std::uint32_t i = b_owner[k];
        const std::uint32_t j = nbr[p];
        const double ri = rad[i], rj = rad[j];
        fill(k, p, i, j, pos[i] - pos[j], ri, rj, ri + rj);
      }
    }
    // 2. The contact law, vectorised over the batch.
    if (damping) {
      ContactBatchKernel<true>(batch, m, kn, kt, mu, zn2, zt2, dt);
    } else {
      ContactBatchKernel<false>(batch, m, kn, kt, mu, zn2, zt2, dt);
    }
    // 3. Scatter in batch (= pair list) order: deterministic sums.
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t p = batch.pair[k];
      const std::uint32_t i = batch.owner[k];
      const Vec3 f{batch.fx[k], batch.fy[k], batch.fz[k]};
      const std::uint32_t q = rev_slot[p];
      rev_force[q] = f;
      rev_contact[q] = 1;
      spring[p] = {batch.sx[k], batch.sy[k], batch.sz[k]};
      contact[p] = 1;
      own_force[i] += f;
      if (own_contacts[i] < 255) ++own_contacts[i];
      elastic += batch.elastic[k];
      friction += batch.friction[k];
      damp += batch.damping[k];
      if (!(batch.overlap[k] <= guard * batch.rmin[k]) && !s.tripped) {
        s.tripped = true;
        s.trip_wall = false;
        s.trip_a = i;
        s.trip_b = nbr[p];
        s.trip_ratio = batch.overlap[k] / batch.rmin[k];
      }
    }
    s.elastic = elastic;
    s.friction = friction;
    s.damping = damp;
  }
}

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are viewed as flat double arrays");
static_assert(sizeof(Engine::FloatVec3) == 3 * sizeof(float), "float Vec3 arrays are viewed as flat");

void IntegrateScratch::Prepare(const Vec3& g) {
  const std::size_t c = 3 * Engine::kBlockSize;
  if (g3.size() != c) {
    for (auto* v : {&g3, &mass3, &inv_mass3, &v2, &gx, &d2}) v->assign(c, 0.0);
  }
  for (std::size_t k = 0; k < c; k += 3) {
    g3[k] = g.x;
    g3[k + 1] = g.y;
    g3[k + 2] = g.z;
  }
}

// The kick and drift of one component: a = g + f/m, F = f + m·g, v_n = v +
// k1·a, v_{n+1/2} = v_n + k2·a, x_{n+1} = x + dt·v_{n+1/2}; returns the
// terms of the per-grain sums. The one definition of this arithmetic for
// IntegrateBlock and the AVX-512 pass's tail (whose vector body repeats it
// operation for operation).
struct KickDriftTerms {
  double v2, gx, d2;  // v_n^2, g·x_n, (x_{n+1} - ref)^2
};
[[gnu::always_inline]] inline KickDriftTerms KickDrift(double& force, double& vel, double& pos, float ref,
                                                       double g, double inv_mass, double mass, double k1,
                                                       double k2, double dt) {
  const double f = force;
  const double a = g + inv_mass * f;
  force = f + mass * g;
  const double v_full = vel + k1 * a;
  const double x = pos;
  const double v_half = v_full + k2 * a;
  vel = v_half;
  const double x_new = x + dt * v_half;
  pos = x_new;
  const double d = x_new - static_cast<double>(ref);
  return {v_full * v_full, g * x, d * d};
}

// One grain's terms (its three components') into the block sums, in the
// scalar order: kinetic += 0.5·m·|v|^2, grav -= m·(g·x), max |x - ref|^2.
[[gnu::always_inline]] inline void AddGrainSums(double mass, const double* v2, const double* gx,
                                                const double* d2, double& kinetic, double& grav,
                                                double& max_disp2) {
  kinetic += 0.5 * mass * (v2[0] + v2[1] + v2[2]);
  grav -= mass * (gx[0] + gx[1] + gx[2]);
  max_disp2 = std::max(max_disp2, d2[0] + d2[1] + d2[2]);
}

// Kick and drift of one block, component by component (KickDrift over 3·m
// doubles of AoS Vec3 arrays viewed as flat arrays), with the terms of the
// per-grain sums left in the scratch. Each component runs exactly the scalar arithmetic (no FMA
// contraction), so the vector width does not change any bit.
IMPACTFIT_SIMD_CLONES void IntegrateBlock(IntegrateScratch& s, std::size_t m3, double* __restrict force,
                                          double* __restrict vel, double* __restrict pos,
                                          const float* __restrict ref, double k1, double k2, double dt) {
  const double* __restrict g3 = s.g3.data();
  double* __restrict mass3 = s.mass3.data();
  const double* __restrict inv_mass3 = s.inv_mass3.data();
  double* __restrict v2 = s.v2.data();
  double* __restrict gx = s.gx.data();
  double* __restrict d2 = s.d2.data();
#pragma omp simd
  for (std::size_t k = 0; k < m3; ++k) {
    const double mass = 1.0 / inv_mass3[k];  // vectorised here, not per grain
    mass3[k] = mass;
    const KickDriftTerms t = KickDrift(force[k], vel[k], pos[k], ref[k], g3[k], inv_mass3[k], mass, k1, k2, dt);
    v2[k] = t.v2;
    gx[k] = t.gx;
    d2[k] = t.d2;
  }
}

#if IMPACTFIT_AVX512_SELECT
// IntegrateBlock and the per-grain sums of GatherIntegrate in one pass, with
// AVX-512, 8 grains (24 components, 3 vectors of each array) at a time: each
// component's arithmetic is IntegrateBlock's (the same operations in the
// same order, no FMA), the per-grain terms 0.5·m·((v_x^2 + v_y^2) + v_z^2)
// and m·((g_x x + g_y y) + g_z z) are formed 8 grains at a time from the
// components sorted out by permutes and added to kinetic and grav grain by
// grain in slot order, and |x - ref|^2 goes into max_disp2 by an exact
// running maximum; so the same bits as IntegrateBlock and the scalar sums,
// without their scratch arrays. Also writes the new positions in single
// precision to the first three floats of each grain's four in xyzr (the
// AVX-512 pair pass's copy; the radii stay). The last m % 8 grains run the
// same expressions one at a time.
__attribute__((target("avx512f"))) void IntegrateBlockAvx512(
    std::size_t m, double* __restrict force, double* __restrict vel, double* __restrict pos,
    const float* __restrict ref, const double* __restrict inv_mass, float* __restrict xyzr,
    const Vec3& g, double k1, double k2, double dt, double& kinetic, double& grav,
    double& max_disp2) {
  // Gravity by component along the interleaved x, y, z, x, ... of 8 grains.
  const __m512d g3[3] = {_mm512_setr_pd(g.x, g.y, g.z, g.x, g.y, g.z, g.x, g.y),
                         _mm512_setr_pd(g.z, g.x, g.y, g.z, g.x, g.y, g.z, g.x),
                         _mm512_setr_pd(g.y, g.z, g.x, g.y, g.z, g.x, g.y, g.z)};
  // Grain l's value into its three components' lanes.
  const __m512i expand[3] = {_mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2),
                             _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5),
                             _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7)};
  // Component c of the 8 grains from the 24 interleaved values (a | b, then
  // with c): first the lanes from a and b, then the rest from c.
  const __m512i from_ab[3] = {_mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0),
                              _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0),
                              _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0)};
  const __m512i with_c[3] = {_mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15)};
  // 12 packed floats (x, y, z of 4 grains) into 4 grains' x, y, z, r lanes.
  const __m512i spread_lo = _mm512_setr_epi32(0, 1, 2, 0, 3, 4, 5, 0, 6, 7, 8, 0, 9, 10, 11, 0);
  const __m512i spread_hi = _mm512_setr_epi32(12, 13, 14, 0, 15, 16, 17, 0, 18, 19, 20, 0, 21, 22, 23, 0);
  const __m512d one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5);
  const __m512d vk1 = _mm512_set1_pd(k1), vk2 = _mm512_set1_pd(k2), vdt = _mm512_set1_pd(dt);
  __m512d running_max = _mm512_set1_pd(max_disp2);
  alignas(64) double ke[8], gr[8];
  std::size_t i = 0;
  for (; i + 8 <= m; i += 8) {
    const std::size_t k0 = 3 * i;
    const __m512d im = _mm512_loadu_pd(inv_mass + i);
    __m512d v2[3], gx[3], d2[3];
    __m256 xf[3];
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = k0 + 8 * static_cast<std::size_t>(c);
      const __m512d imc = _mm512_permutex2var_pd(im, expand[c], im);
      const __m512d f = _mm512_loadu_pd(force + k);
      const __m512d a = _mm512_add_pd(g3[c], _mm512_mul_pd(imc, f));
      const __m512d mass = _mm512_div_pd(one, imc);
      _mm512_storeu_pd(force + k, _mm512_add_pd(f, _mm512_mul_pd(mass, g3[c])));
      const __m512d v_full = _mm512_add_pd(_mm512_loadu_pd(vel + k), _mm512_mul_pd(vk1, a));
      v2[c] = _mm512_mul_pd(v_full, v_full);
      const __m512d x = _mm512_loadu_pd(pos + k);
      gx[c] = _mm512_mul_pd(g3[c], x);
      const __m512d v_half = _mm512_add_pd(v_full, _mm512_mul_pd(vk2, a));
      _mm512_storeu_pd(vel + k, v_half);
      const __m512d x_new = _mm512_add_pd(x, _mm512_mul_pd(vdt, v_half));
      _mm512_storeu_pd(pos + k, x_new);
      xf[c] = _mm512_maskz_cvtpd_ps(0xFF, x_new);  // the maskz forms: GCC 12 warns on the others
      const __m512d d = _mm512_sub_pd(x_new, _mm512_maskz_cvtps_pd(0xFF, _mm256_loadu_ps(ref + k)));
      d2[c] = _mm512_mul_pd(d, d);
    }
    __m512d sv[3], sg[3], sd[3];
    for (int c = 0; c < 3; ++c) {
      sv[c] = _mm512_permutex2var_pd(_mm512_permutex2var_pd(v2[0], from_ab[c], v2[1]), with_c[c], v2[2]);
      sg[c] = _mm512_permutex2var_pd(_mm512_permutex2var_pd(gx[0], from_ab[c], gx[1]), with_c[c], gx[2]);
      sd[c] = _mm512_permutex2var_pd(_mm512_permutex2var_pd(d2[0], from_ab[c], d2[1]), with_c[c], d2[2]);
    }
    const __m512d mass8 = _mm512_div_pd(one, im);
    _mm512_store_pd(ke, _mm512_mul_pd(_mm512_mul_pd(half, mass8), _mm512_add_pd(_mm512_add_pd(sv[0], sv[1]), sv[2])));
    _mm512_store_pd(gr, _mm512_mul_pd(mass8, _mm512_add_pd(_mm512_add_pd(sg[0], sg[1]), sg[2])));
    const __m512d dd = _mm512_add_pd(_mm512_add_pd(sd[0], sd[1]), sd[2]);
    // std::max(acc, dd): dd where acc < dd (a NaN never replaces acc).
    running_max = _mm512_mask_mov_pd(running_max, _mm512_cmp_pd_mask(running_max, dd, _CMP_LT_OQ), dd);
    for (int l = 0; l < 8; ++l) {
      kinetic += ke[l];
      grav -= gr[l];
    }
    const __m512d zero = _mm512_setzero_pd();
    const __m512 xf01 = _mm512_castpd_ps(_mm512_maskz_insertf64x4(
        0xFF, _mm512_maskz_insertf64x4(0xFF, zero, _mm256_castps_pd(xf[0]), 0), _mm256_castps_pd(xf[1]), 1));
    const __m512 xf2 = _mm512_castpd_ps(_mm512_maskz_insertf64x4(0xFF, zero, _mm256_castps_pd(xf[2]), 0));
    _mm512_mask_storeu_ps(xyzr + 4 * i, 0x7777, _mm512_permutex2var_ps(xf01, spread_lo, xf01));
    _mm512_mask_storeu_ps(xyzr + 4 * i + 16, 0x7777, _mm512_permutex2var_ps(xf01, spread_hi, xf2));
  }
  alignas(64) double lanes[8];
  _mm512_store_pd(lanes, running_max);
  for (double v : lanes) max_disp2 = std::max(max_disp2, v);
  for (; i < m; ++i) {
    const double gc[3] = {g.x, g.y, g.z};
    const double mass = 1.0 / inv_mass[i];
    double v2[3], gx[3], d2[3];
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = 3 * i + static_cast<std::size_t>(c);
      const KickDriftTerms t = KickDrift(force[k], vel[k], pos[k], ref[k], gc[c], inv_mass[i], mass, k1, k2, dt);
      v2[c] = t.v2;
      gx[c] = t.gx;
      d2[c] = t.d2;
      xyzr[4 * i + static_cast<std::size_t>(c)] = static_cast<float>(pos[k]);
    }
    AddGrainSums(mass, v2, gx, d2, kinetic, grav, max_disp2);
  }
}
#endif

static_assert(std::endian::native == std::endian::little,
              "GatherIntegrate reads the contact flags as little-endian words");

void Engine::GatherIntegrate(bool first, std::size_t first_block, std::size_t last_block) {
  const double dt = dt_;
  const double k1 = first ? 0.0 : 0.5 * dt;
  const double k2 = 0.5 * dt;
  const double guard = config_.max_overlap_fraction;
  const StiffnessCoefficients kn = kn_rule_, kt = kt_rule_;
  const bool damping = damping_;
  const double zn2 = 2.0 * zeta_n_, zt2 = 2.0 * zeta_t_;
  const std::size_t num_walls = walls_.size();
  const std::size_t num_heights = height_wall_.size();
  const std::size_t num_spheres = config_.probes.coordination.size();
  const CoordinationProbe* spheres = config_.probes.coordination.data();
  const std::size_t* height_wall = height_wall_.data();
  const WallGeometry* walls = walls_.data();
  const std::size_t n = n_;
  Vec3* __restrict pos = pos_.data();
  Vec3* __restrict vel = vel_.data();
  Vec3* __restrict force = force_.data();
  const FloatVec3* __restrict ref = ref_pos_.data();
  float* __restrict xyzr = avx512_select_ ? xyzr_f_.data() : nullptr;
  const double* __restrict rad = radius_.data();
  const double* __restrict inv_mass = inv_mass_.data();
  const std::uint32_t* __restrict rev_offset = rev_offset_.data();
  const Vec3* __restrict rev_force = rev_force_.data();
  const std::uint8_t* __restrict rev_contact = rev_contact_.data();
  std::uint8_t* __restrict grain_contacts = grain_contacts_.data();
  const std::uint32_t* __restrict wall_offset = wall_offset_.data();
  const std::uint16_t* __restrict wall_id = wall_id_.data();
  const std::uint32_t* __restrict wall_owner = wall_owner_.data();
  std::uint8_t* __restrict wall_contact = wall_contact_.data();
  Vec3* __restrict wall_spring = wall_spring_.data();
  BlockSums* blocks = block_.data();
  Vec3* block_wall_force = block_wall_force_.data();
  double* block_height = block_height_.data();
  std::int64_t* block_sphere = block_sphere_.data();
  const int thread = omp_get_thread_num();
  for (std::size_t b = first_block; b < last_block; ++b) {
    BlockSums& s = blocks[b];
    double kinetic = 0.0, grav = 0.0, max_disp2 = 0.0, friction = 0.0, damp = 0.0, elastic = 0.0;
    std::int64_t contacts = 0;
    bool tripped = s.tripped;
    Vec3* wall_force = block_wall_force + b * num_walls;
    for (std::size_t w = 0; w < num_walls; ++w) wall_force[w] = Vec3{};
    double* height = block_height + b * num_heights;
    for (std::size_t h = 0; h < num_heights; ++h) height[h] = -std::numeric_limits<double>::infinity();
    std::int64_t* sphere = block_sphere + b * num_spheres * 2;
    for (std::size_t k = 0; k < 2 * num_spheres; ++k) sphere[k] = 0;
    const std::size_t begin = b * kBlockSize;
    const std::size_t end = std::min(begin + kBlockSize, n);
    IntegrateScratch& scratch = integrate_scratch_[static_cast<std::size_t>(thread)];
    // (a) Reverse pairs: own pairs were summed by the pair pass; subtract
    //     the reverse ones in slot order. The slots of the pairs not in
    //     contact hold +0, and f - (+0) = f exactly, so visiting all slots or
    //     only those in contact gives the same bits; the block picks the
    //     faster way from its contacts at the previous step. Sparse (e.g. a
    //     loose flow: 0.17 contacts per grain for 3.55 slots): the contact
    //     flags are read 8 at a time as one word (the flag array is padded)
    //     and only the set bytes are visited. Dense (a pile): every slot, in
    //     sequence, without branches.
    const bool sparse = 8 * s.contacts < static_cast<std::int64_t>(rev_offset[end] - rev_offset[begin]);
    // A sparse block whose reverse slots are all out of contact (a block of
    // grains in free flight) has nothing to subtract: one OR over its flags
    // (8 bytes at a time) instead of a pass per grain.
    bool any_reverse = true;
    if (sparse) {
      std::uint64_t any = 0;
      const std::uint32_t q_end = rev_offset[end];
      std::uint32_t q = rev_offset[begin];
      for (; q + 8 <= q_end; q += 8) {
        std::uint64_t flags;
        std::memcpy(&flags, rev_contact + q, sizeof flags);
        any |= flags;
      }
      for (; q < q_end; ++q) any |= rev_contact[q];
      any_reverse = any != 0;
    }
    if (!any_reverse) {
      for (std::size_t i = begin; i < end; ++i) contacts += grain_contacts[i];
    } else {
      const std::uint32_t block_q_end = rev_offset[end];
      for (std::size_t i = begin; i < end; ++i) {
        Vec3 f = force[i];
        const int own = grain_contacts[i];
        int gc = own;
        const std::uint32_t q_end = rev_offset[i + 1];
        if (sparse) {
          for (std::uint32_t q = rev_offset[i]; q < q_end; q += 8) {
            // Bytes 0 or 1, little-endian, 8 at a time; not past the block's
            // slots (the next block's may be written by another thread's
            // fused pair pass).
            std::uint64_t flags = 0;
            if (q + 8 <= block_q_end) {
              std::memcpy(&flags, rev_contact + q, sizeof flags);
            } else {
              for (std::uint32_t k = 0; q + k < block_q_end && k < 8; ++k) {
                flags |= std::uint64_t{rev_contact[q + k]} << (8 * k);
              }
            }
            const std::uint32_t count = q_end - q;
            if (count < 8) flags &= (std::uint64_t{1} << (8 * count)) - 1;
            // The flags are bytes 0 or 1: their sum is the top byte of
            // flags x 0x0101...01 (a multiply, not a library popcount on
            // baseline x86-64).
            gc += static_cast<int>((flags * 0x0101010101010101ULL) >> 56);
            while (flags != 0) {
              f -= rev_force[q + static_cast<std::uint32_t>(std::countr_zero(flags)) / 8];
              flags &= flags - 1;
            }
          }
        } else {
          for (std::uint32_t q = rev_offset[i]; q < q_end; ++q) {
            f -= rev_force[q];
            gc += rev_contact[q];
          }
        }
        force[i] = f;
        grain_contacts[i] = static_cast<std::uint8_t>(std::min(gc, 255));
        contacts += own;
      }
    }
    // (b) Grain-wall contacts, over the block's candidates in list order
    //     (grain by grain, as the forces and energies were summed before).
    std::uint8_t wall_count[kBlockSize] = {};
    const std::uint32_t wp_end = wall_offset[end];
    for (std::uint32_t wp = wall_offset[begin]; wp < wp_end; ++wp) {
      const std::size_t i = wall_owner[wp];
      const Vec3 xi = pos[i];
      const double ri = rad[i];
      const std::size_t w = wall_id[wp];
      const WallGeometry& geo = walls[w];
      Vec3 normal;
      double dist;
      bool touching;
      if (!geo.bounded) {
        normal = geo.normal;
        dist = Dot(xi - geo.point, geo.normal);
        touching = dist < ri;
      } else {
        touching = WallContact(geo, xi, &normal, &dist) && dist < ri;
      }
      if (touching) {
        const double overlap = ri - dist;
        ContactCoefficients c;
        c.kn_N_per_m = kn.EvaluateWall(ri);
        c.kt_N_per_m = kt.EvaluateWall(ri);
        c.friction = geo.friction;
        if (damping) {
          const double mass = 1.0 / inv_mass[i];
          c.cn_N_s_per_m = zn2 * std::sqrt(mass * c.kn_N_per_m);
          c.ct_N_s_per_m = zt2 * std::sqrt(mass * c.kt_N_per_m);
        }
        ContactEnergy e;
        Vec3 fw;
        if (c.friction == 0.0 && !damping) {
          // Smooth wall, no dashpot: a normal spring only (no history).
          fw = (c.kn_N_per_m * overlap) * normal;
          e.elastic_J = 0.5 * c.kn_N_per_m * overlap * overlap;
        } else {
          fw = LinearContactForce(normal, overlap, vel[i], c, dt, wall_spring[wp], e);
        }
        wall_contact[wp] = 1;
        force[i] += fw;
        wall_force[w] -= fw;
        elastic += e.elastic_J;
        friction += e.friction_J;
        damp += e.damping_J;
        ++wall_count[i - begin];
        ++contacts;
        if (grain_contacts[i] > 0) {
          const double z = xi.z - dist * normal.z;
          for (std::size_t h = 0; h < num_heights; ++h) {
            if (height_wall[h] == w) height[h] = std::max(height[h], z);
          }
        }
        if (!(overlap <= guard * ri) && !tripped) {
          tripped = true;
          s.trip_wall = true;
          s.trip_a = static_cast<std::uint32_t>(i);
          s.trip_b = static_cast<std::uint32_t>(w);
          s.trip_ratio = overlap / ri;
        }
      } else if (wall_contact[wp]) {
        friction += 0.5 * kt.EvaluateWall(ri) * Norm2(wall_spring[wp]);
        wall_spring[wp] = Vec3{};
        wall_contact[wp] = 0;
      }
    }
    // (c) Coordination spheres.
    for (std::size_t k = 0; k < num_spheres; ++k) {
      const double rad2 = spheres[k].radius_m * spheres[k].radius_m;
      for (std::size_t i = begin; i < end; ++i) {
        if (Norm2(pos[i] - spheres[k].centre_m) <= rad2) {
          sphere[2 * k] += 1;
          sphere[2 * k + 1] += grain_contacts[i] + wall_count[i - begin];
        }
      }
    }
    // The contact force is complete; gravity and the kick-drift follow.
#if IMPACTFIT_AVX512_SELECT
    if (xyzr != nullptr) {
      IntegrateBlockAvx512(end - begin, &force[begin].x, &vel[begin].x, &pos[begin].x, &ref[begin].x,
                           inv_mass + begin, xyzr + 4 * begin, config_.gravity_m_per_s2, k1, k2, dt,
                           kinetic, grav, max_disp2);
    } else
#endif
    {
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t k = 3 * (i - begin);
        scratch.inv_mass3[k] = scratch.inv_mass3[k + 1] = scratch.inv_mass3[k + 2] = inv_mass[i];
      }
      // Kick and drift of the whole block over its 3·m contiguous components
      // (SIMD), then the per-grain sums in the order of the scalar
      // expressions (kinetic += 0.5·m·|v|^2, grav -= m·(g·x), max |x -
      // ref|^2): the same bits as one grain at a time.
      IntegrateBlock(scratch, 3 * (end - begin), &force[begin].x, &vel[begin].x, &pos[begin].x,
                     &ref[begin].x, k1, k2, dt);
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t k = 3 * (i - begin);
        AddGrainSums(scratch.mass3[k], &scratch.v2[k], &scratch.gx[k], &scratch.d2[k], kinetic, grav,
                     max_disp2);
      }
    }
    s.tripped = tripped;
    s.kinetic = kinetic;
    s.gravitational = grav;
    s.max_disp2 = max_disp2;
    s.contacts = contacts;
    s.elastic += elastic;
    s.friction += friction;
    s.damping += damp;
  }
}

void Engine::Measure() {
  const std::size_t nb = num_blocks();
  const std::size_t num_walls = walls_.size();
  const std::size_t num_heights = height_wall_.size();
  const std::size_t num_spheres = coordination_now_.size();
  double kinetic = 0, grav = 0, elastic = 0, friction = 0, damp = 0;
  std::int64_t contacts = 0;
  for (auto& w : wall_force_now_) w = Vec3{};
  for (auto& h : height_now_) h = -std::numeric_limits<double>::infinity();
  std::vector<std::int64_t>& sphere_sums = sphere_scratch_;
  sphere_sums.assign(2 * num_spheres, 0);
  max_disp2_ = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    const BlockSums& s = block_[b];
    kinetic += s.kinetic;
    grav += s.gravitational;
    elastic += s.elastic;
    friction += s.friction;
    damp += s.damping;
    contacts += s.contacts;
    max_disp2_ = std::max(max_disp2_, s.max_disp2);
    for (std::size_t w = 0; w < num_walls; ++w) wall_force_now_[w] += block_wall_force_[b * num_walls + w];
    for (std::size_t h = 0; h < num_heights; ++h) {
      height_now_[h] = std::max(height_now_[h], block_height_[b * num_heights + h]);
    }
    for (std::size_t k = 0; k < 2 * num_spheres; ++k) sphere_sums[k] += block_sphere_[b * 2 * num_spheres + k];
  }
  for (auto& h : height_now_) {
    if (!std::isfinite(h)) h = 0.0;  // no qualifying contact: h = 0
  }
  for (std::size_t k = 0; k < num_spheres; ++k) {
    coordination_now_[k] = sphere_sums[2 * k] > 0
                               ? static_cast<double>(sphere_sums[2 * k + 1]) /
                                     static_cast<double>(sphere_sums[2 * k])
                               : std::numeric_limits<double>::quiet_NaN();
  }
  friction_total_ += friction;
  damping_total_ += damp;
  contacts_now_ = contacts;
  energy_.kinetic_J = kinetic;
  energy_.gravitational_J = grav;
  energy_.elastic_J = elastic;
  energy_.friction_dissipated_J = friction_total_;
  energy_.damping_dissipated_J = damping_total_;
  const double total = kinetic + grav + elastic + friction_total_ + damping_total_;
  if (first_step_) {
    initial_total_J_ = total;
    initial_gravitational_J_ = grav;
  }
  energy_.closure_error_J = total - initial_total_J_;
  energy_.gravity_work_J = initial_gravitational_J_ - grav;
}

bool Engine::CheckGuards(std::string* message) {
  const std::size_t nb = num_blocks();
  const BlockSums* trip = nullptr;
  for (std::size_t b = 0; b < nb && trip == nullptr; ++b) {
    if (block_[b].tripped) trip = &block_[b];
  }
  const bool finite = std::isfinite(energy_.kinetic_J) && std::isfinite(energy_.elastic_J);
  if (trip == nullptr && finite) return true;
  // Only now (the run is over) are the messages composed.
  const std::string where = "DEM blow-up at step " + std::to_string(step_) + " (t = " +
                            Num(time_s()) + " s): ";
  const std::string cause = "; likely cause: the time step is too large (dt = " + Num(dt_) +
                            " s, time_step_safety = " + Num(config_.time_step_safety) + ", " +
                            Num(steps_per_contact(), 3) +
                            " steps per contact; use a smaller time_step_safety)";
  if (trip != nullptr) {
    const std::string ratio = Num(trip->trip_ratio, 3);
    const std::string limit = Num(config_.max_overlap_fraction, 3);
    if (trip->trip_wall) {
      *message = where + "particle " + std::to_string(id_[trip->trip_a]) + " overlaps wall \"" +
                 wall_names_[trip->trip_b] + "\" by " + ratio + " of its radius (limit " + limit +
                 ")" + cause;
    } else {
      *message = where + "particle " + std::to_string(id_[trip->trip_a]) + " overlaps particle " +
                 std::to_string(id_[trip->trip_b]) + " by " + ratio +
                 " of the smaller radius (limit " + limit + ")" + cause;
    }
    return false;
  }
  for (std::size_t i = 0; i < n_; ++i) {
    if (!IsFinite(pos_[i]) || !IsFinite(vel_[i])) {
      *message = where + "particle " + std::to_string(id_[i]) +
                 " has a non-finite position or velocity (NaN)" + cause;
      return false;
    }
  }
  *message = where + "the energy became non-finite (NaN)" + cause;
  return false;
}

// The part of a step every thread of the team runs: the rebuild when a grain
// has moved more than skin/2, then the two passes. Ends with a barrier: the
// step's block sums are complete for FinishStep.
void Engine::StepInTeam(RebuildShared& shared) {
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
    // Each thread runs the pair pass over its range of blocks and gathers
    // each of its blocks as soon as the pair blocks it depends on are done
    // (gather_first_..gather_after_: itself and the owners of its grains'
    // reverse pairs), so that it finds their forces and its grains still in
    // the cache; the few blocks that depend on another thread's pair blocks
    // wait for the barrier. Any order that respects those dependencies gives
    // the same bits (each pass sums per block).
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
  } else {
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
}

// Thread 0, after StepInTeam: the step's reductions and guard rails.
StepStatus Engine::FinishStep() {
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
void Engine::StepLoop(AfterStep&& after_step) {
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

StepStatus Engine::Advance(std::int64_t steps) { return Advance(steps, nullptr); }

StepStatus Engine::Advance(std::int64_t steps, const std::function<void()>& after_step) {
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

RunSummary Engine::Run(const StopRules& rules, RecordSink* sink) {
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
        summary.message = "at rest at t = " + Num(t) + " s: kinetic energy " + Num(ke) +
                          " J below " + Num(rules.at_rest_fraction) + " x " + Num(reference) +
                          " J for " + Num(t - rest_since) + " s";
        return false;
      }
    } else {
      rest_since = -1.0;
    }
    if (time_s() + 0.5 * dt_ >= rules.end_time_s) {
      emit();
      summary.reason = StopReason::kTimeLimit;
      summary.message = "time limit reached at t = " + Num(t) + " s";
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

double Engine::bytes_per_particle() const {
  std::size_t bytes = 0;
  bytes += Bytes(pos_) + Bytes(vel_) + Bytes(force_) + Bytes(ref_pos_) + Bytes(xyzr_f_) + Bytes(radius_) +
           Bytes(inv_mass_) + Bytes(id_) + Bytes(slot_of_id_) + Bytes(grain_contacts_) +
           Bytes(mark_);
  bytes += Bytes(nbr_offset_) + Bytes(nbr_j_) + Bytes(pair_owner_) + Bytes(pair_contact_) + Bytes(pair_spring_) +
           Bytes(rev_offset_) + Bytes(rev_slot_) +
           Bytes(rev_force_) + Bytes(rev_contact_);
  bytes += Bytes(old_contact_offset_) + Bytes(old_contact_other_) + Bytes(old_contact_spring_);
  bytes += Bytes(wall_offset_) + Bytes(old_wall_offset_) + Bytes(rev_count_) + Bytes(wall_id_) + Bytes(wall_owner_) + Bytes(old_wall_id_) +
           Bytes(wall_contact_) + Bytes(wall_spring_) + Bytes(old_wall_spring_);
  bytes += Bytes(cell_of_) + Bytes(cell_start_) + Bytes(cell_items_) + Bytes(old_slot_of_new_) +
           Bytes(cell_xyzr_);
  for (const auto& v : block_nbr_buf_) bytes += Bytes(v);
  for (const auto& v : block_wall_buf_) bytes += Bytes(v);
  for (const auto& b : batches_) bytes += b.Bytes();
  for (const auto& b : integrate_scratch_) bytes += b.Bytes();
  bytes += Bytes(block_) + Bytes(block_wall_force_) + Bytes(block_height_) + Bytes(block_sphere_) +
           Bytes(sphere_scratch_);
  return static_cast<double>(bytes) / static_cast<double>(n_);
}

}  // namespace impactfit::dem
