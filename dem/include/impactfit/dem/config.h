// Configuration of the DEM engine: material, numerics, probes, stop rules.
// Every struct has in-class defaults and a Validate() that collects every
// violation as "field = value; must be ..." (STYLE.md). Material defaults are
// the paper's Table 1 values as transcribed in docs/model.md §2.1; the scene code
// sets them explicitly.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "impactfit/core/error.h"
#include "impactfit/dem/contact_law.h"
#include "impactfit/dem/vec3.h"

namespace impactfit::dem {

std::string_view ToString(StiffnessRule rule);
// "series", "mean" or "constant".
std::optional<StiffnessRule> StiffnessRuleFromString(std::string_view name);

struct MaterialConfig {
  double density_kg_per_m3 = 2600.0;                 // rho_s
  double normal_stiffness_per_diameter_Pa = 300e6;   // kn/D
  double shear_stiffness_per_diameter_Pa = 75e6;     // ks/D
  double grain_friction = 0.3;                       // mu_s (grain-grain)
  StiffnessRule stiffness_rule = StiffnessRule::kSeries;
  // Restitution coefficients that set the optional viscous dashpots
  // (normal / tangential); 1 means no damping (the default, as in the paper).
  double normal_restitution = 1.0;
  double tangential_restitution = 1.0;

  Violations Validate() const;  // fields unprefixed ("density_kg_per_m3 = ...")
};

// Contact height on a wall: the highest (largest z) contact point between
// the wall and a grain that also touches at least one other grain, so that
// an airborne single grain bouncing on the wall does not count.
struct ContactHeightProbe {
  std::string name;
  std::string wall;  // a Wall::name
};

// Coordination number of the grains whose centres lie in a sphere: the mean
// number of contacts (grain-grain and grain-wall) per such grain.
struct CoordinationProbe {
  std::string name;
  Vec3 centre_m;
  double radius_m = 0.0;
};

struct ProbeConfig {
  std::vector<ContactHeightProbe> contact_heights;
  std::vector<CoordinationProbe> coordination;
};

struct EngineConfig {
  MaterialConfig material;
  Vec3 gravity_m_per_s2{0.0, 0.0, -9.81};
  // dt = time_step_safety·sqrt(m_min/k_max); a contact between two grains
  // then lasts at least pi/(sqrt(2)·safety) steps (exactly that for equal
  // grains under the mean or constant rule); Engine::steps_per_contact()
  // reports the value for the actual sizes and rule.
  double time_step_safety = 0.2;
  // Verlet skin: pairs closer than r_i + r_j + skin are listed; the list is
  // rebuilt when a grain has moved more than skin/2 since the last build.
  double skin_m = 0.02;
  // Particles are sorted along cells every this many rebuilds (0: never).
  int reorder_every_rebuilds = 4;
  // The pair pass pre-tests the listed pairs 16 at a time with AVX-512 in
  // single precision (a cut widened by a bound on the rounding, then the exact
  // double test on the few that pass), and the list build tests its
  // candidates 16 at a time, when the CPU has AVX-512 F/VL/BW (x86-64, GCC or
  // Clang builds); false forces the scalar loops. Both select the same pairs
  // in the same order: the results are the same bits
  // (SystemTest.VectorPairSelection..., SystemTest.PairPreTest...).
  bool vector_pair_selection = true;
  // The pair pass and the gather (reverse sums, walls, integration) run
  // block by block in one pass per thread, each block's gather as soon as
  // the pair blocks it depends on are done (its data still in the cache);
  // false runs them as two passes with a barrier between (separate phase
  // times). The same bits either way (SystemTest.FusedPasses...).
  bool fused_passes = true;
  // Guard rail: an overlap beyond this fraction of the smaller radius stops
  // the run (a sign that the time step is too large).
  double max_overlap_fraction = 0.25;
  double output_interval_s = 1e-3;
  int threads = 0;  // OpenMP threads; 0 = OpenMP's default
  ProbeConfig probes;

  Violations Validate() const;
};

struct StopRules {
  double end_time_s = 1.0;
  // At rest: kinetic energy below at_rest_fraction times its initial value
  // (or, when that is zero, its running maximum) for at_rest_duration_s.
  // at_rest_fraction = 0 disables the rule.
  double at_rest_fraction = 0.0;
  double at_rest_duration_s = 0.0;

  Violations Validate() const;
};

}  // namespace impactfit::dem
