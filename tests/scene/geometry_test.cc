#include "impactfit/scene/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace impactfit::scene {
namespace {

PrismGeometry Prism(double alpha0) {
  PrismGeometry g;
  g.L_m = 3;
  g.h0_m = 1;
  g.alpha0_deg = alpha0;
  g.b_m = 0.8;
  g.H_m = 9;
  return g;
}

TEST(PrismGeometry, VolumeIsExact) {
  // b (L h0 - h0^2/(2 tan alpha0)), by hand.
  EXPECT_DOUBLE_EQ(Prism(90).Volume_m3(), 0.8 * 3.0);
  EXPECT_NEAR(Prism(45).Volume_m3(), 0.8 * 2.5, 1e-15);
  EXPECT_NEAR(Prism(60).Volume_m3(), 0.8 * (3.0 - 0.5 / std::sqrt(3.0)), 1e-15);
  EXPECT_NEAR(Prism(40).Volume_m3(), 0.8 * (3.0 - 0.5 / std::tan(40.0 * std::numbers::pi / 180.0)), 1e-15);
}

TEST(PrismGeometry, VerticalFrontHasExactlyZeroCosine) {
  const PrismGeometry g = Prism(90);
  EXPECT_EQ(g.CosAlpha(), 0.0);
  EXPECT_EQ(g.FrontX_m(1.0), 0.0);
  EXPECT_NEAR(Prism(60).FrontX_m(1.0), -1.0 / std::sqrt(3.0), 1e-15);
}

TEST(PrismGeometry, BoundaryPlanesEncloseThePrism) {
  const PrismGeometry g = Prism(60);
  const auto planes = g.BoundaryPlanes();
  ASSERT_EQ(planes.size(), 6u);
  for (const auto& p : planes) EXPECT_NEAR(Dot(p.normal, p.normal), 1.0, 1e-15);
  // A point well inside: positive distance from all six.
  const Vec3 inside{-1.5, 0.4, 0.5};
  for (const auto& p : planes) EXPECT_GT(p.SignedDistance_m(inside), 0.0);
  // Distances by hand: back 1.5, front (1.5 sin60 - 0.5 cos60), base 0.5,
  // top 0.5, sides 0.4 and 0.4.
  EXPECT_NEAR(planes[0].SignedDistance_m(inside), 1.5, 1e-15);
  EXPECT_NEAR(planes[1].SignedDistance_m(inside), 1.5 * std::sqrt(3.0) / 2 - 0.25, 1e-15);
  EXPECT_NEAR(planes[2].SignedDistance_m(inside), 0.5, 1e-15);
  EXPECT_NEAR(planes[3].SignedDistance_m(inside), 0.5, 1e-15);
  EXPECT_NEAR(planes[4].SignedDistance_m(inside), 0.4, 1e-15);
  EXPECT_NEAR(planes[5].SignedDistance_m(inside), 0.4, 1e-15);
  // The toe's upper neighbour just in front of the front plane is outside.
  EXPECT_LT(planes[1].SignedDistance_m({-0.5, 0.4, 1.0}), 0.0);
}

TEST(PrismGeometry, WallsOfTheImpactScene) {
  const auto walls = Prism(60).Walls(false);
  ASSERT_EQ(walls.size(), 4u);
  EXPECT_EQ(walls[0].name, "base");
  EXPECT_EQ(walls[0].friction, WallFriction::kBase);
  EXPECT_FALSE(walls[0].extent.has_value());
  EXPECT_EQ(walls[1].name, "obstacle");
  EXPECT_EQ(walls[1].friction, WallFriction::kObstacle);
  EXPECT_EQ(walls[1].plane.normal.x, -1.0);  // faces the oncoming mass
  ASSERT_TRUE(walls[1].extent.has_value());
  EXPECT_EQ(walls[1].extent->lo.z, 0.0);
  EXPECT_EQ(walls[1].extent->hi.z, 9.0);
  EXPECT_EQ(walls[1].extent->hi.y, 0.8);
  EXPECT_EQ(walls[2].friction, WallFriction::kSmooth);
  EXPECT_EQ(walls[3].friction, WallFriction::kSmooth);
  EXPECT_EQ(walls[3].plane.point.y, 0.8);
  EXPECT_STREQ(WallFrictionName(walls[1].friction), "obstacle");
}

TEST(PrismGeometry, ConfinedSceneAddsASmoothLidAtH0) {
  const auto walls = Prism(90).Walls(true);
  ASSERT_EQ(walls.size(), 5u);
  EXPECT_EQ(walls[4].name, "lid");
  EXPECT_EQ(walls[4].friction, WallFriction::kSmooth);
  EXPECT_EQ(walls[4].plane.point.z, 1.0);
  EXPECT_EQ(walls[4].plane.normal.z, -1.0);
  ASSERT_TRUE(walls[4].extent.has_value());
  EXPECT_EQ(walls[4].extent->lo.x, -3.0);
}

}  // namespace
}  // namespace impactfit::scene
