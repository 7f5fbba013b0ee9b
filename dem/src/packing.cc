// The box packer (packing.h): a test and benchmark fixture (the engine's
// golden test, dem_bench, the settling tests), not the scene's packer.
// The scene's (dem/scene/src/packing.cc: stratified diameters, FIRE on a
// soft energy, the prism's six planes, grains returned in cell order) is
// another algorithm with other results; either in the other's place changes
// pinned bits (the engine golden hash 0x6edbc3ffb784425b, dem_bench's
// 0a90e78e0b07339e, or every scene packing), so both stay. The cell grid is
// the engine's (cell_grid.h); docs/engine.md, "Packers and cell grids".
#include "impactfit/dem/packing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cell_grid.h"

#include "impactfit/core/format.h"

namespace impactfit::dem {
namespace {

double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

}  // namespace

Violations BoxPackingConfig::Validate() const {
  Violations v;
  if (!IsFinite(min_corner_m) || !IsFinite(max_corner_m)) {
    v.Add("min_corner_m/max_corner_m = non-finite; must be finite");
  }
  if (!(min_diameter_m > 0.0 && std::isfinite(min_diameter_m))) {
    v.Add("min_diameter_m = " + FormatNumber(min_diameter_m, 10) + "; must be finite and > 0");
  }
  if (!(max_diameter_m >= min_diameter_m && std::isfinite(max_diameter_m))) {
    v.Add("max_diameter_m = " + FormatNumber(max_diameter_m, 10) + "; must be finite and >= min_diameter_m");
  }
  const double e[3] = {max_corner_m.x - min_corner_m.x, max_corner_m.y - min_corner_m.y,
                       max_corner_m.z - min_corner_m.z};
  for (int a = 0; a < 3; ++a) {
    if (!(e[a] > max_diameter_m)) {
      v.Add("max_corner_m - min_corner_m = " + FormatNumber(e[a], 10) + " along axis " + std::to_string(a) +
            "; must exceed max_diameter_m");
    }
  }
  if (!(porosity > 0.36 && porosity < 1.0)) {
    v.Add("porosity = " + FormatNumber(porosity, 10) + "; must be in (0.36, 1) (denser is not contact-free)");
  }
  if (max_sweeps < 1) v.Add("max_sweeps = " + std::to_string(max_sweeps) + "; must be >= 1");
  return v;
}

Packing PackBox(const BoxPackingConfig& config) {
  config.Validate().ThrowIfAny();
  const double a = config.min_diameter_m, b = config.max_diameter_m;
  // E[D^3] for D uniform in [a, b].
  const double mean_d3 = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  const Vec3 lo = config.min_corner_m, hi = config.max_corner_m;
  const double volume = (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
  const double grain_volume = std::numbers::pi / 6.0 * mean_d3;
  const std::size_t n =
      static_cast<std::size_t>(std::llround((1.0 - config.porosity) * volume / grain_volume));
  std::mt19937_64 rng(config.seed);
  Packing out;
  out.radii_m.resize(n);
  out.centres_m.resize(n);
  double solid = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = a + (b - a) * Uniform01(rng);
    out.radii_m[i] = 0.5 * d;
    solid += std::numbers::pi / 6.0 * d * d * d;
  }
  out.porosity = 1.0 - solid / volume;
  auto clamp_inside = [&](Vec3& x, double r) {
    x.x = std::clamp(x.x, lo.x + r, hi.x - r);
    x.y = std::clamp(x.y, lo.y + r, hi.y - r);
    x.z = std::clamp(x.z, lo.z + r, hi.z - r);
  };
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 x{lo.x + (hi.x - lo.x) * Uniform01(rng), lo.y + (hi.y - lo.y) * Uniform01(rng),
           lo.z + (hi.z - lo.z) * Uniform01(rng)};
    clamp_inside(x, out.radii_m[i]);
    out.centres_m[i] = x;
  }

  // Cell grid over the box, cells one largest diameter wide (no cap on the
  // cell count: the box is dense enough for a cell per grain or so).
  double cell = b;
  const CellGrid grid = CellGrid::Cover(lo, hi, &cell, std::numeric_limits<double>::infinity());
  const std::int64_t dims[3] = {grid.nx, grid.ny, grid.nz};
  const std::size_t num_cells = grid.CellCount();
  std::vector<std::uint32_t> start(num_cells + 1), items(n), cell_of(n);
  // Pairs are pushed a little beyond contact so the sweeps settle quickly.
  const double gap = 2e-2 * a;
  for (int sweep = 1; sweep <= config.max_sweeps; ++sweep) {
    for (std::size_t i = 0; i < n; ++i) cell_of[i] = grid.CellOf(out.centres_m[i]);
    SortIntoCells(cell_of.data(), n, num_cells, start.data(), items.data());

    std::size_t overlaps = 0;
    double min_gap = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      std::int64_t c[3];
      grid.Coords(out.centres_m[i], c);
      for (std::int64_t ix = std::max<std::int64_t>(c[0] - 1, 0); ix <= std::min(c[0] + 1, dims[0] - 1); ++ix) {
        for (std::int64_t iy = std::max<std::int64_t>(c[1] - 1, 0); iy <= std::min(c[1] + 1, dims[1] - 1); ++iy) {
          for (std::int64_t iz = std::max<std::int64_t>(c[2] - 1, 0); iz <= std::min(c[2] + 1, dims[2] - 1); ++iz) {
            const std::size_t cc = grid.Index(ix, iy, iz);
            for (std::uint32_t k = start[cc]; k < start[cc + 1]; ++k) {
              const std::size_t j = items[k];
              if (j <= i) continue;
              const Vec3 d = out.centres_m[i] - out.centres_m[j];
              const double dist = Norm(d);
              const double rs = out.radii_m[i] + out.radii_m[j];
              min_gap = std::min(min_gap, dist - rs);
              if (dist >= rs) continue;
              ++overlaps;
              Vec3 dir;
              if (dist > 0.0) {
                dir = (1.0 / dist) * d;
              } else {
                dir = Vec3{1.0, 0.0, 0.0};
              }
              const double push = 0.5 * (rs - dist + gap);
              out.centres_m[i] += push * dir;
              out.centres_m[j] -= push * dir;
              clamp_inside(out.centres_m[i], out.radii_m[i]);
              clamp_inside(out.centres_m[j], out.radii_m[j]);
            }
          }
        }
      }
    }
    if (overlaps == 0) {
      out.sweeps = sweep;
      out.min_gap_m = n > 1 ? min_gap : 0.0;
      return out;
    }
  }
  throw std::runtime_error("PackBox: overlaps remain after max_sweeps = " +
                           std::to_string(config.max_sweeps) + " sweeps at porosity " +
                           FormatNumber(out.porosity, 10) + "; raise the porosity or max_sweeps");
}

}  // namespace impactfit::dem
