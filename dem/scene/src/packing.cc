// The scene's packer (packing.h has the method). The box packer
// dem::PackBox (dem/src/packing.cc) is a different algorithm kept for the
// engine's pinned tests and dem_bench; neither can replace the other
// without changing pinned results (docs/engine.md, "Packers and cell
// grids").
#include "impactfit/scene/packing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "cell_grid.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/core/simd.h"

namespace impactfit::scene {
namespace {

using internal::CellGrid;

// Doubles in [0, 1) from the top 53 bits (std::uniform_real_distribution is
// implementation-defined; this is not).
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Integer in [0, n) by rejection (unbiased, deterministic).
  std::uint64_t Below(std::uint64_t n) {
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() -
                                std::numeric_limits<std::uint64_t>::max() % n;
    for (;;) {
      const std::uint64_t r = engine_();
      if (r < limit) return r % n;
    }
  }

 private:
  std::mt19937_64 engine_;
};

// Grid size cap: a few cells per grain.
std::int64_t MaxCells(std::size_t n) { return 4 * static_cast<std::int64_t>(n) + 64; }

// The six boundary planes in a form the inner loop evaluates cheaply:
// dist = nx x + ny y + nz z + c (inward normals).
struct FlatPlane {
  double nx, ny, nz, c;
};

std::vector<FlatPlane> Flatten(const std::vector<Plane>& planes) {
  std::vector<FlatPlane> out;
  for (const auto& p : planes)
    out.push_back({p.normal.x, p.normal.y, p.normal.z, -Dot(p.normal, p.point)});
  return out;
}

// Stratified uniform diameters, shuffled, scaled to the exact solid volume.
std::vector<double> DrawDiameters(const SceneConfig& cfg, std::size_t n, double solid_volume_m3,
                                  Random& rng) {
  const double dmin = cfg.MinDiameter_m();
  const double dmax = cfg.MaxDiameter_m();
  const double margin = 1.0 / static_cast<double>(n);
  const double lo = dmin * (1.0 + margin);
  const double hi = dmax * (1.0 - margin);
  std::vector<double> d(n);
  double sum_d3 = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double u = (static_cast<double>(k) + rng.Uniform()) / static_cast<double>(n);
    d[k] = hi > lo ? lo + (hi - lo) * u : 0.5 * (dmin + dmax);
    sum_d3 += d[k] * d[k] * d[k];
  }
  for (std::size_t k = n; k > 1; --k) std::swap(d[k - 1], d[rng.Below(k)]);
  const double s = std::cbrt(solid_volume_m3 / (std::numbers::pi / 6.0 * sum_d3));
  for (double& v : d) {
    v *= s;
    if (v < dmin * (1 - 1e-12) || v > dmax * (1 + 1e-12))
      throw std::logic_error("packing: a scaled diameter " + FormatNumber(v) +
                             " m left [Dmin, Dmax] (scale " + FormatNumber(s) + ")");
  }
  return d;
}

// For m overlapping pairs with separation (x, y, z), squared distance d2 and
// contact distance s: s becomes the overlap s - |d| and (x, y, z) the unit
// normal d/|d| ((1, 0, 0) for coincident centres). Returns the largest overlap.
IMPACTFIT_SIMD_CLONES double OverlapsAndNormals(std::size_t m, const double* d2, double* s,
                                                      double* x, double* y, double* z) {
  double max_overlap = 0;
#pragma omp simd reduction(max : max_overlap)
  for (std::size_t q = 0; q < m; ++q) {
    const bool apart = d2[q] > 0.0;
    const double d = std::sqrt(d2[q]);
    const double div = apart ? d : 1.0;
    const double ov = apart ? s[q] - d : s[q];
    x[q] = apart ? x[q] / div : 1.0;
    y[q] = apart ? y[q] / div : 0.0;
    z[q] = apart ? z[q] / div : 0.0;
    s[q] = ov;
    max_overlap = max_overlap > ov ? max_overlap : ov;
  }
  return max_overlap;
}

class OverlapRemover {
 public:
  OverlapRemover(const PrismGeometry& g, const std::vector<FlatPlane>& planes, double skin_m,
                 Packing* p, std::vector<double> inflated_radius_m)
      : planes_(planes), skin_m_(skin_m), p_(*p), a_(std::move(inflated_radius_m)) {
    const double amax = *std::max_element(a_.begin(), a_.end());
    const double lo[3] = {-g.L_m, 0.0, 0.0};
    const double ext[3] = {g.L_m, g.b_m, g.h0_m};
    grid_.emplace_back(lo, ext, 2.0 * amax + skin_m_, MaxCells(a_.size()));
    const std::size_t n = a_.size();
    vx_.assign(n, 0.0);
    vy_.assign(n, 0.0);
    vz_.assign(n, 0.0);
    fx_.assign(n, 0.0);
    fy_.assign(n, 0.0);
    fz_.assign(n, 0.0);
  }

  // FIRE until no inflated overlap is left; returns false at the budget.
  // tolerance_m: the largest inflated overlap accepted as "none".
  bool Run(std::int64_t max_iterations, double tolerance_m) {
    constexpr double kDtStart = 0.05, kDtMax = 0.5, kDtMin = 1e-4;
    constexpr double kAlphaStart = 0.1, kFAlpha = 0.99, kFInc = 1.1, kFDec = 0.5;
    constexpr int kNDelay = 5;
    double dt = kDtStart, alpha = kAlphaStart;
    int n_positive = 0;
    const std::size_t n = a_.size();
    RebuildNeighbours();
    double max_disp2 = 0;
    for (iterations_ = 0; iterations_ < max_iterations; ++iterations_) {
      if (max_disp2 > 0.25 * skin_m_ * skin_m_) RebuildNeighbours();
      const double max_overlap = ComputeForces();
      if (max_overlap <= tolerance_m) return true;
      double power = 0, v2 = 0, f2 = 0;
      for (std::size_t i = 0; i < n; ++i) {
        power += fx_[i] * vx_[i] + fy_[i] * vy_[i] + fz_[i] * vz_[i];
        v2 += vx_[i] * vx_[i] + vy_[i] * vy_[i] + vz_[i] * vz_[i];
        f2 += fx_[i] * fx_[i] + fy_[i] * fy_[i] + fz_[i] * fz_[i];
      }
      if (power > 0.0) {
        if (++n_positive > kNDelay) {
          dt = std::min(dt * kFInc, kDtMax);
          alpha *= kFAlpha;
        }
      } else {
        // FIRE 2.0: step back half of the last step, stop, shorten the step.
        for (std::size_t i = 0; i < n; ++i) {
          p_.x_m[i] -= 0.5 * dt * vx_[i];
          p_.y_m[i] -= 0.5 * dt * vy_[i];
          p_.z_m[i] -= 0.5 * dt * vz_[i];
          vx_[i] = vy_[i] = vz_[i] = 0.0;
        }
        n_positive = 0;
        dt = std::max(dt * kFDec, kDtMin);
        alpha = kAlphaStart;
        v2 = power = 0;
      }
      // Semi-implicit Euler v' = v + dt F, mixed towards F (FIRE):
      // v'' = (1 - alpha) v' + alpha |v'| F/|F|, |v'|^2 = v2 + 2 dt P + dt^2 f2.
      const bool mixing = power > 0.0 && f2 > 0.0;
      const double keep = mixing ? 1.0 - alpha : 1.0;
      const double mix =
          mixing ? alpha * std::sqrt((v2 + 2.0 * dt * power + dt * dt * f2) / f2) : 0.0;
      const double kdt = keep * dt;
      max_disp2 = 0;
      for (std::size_t i = 0; i < n; ++i) {
        vx_[i] = keep * vx_[i] + (kdt + mix) * fx_[i];
        vy_[i] = keep * vy_[i] + (kdt + mix) * fy_[i];
        vz_[i] = keep * vz_[i] + (kdt + mix) * fz_[i];
        p_.x_m[i] += dt * vx_[i];
        p_.y_m[i] += dt * vy_[i];
        p_.z_m[i] += dt * vz_[i];
        const double dx = p_.x_m[i] - ref_x_[i], dy = p_.y_m[i] - ref_y_[i],
                     dz = p_.z_m[i] - ref_z_[i];
        max_disp2 = std::max(max_disp2, dx * dx + dy * dy + dz * dz);
      }
    }
    return false;
  }

  std::int64_t iterations() const { return iterations_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  double last_max_overlap_m() const { return last_max_overlap_m_; }

 private:
  // Verlet pair list: every pair closer than a_i + a_j + skin, found with a
  // half stencil (own cell + 13 forward neighbours) on cell-sorted copies.
  void RebuildNeighbours() {
    ++rebuilds_;
    CellGrid& grid = grid_.front();
    grid.Bin(p_.x_m, p_.y_m, p_.z_m);
    const auto& order = grid.order();
    const auto& start = grid.start();
    const std::size_t n = a_.size();
    sx_.resize(n);
    sy_.resize(n);
    sz_.resize(n);
    sa_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = order[k];
      sx_[k] = p_.x_m[i];
      sy_[k] = p_.y_m[i];
      sz_[k] = p_.z_m[i];
      sa_[k] = a_[i] + skin_m_;
    }
    // Branch-free: every tested pair is written at the end of the list, which
    // grows only when it is within reach (the lists are kept as buffers
    // between rebuilds, pair_count_ long).
    pair_count_ = 0;
    const std::int64_t nx = grid.n(0), ny = grid.n(1), nz = grid.n(2);
    auto scan = [&](std::size_t k0, std::size_t k1, std::size_t l0, std::size_t l1, bool same) {
      const std::size_t bound = pair_count_ + (k1 - k0) * (l1 - l0);
      if (bound > pair_i_.size()) {
        pair_i_.resize(std::max(bound, 2 * pair_i_.size()));
        pair_j_.resize(pair_i_.size());
      }
      std::uint32_t* pi = pair_i_.data();
      std::uint32_t* pj = pair_j_.data();
      std::size_t count = pair_count_;
      for (std::size_t k = k0; k < k1; ++k) {
        const double xk = sx_[k], yk = sy_[k], zk = sz_[k], ak = sa_[k];
        const auto ok = static_cast<std::uint32_t>(order[k]);
        for (std::size_t l = same ? k + 1 : l0; l < l1; ++l) {
          const double dx = xk - sx_[l], dy = yk - sy_[l], dz = zk - sz_[l];
          const double cut = ak + sa_[l] - skin_m_;
          pi[count] = ok;
          pj[count] = static_cast<std::uint32_t>(order[l]);
          count += dx * dx + dy * dy + dz * dz < cut * cut ? 1 : 0;
        }
      }
      pair_count_ = count;
    };
    for (std::int64_t ix = 0; ix < nx; ++ix)
      for (std::int64_t iy = 0; iy < ny; ++iy)
        for (std::int64_t iz = 0; iz < nz; ++iz) {
          const auto c = static_cast<std::size_t>(grid.Index(ix, iy, iz));
          scan(start[c], start[c + 1], start[c], start[c + 1], true);
          for (std::int64_t dx = 0; dx <= 1; ++dx)
            for (std::int64_t dy = (dx == 0 ? 0 : -1); dy <= 1; ++dy)
              for (std::int64_t dz = (dx == 0 && dy == 0 ? 1 : -1); dz <= 1; ++dz) {
                const std::int64_t jx = ix + dx, jy = iy + dy, jz = iz + dz;
                if (jx >= nx || jy < 0 || jy >= ny || jz < 0 || jz >= nz) continue;
                const auto cc = static_cast<std::size_t>(grid.Index(jx, jy, jz));
                scan(start[c], start[c + 1], start[cc], start[cc + 1], false);
              }
        }
    // (grain, plane) candidates: closer than a_i + skin to the plane.
    near_grain_.clear();
    near_plane_.clear();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t q = 0; q < planes_.size(); ++q) {
        const FlatPlane& pl = planes_[q];
        if (pl.nx * p_.x_m[i] + pl.ny * p_.y_m[i] + pl.nz * p_.z_m[i] + pl.c < a_[i] + skin_m_) {
          near_grain_.push_back(static_cast<std::uint32_t>(i));
          near_plane_.push_back(static_cast<std::uint8_t>(q));
        }
      }
    ref_x_ = p_.x_m;
    ref_y_ = p_.y_m;
    ref_z_ = p_.z_m;
  }

  // Forces -grad E; returns the largest inflated overlap (<= 0: none).
  double ComputeForces() {
    std::fill(fx_.begin(), fx_.end(), 0.0);
    std::fill(fy_.begin(), fy_.end(), 0.0);
    std::fill(fz_.begin(), fz_.end(), 0.0);
    double max_overlap = 0;
    const double* x = p_.x_m.data();
    const double* y = p_.y_m.data();
    const double* z = p_.z_m.data();
    for (std::size_t k = 0; k < near_grain_.size(); ++k) {
      const std::size_t i = near_grain_[k];
      const FlatPlane& pl = planes_[near_plane_[k]];
      const double ov = a_[i] - (pl.nx * x[i] + pl.ny * y[i] + pl.nz * z[i] + pl.c);
      if (ov > 0.0) {
        max_overlap = std::max(max_overlap, ov);
        fx_[i] += ov * pl.nx;
        fy_[i] += ov * pl.ny;
        fz_[i] += ov * pl.nz;
      }
    }
    // Three passes: a branch-free overlap test compacting the overlapping
    // pairs (in list order), their overlaps and unit normals on contiguous
    // arrays (SIMD), and the scatter in list order. Each pair's arithmetic and
    // the order of the sums into each force are those of one loop over the
    // list, so the packing is the same bits; the passes only avoid a
    // mispredicted branch per listed pair and let sqrt and the divisions run
    // several pairs at a time.
    const std::size_t np = pair_count_;
    hit_k_.resize(np + 1);
    hit_x_.resize(np + 1);
    hit_y_.resize(np + 1);
    hit_z_.resize(np + 1);
    hit_d2_.resize(np + 1);
    hit_s_.resize(np + 1);
    std::size_t m = 0;
    for (std::size_t k = 0; k < np; ++k) {
      const std::size_t i = pair_i_[k], j = pair_j_[k];
      const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      const double d2 = dx * dx + dy * dy + dz * dz;
      const double s = a_[i] + a_[j];
      hit_k_[m] = static_cast<std::uint32_t>(k);
      hit_x_[m] = dx;
      hit_y_[m] = dy;
      hit_z_[m] = dz;
      hit_d2_[m] = d2;
      hit_s_[m] = s;
      m += d2 >= s * s ? 0 : 1;  // as the single loop's test: a NaN distance counts
    }
    max_overlap = std::max(max_overlap, OverlapsAndNormals(m, hit_d2_.data(), hit_s_.data(),
                                                           hit_x_.data(), hit_y_.data(), hit_z_.data()));
    const double* ov = hit_s_.data();
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t k = hit_k_[q];
      const std::size_t i = pair_i_[k], j = pair_j_[k];
      const double ux = hit_x_[q], uy = hit_y_[q], uz = hit_z_[q];
      fx_[i] += ov[q] * ux;
      fy_[i] += ov[q] * uy;
      fz_[i] += ov[q] * uz;
      fx_[j] -= ov[q] * ux;
      fy_[j] -= ov[q] * uy;
      fz_[j] -= ov[q] * uz;
    }
    last_max_overlap_m_ = max_overlap;
    return max_overlap;
  }

  const std::vector<FlatPlane>& planes_;
  double skin_m_;
  Packing& p_;
  std::vector<double> a_;
  std::vector<CellGrid> grid_;  // one element (CellGrid has no default constructor)
  std::vector<double> vx_, vy_, vz_, fx_, fy_, fz_, ref_x_, ref_y_, ref_z_;
  std::vector<double> sx_, sy_, sz_, sa_;  // cell-sorted copies (rebuild only)
  std::vector<std::uint32_t> pair_i_, pair_j_;  // the first pair_count_ entries are the list
  std::size_t pair_count_ = 0;
  // The overlapping pairs of one force pass (ComputeForces): list index,
  // separation (then unit normal), squared distance, contact distance (then
  // overlap).
  std::vector<std::uint32_t> hit_k_;
  std::vector<double> hit_x_, hit_y_, hit_z_, hit_d2_, hit_s_;
  std::vector<std::uint32_t> near_grain_;
  std::vector<std::uint8_t> near_plane_;
  std::int64_t iterations_ = 0;
  std::int64_t rebuilds_ = 0;
  double last_max_overlap_m_ = 0;
};

// Permutes the grains into x-major cell order.
void SortByCell(const PrismGeometry& g, double cell_m, Packing* p) {
  const double lo[3] = {-g.L_m, 0.0, 0.0};
  const double ext[3] = {g.L_m, g.b_m, g.h0_m};
  CellGrid grid(lo, ext, cell_m, MaxCells(p->size()));
  grid.Bin(p->x_m, p->y_m, p->z_m);
  const auto& order = grid.order();
  auto permute = [&order](std::vector<double>& v) {
    std::vector<double> out(v.size());
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
    v.swap(out);
  };
  permute(p->x_m);
  permute(p->y_m);
  permute(p->z_m);
  permute(p->radius_m);
}

}  // namespace

Violations PackingOptions::Validate() const {
  Violations v;
  if (!(std::isfinite(inflation) && inflation >= 1e-8 && inflation <= 0.01))
    v.Add("inflation = " + FormatNumber(inflation) + "; must be in [1e-8, 0.01]");
  if (!(std::isfinite(insertion_margin) && insertion_margin >= 0.0 && insertion_margin <= 1.0))
    v.Add("insertion_margin = " + FormatNumber(insertion_margin) + "; must be in [0, 1]");
  if (max_iterations < 1)
    v.Add("max_iterations = " + std::to_string(max_iterations) + "; must be >= 1");
  return v;
}

GapReport CheckGaps(const Packing& p, const std::vector<Plane>& planes) {
  GapReport r;
  r.min_pair_gap_m = std::numeric_limits<double>::infinity();
  r.min_plane_gap_m = std::numeric_limits<double>::infinity();
  const std::size_t n = p.size();
  if (n == 0) return r;
  double lo[3] = {p.x_m[0], p.y_m[0], p.z_m[0]};
  double hi[3] = {lo[0], lo[1], lo[2]};
  double rmax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double c[3] = {p.x_m[i], p.y_m[i], p.z_m[i]};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], c[a]);
      hi[a] = std::max(hi[a], c[a]);
    }
    rmax = std::max(rmax, p.radius_m[i]);
    for (const auto& pl : planes) {
      const double gap = pl.SignedDistance_m({c[0], c[1], c[2]}) - p.radius_m[i];
      r.min_plane_gap_m = std::min(r.min_plane_gap_m, gap);
      if (gap < 0.0) ++r.plane_violations;
    }
  }
  const double cell_m = std::max(2.0 * rmax, 1e-300);
  double ext[3];
  for (int a = 0; a < 3; ++a) ext[a] = std::max(hi[a] - lo[a], cell_m);
  CellGrid grid(lo, ext, cell_m, MaxCells(n));
  grid.Bin(p.x_m, p.y_m, p.z_m);
  for (std::size_t i = 0; i < n; ++i) {
    grid.ForEachNear(i, [&](std::size_t j) {
      if (j <= i) return;
      ++r.close_pairs;
      const double dx = p.x_m[i] - p.x_m[j], dy = p.y_m[i] - p.y_m[j], dz = p.z_m[i] - p.z_m[j];
      const double gap = std::sqrt(dx * dx + dy * dy + dz * dz) - p.radius_m[i] - p.radius_m[j];
      r.min_pair_gap_m = std::min(r.min_pair_gap_m, gap);
      if (gap < 0.0) ++r.overlapping_pairs;
    });
  }
  return r;
}

Packing GeneratePacking(const SceneConfig& cfg, const PackingOptions& options) {
  Violations violations;
  violations.Append(cfg.Validate());
  violations.Append(options.Validate());
  violations.ThrowIfAny();

  const PrismGeometry g = cfg.Geometry();
  const std::vector<Plane> planes = g.BoundaryPlanes();
  Packing p;
  p.prism_volume_m3 = g.Volume_m3();
  const double target_solid_m3 = (1.0 - cfg.n0) * p.prism_volume_m3;
  const auto n = static_cast<std::size_t>(std::max(1.0, cfg.ExpectedParticleCount()));

  Random rng(cfg.seed);
  const std::vector<double> diameters = DrawDiameters(cfg, n, target_solid_m3, rng);
  p.x_m.resize(n);
  p.y_m.resize(n);
  p.z_m.resize(n);
  p.radius_m.resize(n);
  const double sin_a = g.SinAlpha(), cos_a = g.CosAlpha();
  for (std::size_t i = 0; i < n; ++i) {
    const double r = 0.5 * diameters[i];
    p.radius_m[i] = r;
    // Rejection sampling in the box, keeping centres >= m from the front.
    const double m = options.insertion_margin * r;
    for (;;) {
      const double x = rng.Uniform(-g.L_m + m, -m * sin_a);
      const double y = rng.Uniform(m, g.b_m - m);
      const double z = rng.Uniform(m, g.h0_m - m);
      if (-(x * sin_a + z * cos_a) >= m) {
        p.x_m[i] = x;
        p.y_m[i] = y;
        p.z_m[i] = z;
        break;
      }
    }
  }
  SortByCell(g, cfg.MaxDiameter_m(), &p);

  std::vector<double> inflated(n);
  for (std::size_t i = 0; i < n; ++i) inflated[i] = p.radius_m[i] * (1.0 + options.inflation);
  const std::vector<FlatPlane> flat = Flatten(planes);
  OverlapRemover remover(g, flat, 0.1 * cfg.D_m, &p, std::move(inflated));
  // Overlaps of the inflated grains below 1 % of the inflation margin are
  // accepted: they leave true gaps >= 0.99 inflation r > 0, and positions
  // cannot resolve much less (one ulp of x is ~1e-16 L, and FIRE stalls on
  // the last 1e-16 D of an overlap).
  const double tolerance_m = 0.01 * options.inflation * 0.5 * cfg.MinDiameter_m();
  const bool converged = remover.Run(options.max_iterations, tolerance_m);
  p.iterations = remover.iterations();
  p.neighbour_rebuilds = remover.rebuilds();
  if (!converged)
    throw std::runtime_error(
        "packing: overlaps remain at n0 = " + FormatNumber(cfg.n0) + " after " +
        std::to_string(p.iterations) + " iterations (largest overlap " +
        FormatNumber(remover.last_max_overlap_m() / cfg.D_m) +
        " D); the grains jam: raise n0 or max_iterations");
  SortByCell(g, cfg.MaxDiameter_m(), &p);

  double solid = 0;
  for (const double r : p.radius_m) solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  p.solid_volume_m3 = solid;
  p.porosity = 1.0 - solid / p.prism_volume_m3;

  const GapReport check = CheckGaps(p, planes);
  p.min_gap_m = std::min(check.min_pair_gap_m, check.min_plane_gap_m);
  if (check.overlapping_pairs > 0 || check.plane_violations > 0)
    throw std::logic_error("packing: exact check found " + std::to_string(check.overlapping_pairs) +
                           " overlapping pairs and " + std::to_string(check.plane_violations) +
                           " plane violations (min gap " + FormatNumber(p.min_gap_m) + " m)");
  return p;
}

}  // namespace impactfit::scene
