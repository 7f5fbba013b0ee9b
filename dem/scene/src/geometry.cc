#include "impactfit/scene/geometry.h"

#include <cmath>
#include <numbers>

namespace impactfit::scene {

const char* WallFrictionName(WallFriction f) {
  switch (f) {
    case WallFriction::kBase:
      return "base";
    case WallFriction::kObstacle:
      return "obstacle";
    case WallFriction::kSmooth:
      return "smooth";
  }
  return "unknown";
}

double PrismGeometry::SinAlpha() const {
  if (alpha0_deg >= 90.0) return 1.0;
  return std::sin(alpha0_deg * std::numbers::pi / 180.0);
}

double PrismGeometry::CosAlpha() const {
  if (alpha0_deg >= 90.0) return 0.0;
  return std::cos(alpha0_deg * std::numbers::pi / 180.0);
}

double PrismGeometry::FrontX_m(double z_m) const { return -z_m * CosAlpha() / SinAlpha(); }

double PrismGeometry::Volume_m3() const {
  // The triangle cut by the front: h0 * (h0/tan alpha0) / 2, zero at 90 deg.
  const double triangle_m2 = 0.5 * h0_m * h0_m * CosAlpha() / SinAlpha();
  return b_m * (L_m * h0_m - triangle_m2);
}

std::vector<Plane> PrismGeometry::BoundaryPlanes() const {
  return {
      Plane{{-L_m, 0, 0}, {1, 0, 0}},                      // back x = -L
      Plane{{0, 0, 0}, {-SinAlpha(), 0, -CosAlpha()}},     // front, through the toe
      Plane{{0, 0, 0}, {0, 0, 1}},                         // base z = 0
      Plane{{0, 0, h0_m}, {0, 0, -1}},                     // top z = h0
      Plane{{0, 0, 0}, {0, 1, 0}},                         // side y = 0
      Plane{{0, b_m, 0}, {0, -1, 0}},                      // side y = b
  };
}

std::vector<WallPlane> PrismGeometry::Walls(bool confined) const {
  std::vector<WallPlane> walls;
  walls.push_back({"base", Plane{{0, 0, 0}, {0, 0, 1}}, std::nullopt, WallFriction::kBase});
  walls.push_back({"obstacle", Plane{{0, 0, 0}, {-1, 0, 0}},
                   Extent{{0, 0, 0}, {0, b_m, H_m}}, WallFriction::kObstacle});
  walls.push_back({"side_y0", Plane{{0, 0, 0}, {0, 1, 0}}, std::nullopt, WallFriction::kSmooth});
  walls.push_back(
      {"side_yb", Plane{{0, b_m, 0}, {0, -1, 0}}, std::nullopt, WallFriction::kSmooth});
  if (confined) {
    // Over the whole mass (and beyond its back, which only moves towards x = 0).
    walls.push_back({"lid", Plane{{0, 0, h0_m}, {0, 0, -1}},
                     Extent{{-L_m, 0, h0_m}, {0, b_m, h0_m}}, WallFriction::kSmooth});
  }
  return walls;
}

}  // namespace impactfit::scene
