// The confined test's option parsing shared by `wave-speed` and `campaign`
// (pipeline/confined_run.h): presets, and D shrunk at `quick` where the
// contact-free packing cannot reach n0 at D = 0.3 m.
#include "impactfit/pipeline/confined_run.h"

#include <gtest/gtest.h>

#include "impactfit/core/error.h"

namespace impactfit::pipeline {
namespace {

ConfinedTestOptions Options(const std::string& n0, const std::string& preset) {
  ConfinedTestOptions o;
  o.n0 = n0;
  o.preset = preset;
  return o;
}

TEST(ResolveConfinedTest, PresetsAndTheQuickShrink) {
  const auto q45 = ResolveConfinedTest(Options("0.45", "quick"));
  EXPECT_EQ(q45.scene.D_m, 0.3);
  EXPECT_EQ(q45.scene.L_m, 20.0);
  const auto p40 = ResolveConfinedTest(Options("0.40", "paper"));
  EXPECT_EQ(p40.scene.D_m, 0.2);
  // n0 = 0.40 is out of reach at D = 0.3 m: quick takes the largest D that
  // keeps the 0.002 margin of the impact presets.
  const auto q40 = ResolveConfinedTest(Options("0.40", "quick"));
  EXPECT_LT(q40.scene.D_m, 0.3);
  EXPECT_GT(q40.scene.D_m, 0.2);
  EXPECT_NEAR(q40.scene.MinReachablePorosity(), 0.40 - 0.002, 1e-6);
  // An explicit --D is kept, and refused when it cannot reach n0.
  ConfinedTestOptions fixed = Options("0.40", "quick");
  fixed.D = "0.3";
  try {
    ResolveConfinedTest(fixed);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("n0 = 0.4; must be >= 0.40"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(IsConfinedPreset("quick"));
  EXPECT_FALSE(IsConfinedPreset("fine"));
}

}  // namespace
}  // namespace impactfit::pipeline
