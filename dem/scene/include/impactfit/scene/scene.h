// An impact scene as plain data for the DEM engine: the resolved inputs, the
// prism, the walls (geometry.h) and the contact-free packing (packing.h).
// What happens at t = 0 (gravity, friction, the velocity u0 towards the
// obstacle) is the engine's business; this module stops at the packing.
#pragma once

#include <vector>

#include "impactfit/scene/geometry.h"
#include "impactfit/scene/packing.h"
#include "impactfit/scene/scene_config.h"

namespace impactfit::scene {

struct Scene {
  SceneConfig config;
  PrismGeometry geometry;
  std::vector<WallPlane> walls;  // base, obstacle, two sides (+ lid if confined)
  Packing packing;

  // Grain masses rho_s (4/3) pi r^3 [kg], in packing order.
  std::vector<double> Masses_kg() const;
};

// Validates config (InputError naming every violated rule) and builds it.
Scene BuildScene(const SceneConfig& config, const PackingOptions& options = {});

}  // namespace impactfit::scene
