// The uniform cell grid of the engine's neighbour search
// (neighbour_list.cc) and of the box packer (packing.cc): cells `cell` wide
// from the box's low corner, enough of them to cover it (the last one
// partial), x-major (z fastest); a position's cell is truncated
// (x - lo) / cell per axis, clamped into the grid; the items of each cell
// are listed by a stable counting sort (increasing index within a cell).
//
// The scene's packer has its own grid (dem/scene/src/cell_grid.h), whose
// cells are stretched to fill the prism exactly (n = floor(extent / cell),
// width extent / n): its binning fixes the order in which the scene returns
// its grains, so this grid in its place re-orders every packing (measured:
// packing_bench's T01 at D = 0.2 m, n0 = 0.45, positions hash 1ae3c07ac36dbee3
// becomes b640527d05e4234b, same 477 FIRE iterations) and with it every
// downstream run's bits. docs/engine.md, "Packers and cell grids".
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "impactfit/dem/vec3.h"

namespace impactfit::dem {

struct CellGrid {
  Vec3 lo;
  std::int64_t nx, ny, nz;
  double inv_cell;

  // The grid over [lo, hi] with cells at least `cell` wide: widened by 1.25
  // until at most max_cells cells (a sparse scene must not allocate a huge
  // grid; coarser cells stay correct). *cell is set to the width used.
  static CellGrid Cover(const Vec3& lo, const Vec3& hi, double* cell, double max_cells) {
    CellGrid g{lo, 1, 1, 1, 0.0};
    for (;;) {
      const double e[3] = {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
      std::int64_t dims[3];
      double total = 1.0;
      for (int a = 0; a < 3; ++a) {
        dims[a] = static_cast<std::int64_t>(std::floor(e[a] / *cell)) + 1;
        total *= static_cast<double>(dims[a]);
      }
      if (total <= max_cells) {
        g.nx = dims[0];
        g.ny = dims[1];
        g.nz = dims[2];
        break;
      }
      *cell *= 1.25;
    }
    g.inv_cell = 1.0 / *cell;
    return g;
  }

  std::size_t CellCount() const { return static_cast<std::size_t>(nx * ny * nz); }
  std::size_t Index(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
    return static_cast<std::size_t>((ix * ny + iy) * nz + iz);
  }
  // The cell of a position (clamped to the grid).
  [[gnu::always_inline]] void Coords(const Vec3& x, std::int64_t c[3]) const {
    c[0] = std::clamp(static_cast<std::int64_t>((x.x - lo.x) * inv_cell), std::int64_t{0}, nx - 1);
    c[1] = std::clamp(static_cast<std::int64_t>((x.y - lo.y) * inv_cell), std::int64_t{0}, ny - 1);
    c[2] = std::clamp(static_cast<std::int64_t>((x.z - lo.z) * inv_cell), std::int64_t{0}, nz - 1);
  }
  std::uint32_t CellOf(const Vec3& x) const {
    std::int64_t c[3];
    Coords(x, c);
    return static_cast<std::uint32_t>(Index(c[0], c[1], c[2]));
  }
};

// Stable counting sort of n items by their cells cell_of[i] < num_cells:
// afterwards the items of cell c are items[start[c] .. start[c + 1]), in
// increasing index. start holds num_cells + 1 entries, items n.
inline void SortIntoCells(const std::uint32_t* cell_of, std::size_t n, std::size_t num_cells,
                          std::uint32_t* start, std::uint32_t* items) {
  std::fill(start, start + num_cells + 1, 0u);
  for (std::size_t i = 0; i < n; ++i) ++start[cell_of[i] + 1];
  for (std::size_t c = 0; c < num_cells; ++c) start[c + 1] += start[c];
  for (std::size_t i = 0; i < n; ++i) items[start[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  for (std::size_t c = num_cells; c > 0; --c) start[c] = start[c - 1];
  start[0] = 0;
}

}  // namespace impactfit::dem
