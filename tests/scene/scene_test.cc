#include "impactfit/scene/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "impactfit/core/error.h"

namespace impactfit::scene {
namespace {

SceneConfig Small() {
  SceneConfig c;
  c.h0_m = 1;
  c.alpha0_deg = 60;
  c.L_m = 3;
  c.n0 = 0.45;
  c.D_m = 0.1;
  return c;
}

TEST(BuildScene, MassEqualsBulkDensityTimesPrismVolume) {
  const Scene s = BuildScene(Small());
  const auto m = s.Masses_kg();
  ASSERT_EQ(m.size(), s.packing.size());
  const double total = std::accumulate(m.begin(), m.end(), 0.0);
  // rho = rho_s (1 - n0) = 1430 kg/m^3 over V = 0.8 (3 - 0.5/sqrt 3) m^3.
  EXPECT_NEAR(total, 2600 * 0.55 * 0.8 * (3.0 - 0.5 / std::sqrt(3.0)), 1e-9);
  EXPECT_EQ(s.walls.size(), 4u);
  EXPECT_EQ(s.geometry.b_m, 0.8);
  EXPECT_EQ(s.geometry.H_m, 9.0);
}

TEST(BuildScene, ConfinedSceneHasTheLid) {
  SceneConfig c = Small();
  c.alpha0_deg = 90;
  c.confined = true;
  const Scene s = BuildScene(c);
  ASSERT_EQ(s.walls.size(), 5u);
  EXPECT_EQ(s.walls.back().name, "lid");
  EXPECT_EQ(s.walls.back().plane.point.z, 1.0);
}

TEST(BuildScene, InvalidConfigIsAnInputError) {
  SceneConfig c = Small();
  c.L_m = -3;
  EXPECT_THROW(BuildScene(c), InputError);
}

}  // namespace
}  // namespace impactfit::scene
