// A contact-free polydisperse packing of a box, for benchmarks and tests.
//
// Diameters are uniform by number in [min_diameter, max_diameter]; their
// count is chosen so that the solid fraction of the box is 1 - porosity.
// Centres start at random (seeded, reproducible on every platform: the
// generator is std::mt19937_64 and doubles are taken from its top 53 bits),
// then overlaps are removed by repeated sweeps that push every overlapping
// pair apart symmetrically along the line of centres (a collective
// rearrangement in the spirit of Jodrey & Tory), keeping each grain inside
// the box, until a sweep finds no overlap at all. Below random close packing
// (solid fraction ~0.64 for this polydispersity) this converges; the result
// is free of contact forces, as the paper's generation step requires.
#pragma once

#include <cstdint>
#include <vector>

#include "impactfit/core/error.h"
#include "impactfit/dem/vec3.h"

namespace impactfit::dem {

struct BoxPackingConfig {
  Vec3 min_corner_m{0.0, 0.0, 0.0};
  Vec3 max_corner_m{1.0, 1.0, 1.0};
  double min_diameter_m = 2.0 * 0.2 / 3.4;  // docs/model.md §2.1: Dmin = 2D/3.4 for D = 0.2 m
  double max_diameter_m = 4.8 * 0.2 / 3.4;  // Dmax = 4.8D/3.4
  double porosity = 0.45;
  std::uint64_t seed = 1;
  int max_sweeps = 5000;

  Violations Validate() const;
};

struct Packing {
  std::vector<Vec3> centres_m;
  std::vector<double> radii_m;
  double porosity = 0.0;    // achieved (from the drawn diameters)
  int sweeps = 0;           // overlap-removal sweeps used
  double min_gap_m = 0.0;   // smallest surface gap between two grains (>= 0)
};

// Throws InputError on an invalid config, and std::runtime_error if the
// overlaps cannot be removed within max_sweeps (porosity too low).
Packing PackBox(const BoxPackingConfig& config);

}  // namespace impactfit::dem
