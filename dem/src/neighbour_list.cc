// The rebuild of the neighbour lists (engine_core.h, "Neighbour search"), by
// every thread of the team, phase by phase: the history of the contacts
// saved, the grid sized, the grains sorted by cell, the half list and the
// wall candidates listed, the history handed over to the new lists, the
// reverse slots built. Every phase writes what a serial rebuild writes, in
// the same order: the lists do not depend on the thread count.
//
// The grid (cell_grid.h) is the one the box packer (packing.cc) uses too.
// Its cells are binned in parallel into 32-bit slots and scanned as runs of
// z-contiguous cells from a packed float copy; the scene packer's grid
// (dem/scene/src/cell_grid.h, stretched cells) cannot take its place
// without re-ordering every packing (docs/engine.md, "Packers and
// cell grids").
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "avx512_kernels.h"
#include "block_balance.h"
#include "cell_grid.h"
#include "engine_core.h"

namespace impactfit::dem {
namespace {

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

// The candidate scans of phase 4 for one grain: its row of the half list
// and its wall candidates.
struct RowScanner {
  CellGrid grid;
  const std::uint32_t* start;  // cell_start_
  const std::uint32_t* items;  // cell_items_
  const float *px, *py, *pz, *pr;
  const Vec3* pos;
  const double* rad;
  double skin, slack;
  bool avx512;
  const WallGeometry* walls;
  std::size_t num_walls;

  // Writes row i's pairs into `rows` from `used` on and returns their
  // number. The candidate runs are listed first (their total bounds the
  // row; `rows` is grown to hold it, never shrunk), then scanned with a
  // branch-free append.
  struct CellRun {
    std::uint32_t begin, end;
    bool later_only;  // own cell: only slots after i (earlier ones list the pair)
  };
  [[gnu::always_inline]] std::size_t Row(std::size_t i, std::vector<std::uint32_t>& rows,
                                         std::size_t used) const {
    const std::int64_t nx = grid.nx, ny = grid.ny, nz = grid.nz;
    std::int64_t c[3];
    grid.Coords(pos[i], c);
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
    const Vec3 lo = grid.lo;
    const float xi = static_cast<float>(pos[i].x - lo.x);
    const float yi = static_cast<float>(pos[i].y - lo.y);
    const float zi = static_cast<float>(pos[i].z - lo.z);
    const float ri = static_cast<float>(rad[i] + skin + slack);
    // Room for a whole vector past the bound (the AVX-512 scan stores 16).
    if (rows.size() < used + bound + 16) rows.resize(2 * (used + bound + 16));
    std::uint32_t* __restrict out = rows.data() + used;
    std::size_t m = 0;
    if (avx512) {
      for (int r = 0; r < num_runs; ++r) {
        m += ScanCellRunAvx512(runs[r].begin, runs[r].end, runs[r].later_only, px, py, pz, pr, items,
                               static_cast<std::uint32_t>(i), xi, yi, zi, ri, out + m);
      }
    } else {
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
  }

  // Appends grain i's wall candidates (walls within r_i + skin) to `out` at
  // m, in wall order, without a branch on the test (every wall is written,
  // m moves on only for a candidate: in a narrow channel a fifth or so of
  // the grains lie near a wall, so a branch would be mispredicted often);
  // returns the new m. `out` has room for every wall.
  [[gnu::always_inline]] std::size_t Walls(std::size_t i, std::uint16_t* __restrict out,
                                           std::size_t m) const {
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
  }
};

}  // namespace

void EngineCore::Rebuild() {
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

void EngineCore::RebuildInTeam(RebuildShared& sh) {
  RebuildThread t;
  t.thread = static_cast<std::size_t>(omp_get_thread_num());
  t.team = static_cast<std::size_t>(team_);
  if (t.thread == 0) BeginRebuild(sh);
  TeamBarrier();
  // The hand-over of the history (phase 5) runs over the thread's blocks of
  // the step's passes (ThreadBlocks: their lists come from and stay in its
  // cache, and its cost, like the passes', follows the contacts); every
  // other phase over an even split of the blocks (its cost follows the
  // grains and the listed pairs); the running sums and the reorder by all
  // threads; the sizing and the cell sort's counts and scatter on thread 0
  // between barriers.
  const std::size_t nb = num_blocks();
  const auto [b_lo, b_hi] = ThreadBlocks();
  t.b_lo = b_lo;
  t.b_hi = b_hi;
  t.e_lo = nb * t.thread / t.team;
  t.e_hi = nb * (t.thread + 1) / t.team;
  t.k_lo = std::min(t.e_lo * kBlockSize, n_);
  t.k_hi = std::min(t.e_hi * kBlockSize, n_);
  if (sh.save_history) SaveHistory(t, sh.totals);
  SizeGrid(t, sh.box);
  SortByCell(t, sh.reorder, sh.team_reorder);
  ListPairs(t, sh.totals);
  HandOverHistory(t);
  TeamBarrier();
  BuildReverseSlots(t, sh);
  TeamBarrier();
  if (t.thread == 0) FinishRebuild(sh);
  TeamBarrier();
}

void EngineCore::BeginRebuild(RebuildShared& sh) {
  const std::size_t team = static_cast<std::size_t>(team_);
  const std::size_t nb = num_blocks();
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

std::uint32_t* EngineCore::RevCount(std::size_t t) {
  // The two saved-offset arrays (dead once the history is handed over) for
  // threads 0 and 1, scratch for more.
  return t == 0 ? old_contact_offset_.data()
         : t == 1 ? old_wall_offset_.data()
                  : rev_count_.data() + (t - 2) * (n_ + 1);
}

void EngineCore::SaveHistory(const RebuildThread& t, std::vector<std::uint32_t>& totals) {
  const std::size_t k_lo = t.k_lo, k_hi = t.k_hi;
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
  if (t.thread == 0) {
    GrowTo(old_contact_other_, old_contact_offset_[n_]);
    GrowTo(old_wall_id_, old_wall_offset_[n_]);
  }
  if (t.thread == t.team - 1) {
    GrowTo(old_contact_spring_, old_contact_offset_[n_]);
    GrowTo(old_wall_spring_, old_wall_offset_[n_]);
  }
  TeamBarrier();
  const std::uint32_t* __restrict nbr_offset = nbr_offset_.data();
  const std::uint32_t* __restrict old_contact_offset = old_contact_offset_.data();
  const std::uint32_t* __restrict wall_offset = wall_offset_.data();
  const std::uint32_t* __restrict old_wall_offset = old_wall_offset_.data();
  for (std::size_t bs = t.e_lo; bs < t.e_hi; ++bs) {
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

// Each thread's box, then theirs (min and max are exact in any order); the
// cells on thread 0.
void EngineCore::SizeGrid(RebuildThread& t, std::vector<Vec3>& box) {
  const Vec3* pos = pos_.data();
  const double skin = config_.skin_m;
  const std::size_t k_lo = t.k_lo, k_hi = t.k_hi, thread = t.thread;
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
  Vec3 lo = box[0], hi = box[1];
  for (std::size_t u = 1; u < t.team; ++u) {
    const Vec3 a = box[2 * u], b = box[2 * u + 1];
    lo = {std::min(lo.x, a.x), std::min(lo.y, a.y), std::min(lo.z, a.z)};
    hi = {std::max(hi.x, b.x), std::max(hi.y, b.y), std::max(hi.z, b.z)};
  }
  t.lo = lo;
  t.hi = hi;
  // Rounding of the scan's floats: each coordinate (|x| <= extent) and
  // radius carries a relative error <= 2^-24, the difference and the sum
  // a few more; 8 x extent x 2^-24 bounds them all with room to spare.
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 2.0 * max_radius_m_ + skin});
  t.slack = 8.0 * (extent + 2.0 * max_radius_m_ + skin) * 0x1p-24;
  if (thread == 0) {
    cell_size_ = 2.0 * max_radius_m_ + skin;
    const double max_cells = std::max(2.0 * static_cast<double>(n_), 64.0);
    const CellGrid grid = CellGrid::Cover(lo, hi, &cell_size_, max_cells);
    grid_dims_[0] = grid.nx;
    grid_dims_[1] = grid.ny;
    grid_dims_[2] = grid.nz;
    grid_origin_ = lo;
    GrowTo(cell_of_, n_);
    GrowTo(cell_start_, static_cast<std::size_t>(grid_dims_[0] * grid_dims_[1] * grid_dims_[2]) + 1);
  }
  TeamBarrier();
  t.nx = grid_dims_[0];
  t.ny = grid_dims_[1];
  t.nz = grid_dims_[2];
  t.inv_cell = 1.0 / cell_size_;
}

// The cells in parallel, the counts and the scatter in slot order (x
// slowest, z fastest); then the reorder, by the team or by thread 0.
void EngineCore::SortByCell(RebuildThread& t, bool reorder, bool team_reorder) {
  const Vec3* pos = pos_.data();
  const double skin = config_.skin_m;
  const std::size_t k_lo = t.k_lo, k_hi = t.k_hi;
  const std::int64_t nx = t.nx, ny = t.ny, nz = t.nz;
  const CellGrid grid{t.lo, nx, ny, nz, t.inv_cell};
  for (std::size_t i = k_lo; i < k_hi; ++i) cell_of_[i] = grid.CellOf(pos[i]);
  TeamBarrier();
  if (t.thread == 0) {
    GrowTo(cell_items_, n_);
    SortIntoCells(cell_of_.data(), n_, grid.CellCount(), cell_start_.data(), cell_items_.data());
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
    const Vec3 lo = t.lo, hi = t.hi;
    const double x_abs = std::max({std::abs(lo.x), std::abs(lo.y), std::abs(lo.z), std::abs(hi.x),
                                   std::abs(hi.y), std::abs(hi.z)}) + skin;
    select_slack_ = static_cast<float>(32.0 * (x_abs + 2.0 * max_radius_m_) * 0x1p-24);
  }
  TeamBarrier();
  t.px = cell_xyzr_.data();
  t.py = t.px + n_;
  t.pz = t.py + n_;
  t.pr = t.pz + n_;
  if (team_reorder) ReorderInTeam(k_lo, k_hi);
  for (std::size_t k = k_lo; k < k_hi; ++k) {
    (reorder ? cell_items_ : old_slot_of_new_)[k] = static_cast<std::uint32_t>(k);
  }
}

// Half list over a half stencil: the particle's own cell (later slots only)
// and the 13 cells after it in lexicographic (dx, dy, dz) order, scanned as
// 6 runs of cells contiguous in memory (z is the fastest cell index):
// (0,0,+1); (0,+1,-1..+1); (+1,dy,-1..+1) for dy = -1, 0, +1. Each pair is
// listed once, in the row of its "owner" i (j may be < i). The candidates
// are read from a packed single-precision copy in cell order (positions
// relative to the grid origin), written here by each thread for its share
// of the cell order; the test's cut-off is widened by a bound on the
// rounding, so every pair within r_i + r_j + skin is listed (a few more
// pairs do not change any result: a pair not in contact contributes exactly
// nothing).
void EngineCore::ListPairs(RebuildThread& t, std::vector<std::uint32_t>& totals) {
  const Vec3* pos = pos_.data();
  const double* rad = radius_.data();
  const Vec3 lo = t.lo;
  float *px = t.px, *py = t.py, *pz = t.pz, *pr = t.pr;
  for (std::size_t k = t.k_lo; k < t.k_hi; ++k) {
    const std::uint32_t j = cell_items_[k];
    px[k] = static_cast<float>(pos[j].x - lo.x);
    py[k] = static_cast<float>(pos[j].y - lo.y);
    pz[k] = static_cast<float>(pos[j].z - lo.z);
    pr[k] = static_cast<float>(rad[j]);
  }
  TeamBarrier();
  const std::size_t num_walls = walls_.size();
  const RowScanner scan{{lo, t.nx, t.ny, t.nz, t.inv_cell},
                        cell_start_.data(),
                        cell_items_.data(),
                        px,
                        py,
                        pz,
                        pr,
                        pos,
                        rad,
                        config_.skin_m,
                        t.slack,
                        avx512_select_,
                        walls_.data(),
                        num_walls};
  // One candidate scan per rebuild: each block lists its rows into its
  // own buffer (thread-local buffers: the blocks' vectors, adjacent in
  // memory, are written once per block, not once per row), then the
  // buffers are concatenated in block order.
  {
    std::vector<std::uint32_t> rows;
    std::vector<std::uint16_t> wrows;
    for (std::size_t b = t.e_lo; b < t.e_hi; ++b) {
      std::size_t used = 0;
      const std::size_t end = std::min((b + 1) * kBlockSize, n_);
      if (wrows.size() < kBlockSize * num_walls) wrows.resize(kBlockSize * num_walls);
      std::size_t wm = 0;
      for (std::size_t i = b * kBlockSize; i < end; ++i) {
        const std::size_t m = scan.Row(i, rows, used);
        nbr_offset_[i + 1] = static_cast<std::uint32_t>(m);
        used += m;
        const std::size_t wbefore = wm;
        wm = scan.Walls(i, wrows.data(), wm);
        wall_offset_[i + 1] = static_cast<std::uint32_t>(wm - wbefore);
      }
      block_nbr_buf_[b].assign(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(used));
      block_wall_buf_[b].assign(wrows.begin(), wrows.begin() + static_cast<std::ptrdiff_t>(wm));
    }
  }
  TeamRunningSums(nbr_offset_.data(), wall_offset_.data(), t.k_lo, t.k_hi, totals, team_barrier_);
  if (t.thread == 0) SizeLists();
  TeamBarrier();
}

// Thread 0: the lists and the batches sized from the running sums.
void EngineCore::SizeLists() {
  const std::size_t nb = num_blocks();
  const std::size_t num_pairs = nbr_offset_[n_];
  std::size_t max_block_pairs = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t end = std::min((b + 1) * kBlockSize, n_);
    max_block_pairs = std::max<std::size_t>(max_block_pairs, nbr_offset_[end] - nbr_offset_[b * kBlockSize]);
  }
  batches_.resize(static_cast<std::size_t>(team_));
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

// The block buffers copied into the lists, over the thread's blocks of the
// passes, each pair's contact history carried over from its previous slots.
void EngineCore::HandOverHistory(const RebuildThread& t) {
  const bool any_old = old_contact_offset_[n_] > 0;
  const std::uint32_t* __restrict old_offset = old_contact_offset_.data();
  const std::uint32_t* __restrict old_other = old_contact_other_.data();
  const Vec3* __restrict old_spring = old_contact_spring_.data();
  const std::uint32_t* __restrict old_slot = old_slot_of_new_.data();
  std::uint32_t* __restrict nbr_j = nbr_j_.data();
  std::uint32_t* __restrict owner = pair_owner_.data();
  std::uint8_t* __restrict contact = pair_contact_.data();
  Vec3* __restrict spring = pair_spring_.data();
  for (std::size_t b = t.b_lo; b < t.b_hi; ++b) {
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

// Reverse slots: the pairs where a slot is the second grain, grouped by that
// grain in pair-list order; the pair pass writes each contact force into its
// pair's reverse slot, so that the gather reads them in sequence. A counting
// sort by second grain: each thread counts the pairs of its blocks (a
// contiguous part of the pair list), so a grain's reverse slots hold thread
// 0's pairs first, then thread 1's, each in list order: the serial order.
// With them, the first and last pair block each gather block depends on; and
// the reverse slots cleared and the reference positions set.
void EngineCore::BuildReverseSlots(const RebuildThread& t, RebuildShared& sh) {
  const std::size_t nb = num_blocks();
  const std::size_t k_lo = t.k_lo, k_hi = t.k_hi, thread = t.thread;
  const std::uint32_t p_lo = nbr_offset_[k_lo], p_hi = nbr_offset_[k_hi];
  {
    std::uint32_t* __restrict count = RevCount(thread);
    std::fill(count, count + n_, 0u);
    const std::uint32_t* __restrict nbr_j = nbr_j_.data();
    for (std::uint32_t p = p_lo; p < p_hi; ++p) ++count[nbr_j[p]];
  }
  TeamBarrier();
  // Per grain, the total and each thread's first slot within the grain's.
  for (std::size_t j = k_lo; j < k_hi; ++j) {
    std::uint32_t run = 0;
    for (std::size_t u = 0; u < t.team; ++u) {
      std::uint32_t& count = RevCount(u)[j];
      const std::uint32_t c = count;
      count = run;
      run += c;
    }
    rev_offset_[j + 1] = run;
  }
  TeamRunningSums(rev_offset_.data(), nullptr, k_lo, k_hi, sh.totals, team_barrier_);
  // The first and last pair block each gather block depends on: itself and
  // the owner blocks of the pairs whose second grain it holds (they write
  // its reverse slots and read its grains' positions, which its gather
  // moves).
  {
    std::uint32_t* __restrict count = RevCount(thread);
    const std::uint32_t* __restrict nbr_j = nbr_j_.data();
    const std::uint32_t* __restrict rev_offset = rev_offset_.data();
    std::uint32_t* __restrict rev_slot = rev_slot_.data();
    std::uint32_t* __restrict first = sh.first_of.data() + thread * nb;
    std::uint32_t* __restrict after = sh.after_of.data() + thread * nb;
    for (std::size_t b = 0; b < nb; ++b) {
      first[b] = after[b] = static_cast<std::uint32_t>(b);
    }
    for (std::size_t b = t.e_lo; b < t.e_hi; ++b) {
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
  const Vec3* pos = pos_.data();
  const double* rad = radius_.data();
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

void EngineCore::FinishRebuild(const RebuildShared& sh) {
  const std::size_t nb = num_blocks();
  const std::size_t team = static_cast<std::size_t>(team_);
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

}  // namespace impactfit::dem
