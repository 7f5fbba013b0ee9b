// From an impact scene (scene/, plain data: prism, walls, contact-free
// packing) to a ready-to-run DEM engine input (dem/): what happens at t = 0
// in the paper's procedure (§2): friction, gravity and the velocity u0
// towards the obstacle are assigned to every grain, and the probes of
// docs/model.md §2.6 are attached:
//   - "obstacle.force": force of the grains on the obstacle (N; f(t) is its
//     x component over the channel width b, in kN/m);
//   - "h": contact height on the obstacle (highest contact point of a grain
//     that also touches another grain, so airborne single grains are ignored);
//   - "Z": coordination number of the grains whose centres lie in a sphere of
//     radius 1.4 m centred 1.5 m upstream of the obstacle at mid-height h0/2
//     (paper §3.2.2), across the channel centre y = b/2.
// Knows nothing of files (data/ records the samples) or of fitting.
#pragma once

#include <string>
#include <vector>

#include "impactfit/dem/config.h"
#include "impactfit/dem/engine.h"
#include "impactfit/dem/wall.h"
#include "impactfit/scene/scene.h"
#include "impactfit/core/error.h"

namespace impactfit::impact {

// Friction coefficients of the walls and the grains (paper Table 1).
struct FrictionConfig {
  double grain = 0.3;     // mu_s
  double base = 0.3;      // mu_b
  double obstacle = 0.6;  // mu_w
};

struct ImpactSettings {
  double u0_m_per_s = 8.0;  // initial velocity of every grain, along +x
  FrictionConfig friction;
  dem::EngineConfig engine;  // material (stiffness rule, kn/D, ks/D), numerics, threads
  double coordination_radius_m = 1.4;
  double coordination_upstream_m = 1.5;

  // "field = value; must be ..." for each violated rule.
  Violations Validate() const;
};

inline constexpr const char* kObstacleWall = "obstacle";
inline constexpr const char* kContactHeightProbe = "h";
inline constexpr const char* kCoordinationProbe = "Z";

struct ImpactSetup {
  dem::EngineConfig config;                  // with probes and friction filled in
  std::vector<dem::ParticleInit> particles;  // packing order
  std::vector<dem::Wall> walls;
  double channel_width_m = 0;                // b: f(t) = F_x / b
};

// Throws InputError naming every violated setting.
ImpactSetup MakeImpactSetup(const scene::Scene& scene, const ImpactSettings& settings);

}  // namespace impactfit::impact
