// Inputs of an impact scene (docs/model.md §2) and their feasibility rules.
//
// Grains: diameters uniform by number on [Dmin, Dmax] with
// Dmax/Dmin = diameter_ratio (2.4 in the paper), centred on the mean D:
// Dmin = 2 D/(1 + ratio), Dmax = 2 ratio D/(1 + ratio) (2D/3.4, 4.8D/3.4).
// Channel width b = width_factor * D (8 D in the paper); obstacle height H.
//
// Feasibility (Validate() reports every violated rule at once):
// - n0 >= MinReachablePorosity(): the lowest porosity the contact-free
//   generator (packing.h) reliably reaches in this prism. Each pair of
//   parallel planes a distance S apart adds a loose boundary layer, which
//   raises the jamming porosity by about c D/S:
//       n_min = kBulkMinPorosity + c (D/h0 + D/L + D/min(b, 8 D)),
//   c = kWallLayerCoeff, i.e. 0.37 + 0.3 (D/h0 + D/L) at b = 8 D.
//   Measured jamming points (seed 1, alpha0 60, insertion margin 1,
//   packing_bench h0 alpha0 L n0 D seed): h0/D = 5, L/D = 15: jams at 0.42,
//   converges at 0.44 (bound 0.45); h0/D = 10, L/D = 30: jams at 0.39 (bound
//   0.41); h0/D = 15, L/D = 45: 0.39 converges, 0.38 jams (bound 0.397).
//   At the bound itself, with the default options, all 30 runs of h0/D 5-30,
//   L/D 15-60, alpha0 40/60/90 and seeds 1-3 converged, in 811-19,450 FIRE
//   iterations (the most at h0/D = 30); b = 4 D and 5 D at their bounds took
//   < 1,500; b = 16 D with its own 1/b term (before the min(b, 8 D) rule)
//   took 49,104. T01 (h0 3, L 60, D 0.2): bound 0.391.
//   Diameter ratios below 2 jam much earlier (1.5: 120k-360k iterations at
//   h0/D = 15, n0 = 0.397; 1.0 did not converge), so diameter_ratio must be
//   in [2, 3]. A porosity below the bound is refused rather than attempted.
// - at most kMaxParticles grains (memory: about 300 bytes per grain during
//   generation, measured as 15 MB peak for 50,000 grains, so ~0.6 GB at the
//   cap; 50,000 grains at n0 = 0.40 take ~11 s of CPU, ~0.2 ms per grain).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "impactfit/scene/geometry.h"
#include "impactfit/core/error.h"

namespace impactfit::scene {

// Lowest porosity attempted in an unbounded mixture, and the boundary-layer
// coefficient (see the essay above; both fitted to the measured jamming points
// with a margin of >= 0.01 in porosity).
inline constexpr double kBulkMinPorosity = 0.3325;
inline constexpr double kWallLayerCoeff = 0.3;
// Largest porosity accepted: above it the "mass" is a loose cloud of grains.
inline constexpr double kMaxPorosity = 0.90;
// Most grains a scene may hold.
inline constexpr std::int64_t kMaxParticles = 2'000'000;

struct SceneConfig {
  double h0_m = 3.0;              // mass height
  double alpha0_deg = 60.0;       // front inclination from the horizontal, (0, 90]
  double L_m = 60.0;              // mass base length
  double n0 = 0.45;               // target porosity of the initial packing
  double D_m = 0.2;               // mean grain diameter
  double diameter_ratio = 2.4;    // Dmax/Dmin, uniform by number
  double rho_s_kg_per_m3 = 2600;  // grain density (docs/model.md §7.3)
  std::uint64_t seed = 1;         // packing seed
  double width_factor = 8.0;      // channel width b = width_factor * D
  double obstacle_height_m = 9.0; // H
  bool confined = false;          // confined test: vertical front + smooth lid at z = h0

  double MinDiameter_m() const { return 2.0 * D_m / (1.0 + diameter_ratio); }
  double MaxDiameter_m() const { return 2.0 * diameter_ratio * D_m / (1.0 + diameter_ratio); }
  double ChannelWidth_m() const { return width_factor * D_m; }
  PrismGeometry Geometry() const;
  // n_min = kBulkMinPorosity + kWallLayerCoeff D (1/h0 + 1/L + 1/min(b, 8 D)).
  double MinReachablePorosity() const;
  // Number of grains the packing will hold: round((1 - n0) V / E[pi d^3/6]).
  // Meaningful only for a config whose geometry fields are valid.
  double ExpectedParticleCount() const;
  // "field = value; must be ..." for each violated rule (empty: feasible).
  Violations Validate() const;
};

}  // namespace impactfit::scene
