#include "impactfit/scene/scene.h"

#include <numbers>

namespace impactfit::scene {

std::vector<double> Scene::Masses_kg() const {
  std::vector<double> m;
  m.reserve(packing.size());
  for (const double r : packing.radius_m)
    m.push_back(config.rho_s_kg_per_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r);
  return m;
}

Scene BuildScene(const SceneConfig& config, const PackingOptions& options) {
  Scene s;
  s.packing = GeneratePacking(config, options);  // validates config and options
  s.config = config;
  s.geometry = config.Geometry();
  s.walls = s.geometry.Walls(config.confined);
  return s;
}

}  // namespace impactfit::scene
