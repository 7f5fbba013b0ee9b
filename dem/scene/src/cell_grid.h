// A uniform cell grid over an axis-aligned box with counting-sort binning.
// Positions outside the box are clamped into the edge cells; clamping is
// 1-Lipschitz per axis, so two points closer than one cell size still fall
// into the same or adjacent cells.
//
// The scene packer's grid, kept apart from the engine's (dem/src/cell_grid.h):
// its cells are stretched to fill the prism (n = floor(extent / cell), width
// extent / n) where the engine's are exactly `cell` wide with a partial last
// cell, and the binning fixes the order of the returned grains. With the
// engine's cells, packing_bench's T01 (D 0.2 m, n0 0.45) packs in the same
// 477 FIRE iterations but its positions hash goes from 1ae3c07ac36dbee3 to
// b640527d05e4234b: every downstream run would change. docs/engine.md,
// "Packers and cell grids".
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace impactfit::scene::internal {

class CellGrid {
 public:
  // Box [lo, lo + extent] per axis; cells at least min_cell_m wide, and
  // wider if needed to keep the count <= max_cells (a sparse cloud of points
  // must not allocate a huge grid).
  CellGrid(const double lo[3], const double extent_m[3], double min_cell_m,
           std::int64_t max_cells) {
    double cell_m = min_cell_m;
    for (;;) {
      double count = 1;
      for (int a = 0; a < 3; ++a) {
        lo_[a] = lo[a];
        const double n = std::floor(extent_m[a] / cell_m);
        n_[a] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::min(n, 1e9)));
        inv_cell_[a] = static_cast<double>(n_[a]) / extent_m[a];
        count *= static_cast<double>(n_[a]);
      }
      if (count <= static_cast<double>(std::max<std::int64_t>(1, max_cells))) break;
      cell_m *= 1.25;
    }
  }

  std::int64_t n(int axis) const { return n_[axis]; }
  std::int64_t CellCount() const { return n_[0] * n_[1] * n_[2]; }

  std::int64_t Coord(int axis, double v) const {
    const double c = std::floor((v - lo_[axis]) * inv_cell_[axis]);
    if (!(c >= 0.0)) return 0;  // also NaN
    return std::min(static_cast<std::int64_t>(c), n_[axis] - 1);
  }
  std::int64_t Index(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
    return (ix * n_[1] + iy) * n_[2] + iz;
  }
  std::int64_t CellOf(double x, double y, double z) const {
    return Index(Coord(0, x), Coord(1, y), Coord(2, z));
  }

  // Bins the points: afterwards the points of cell c are
  // order()[start()[c] .. start()[c + 1]), in increasing point index.
  void Bin(const std::vector<double>& x, const std::vector<double>& y,
           const std::vector<double>& z) {
    const std::size_t np = x.size();
    const auto nc = static_cast<std::size_t>(CellCount());
    cell_of_.resize(np);
    start_.assign(nc + 1, 0);
    for (std::size_t i = 0; i < np; ++i) {
      const auto c = static_cast<std::size_t>(CellOf(x[i], y[i], z[i]));
      cell_of_[i] = c;
      ++start_[c + 1];
    }
    for (std::size_t c = 0; c < nc; ++c) start_[c + 1] += start_[c];
    order_.resize(np);
    fill_ = std::vector<std::size_t>(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < np; ++i) order_[fill_[cell_of_[i]]++] = i;
  }

  const std::vector<std::size_t>& start() const { return start_; }
  const std::vector<std::size_t>& order() const { return order_; }
  const std::vector<std::size_t>& cell_of() const { return cell_of_; }

  // Calls f(j) for every point j in the 27 cells around point i's cell.
  template <typename F>
  void ForEachNear(std::size_t i, F&& f) const {
    const auto c = static_cast<std::int64_t>(cell_of_[i]);
    const std::int64_t iz = c % n_[2];
    const std::int64_t iy = (c / n_[2]) % n_[1];
    const std::int64_t ix = c / (n_[2] * n_[1]);
    for (std::int64_t ax = std::max<std::int64_t>(0, ix - 1); ax <= std::min(n_[0] - 1, ix + 1); ++ax)
      for (std::int64_t ay = std::max<std::int64_t>(0, iy - 1); ay <= std::min(n_[1] - 1, iy + 1); ++ay)
        for (std::int64_t az = std::max<std::int64_t>(0, iz - 1); az <= std::min(n_[2] - 1, iz + 1);
             ++az) {
          const auto cc = static_cast<std::size_t>(Index(ax, ay, az));
          for (std::size_t k = start_[cc]; k < start_[cc + 1]; ++k) f(order_[k]);
        }
  }

 private:
  double lo_[3] = {0, 0, 0};
  double inv_cell_[3] = {1, 1, 1};
  std::int64_t n_[3] = {1, 1, 1};
  std::vector<std::size_t> start_, order_, cell_of_, fill_;
};

}  // namespace impactfit::scene::internal
