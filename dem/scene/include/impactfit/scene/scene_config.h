// Inputs of an impact scene (DESIGN.md §1) and their feasibility rules.
//
// Grains: diameters uniform by number on [Dmin, Dmax] with
// Dmax/Dmin = diameter_ratio (2.4 in the paper), centred on the mean D:
// Dmin = 2 D/(1 + ratio), Dmax = 2 ratio D/(1 + ratio) (2D/3.4, 4.8D/3.4).
// Channel width b = width_factor * D (8 D in the paper); obstacle height H.
//
// Feasibility (Validate() reports every violated rule at once):
// - n0 >= kMinPorosity: the contact-free generator (packing.h) reliably
//   reaches solid fractions up to 1 - kMinPorosity in this walled channel; a
//   lower porosity is refused rather than attempted (see packing.h for the
//   measurement behind the bound).
// - at most kMaxParticles grains (memory: about 200 bytes per grain during
//   generation, so the cap is ~0.4 GB).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "impactfit/scene/geometry.h"

namespace impactfit::scene {

// Lowest porosity the generator is allowed to attempt (measured, packing.h).
inline constexpr double kMinPorosity = 0.37;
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
  double rho_s_kg_per_m3 = 2600;  // grain density (DESIGN.md §1)
  std::uint64_t seed = 1;         // packing seed
  double width_factor = 8.0;      // channel width b = width_factor * D
  double obstacle_height_m = 9.0; // H
  bool confined = false;          // confined test: vertical front + smooth lid at z = h0

  double MinDiameter_m() const { return 2.0 * D_m / (1.0 + diameter_ratio); }
  double MaxDiameter_m() const { return 2.0 * diameter_ratio * D_m / (1.0 + diameter_ratio); }
  double ChannelWidth_m() const { return width_factor * D_m; }
  PrismGeometry Geometry() const;
  // Number of grains the packing will hold: round((1 - n0) V / E[pi d^3/6]).
  // Meaningful only for a config whose geometry fields are valid.
  double ExpectedParticleCount() const;
  // "field = value; must be ..." for each violated rule (empty: feasible).
  std::vector<std::string> Validate() const;
};

// Formats a number for messages (shortest round-trip form).
std::string FormatNumber(double v);

}  // namespace impactfit::scene
