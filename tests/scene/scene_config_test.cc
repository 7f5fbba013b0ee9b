#include "impactfit/scene/scene_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "impactfit/core/error.h"
#include "impactfit/scene/packing.h"

namespace impactfit::scene {
namespace {

using ::testing::HasSubstr;

SceneConfig Small() {
  SceneConfig c;
  c.h0_m = 1;
  c.alpha0_deg = 60;
  c.L_m = 3;
  c.n0 = 0.45;
  c.D_m = 0.1;
  return c;
}

// The InputError message of GeneratePacking for c.
std::string ErrorOf(const SceneConfig& c) {
  try {
    GeneratePacking(c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SceneConfig, DiameterRangeFromTheMean) {
  const SceneConfig c = Small();
  EXPECT_DOUBLE_EQ(c.MinDiameter_m(), 2 * 0.1 / 3.4);
  EXPECT_DOUBLE_EQ(c.MaxDiameter_m(), 4.8 * 0.1 / 3.4);
  EXPECT_NEAR(c.MaxDiameter_m() / c.MinDiameter_m(), 2.4, 1e-14);
  EXPECT_DOUBLE_EQ(c.ChannelWidth_m(), 0.8);
  EXPECT_TRUE(c.Validate().empty());
}

TEST(SceneConfig, ExpectedParticleCount) {
  // E[d^3] = (Dmax^4 - Dmin^4)/(4 (Dmax - Dmin)) for d uniform; V = 0.8 (3 - 0.5/sqrt 3).
  const SceneConfig c = Small();
  const double dmin = 2 * 0.1 / 3.4, dmax = 4.8 * 0.1 / 3.4;
  const double mean_v = std::numbers::pi / 6 * (std::pow(dmax, 4) - std::pow(dmin, 4)) / (4 * (dmax - dmin));
  const double v = 0.8 * (3.0 - 0.5 / std::sqrt(3.0));
  EXPECT_EQ(c.ExpectedParticleCount(), std::round(0.55 * v / mean_v));
  EXPECT_EQ(c.ExpectedParticleCount(), 1948.0);
}

TEST(SceneConfig, NonPositiveLength) {
  SceneConfig c = Small();
  c.L_m = 0;
  EXPECT_THAT(ErrorOf(c), HasSubstr("L = 0; must be > 0 (mass base length, m)"));
  c.L_m = -2;
  EXPECT_THAT(ErrorOf(c), HasSubstr("L = -2; must be > 0"));
}

TEST(SceneConfig, HeightAtOrAboveTheObstacle) {
  SceneConfig c = Small();
  c.h0_m = 9;
  c.L_m = 60;
  c.D_m = 0.5;
  EXPECT_THAT(ErrorOf(c), HasSubstr("h0 = 9; must be in (0, H) with H = 9 m"));
  c.h0_m = 12;
  EXPECT_THAT(ErrorOf(c), HasSubstr("h0 = 12; must be in (0, H)"));
  c.h0_m = 0;
  EXPECT_THAT(ErrorOf(c), HasSubstr("h0 = 0; must be in (0, H)"));
}

TEST(SceneConfig, FrontInclinationOutsideRange) {
  SceneConfig c = Small();
  c.alpha0_deg = 0;
  EXPECT_THAT(ErrorOf(c), HasSubstr("alpha0 = 0; must be in (0, 90]"));
  c.alpha0_deg = 90.5;
  EXPECT_THAT(ErrorOf(c), HasSubstr("alpha0 = 90.5; must be in (0, 90]"));
  c.alpha0_deg = -10;
  EXPECT_THAT(ErrorOf(c), HasSubstr("alpha0 = -10; must be in (0, 90]"));
  c.alpha0_deg = 90;
  EXPECT_EQ(ErrorOf(c), "no error");
}

TEST(SceneConfig, PorosityBelowWhatAContactFreePackingReaches) {
  SceneConfig c = Small();
  // h0/D = 10, L/D = 30, b = 8 D: 0.3325 + 0.3 (0.1 + 1/30 + 0.125) = 0.41.
  EXPECT_NEAR(c.MinReachablePorosity(), 0.41, 1e-12);
  c.n0 = 0.40;
  EXPECT_THAT(ErrorOf(c), HasSubstr("n0 = 0.4; must be >= 0.410 here: the lowest porosity a "
                                    "contact-free packing reliably reaches, 0.3325 + 0.3 D (1/h0 + "
                                    "1/L + 1/min(b, 8 D))"));
  c.n0 = 0.30;
  EXPECT_THAT(ErrorOf(c), HasSubstr("n0 = 0.3; must be >= 0.410"));
  c.n0 = 0.411;
  EXPECT_EQ(c.Validate().size(), 0u);
  // The paper's resolution D/h0 = 1/15 at T01 allows n0 = 0.40.
  c.h0_m = 3;
  c.L_m = 60;
  c.D_m = 0.2;
  EXPECT_NEAR(c.MinReachablePorosity(), 0.3325 + 0.3 * (0.2 / 3 + 0.2 / 60 + 0.125), 1e-12);
  c.n0 = 0.40;
  EXPECT_TRUE(c.Validate().empty());
  c.n0 = 0.95;
  EXPECT_THAT(ErrorOf(c), HasSubstr("n0 = 0.95; must be in (0, 0.9]"));
  // The printed bound is rounded up, so that it is itself accepted.
  c = Small();
  c.D_m = 0.0667;
  c.width_factor = 4;  // 0.3325 + 0.3 (0.0667 + 0.0667/3) + 0.3/4 = 0.43417
  c.n0 = 0.434;
  EXPECT_THAT(ErrorOf(c), HasSubstr("n0 = 0.434; must be >= 0.435 here"));
  c.n0 = 0.435;
  EXPECT_TRUE(c.Validate().empty());
  // A channel wider than 8 D counts as 8 D.
  c.width_factor = 16;
  EXPECT_NEAR(c.MinReachablePorosity(), 0.3325 + 0.3 * (0.0667 + 0.0667 / 3) + 0.3 / 8, 1e-12);
}

TEST(SceneConfig, TooManyParticles) {
  SceneConfig c = Small();
  c.h0_m = 8;
  c.L_m = 500;
  c.D_m = 0.05;
  const std::string e = ErrorOf(c);
  EXPECT_THAT(e, HasSubstr("D = 0.05; must be >= "));
  EXPECT_THAT(e, HasSubstr("the cap is 2000000"));
}

TEST(SceneConfig, PrismTopTooShortAndGrainsTooLarge) {
  SceneConfig c = Small();
  c.alpha0_deg = 10;  // h0/tan(10 deg) = 5.67 m > L
  EXPECT_THAT(ErrorOf(c), HasSubstr("L = 3; must be >= h0/tan(alpha0) + Dmax = 5.8"));
  c = Small();
  c.D_m = 0.5;
  EXPECT_THAT(ErrorOf(c), HasSubstr("D = 0.5; must be <= h0/3 = 0.33"));
}

TEST(SceneConfig, DiameterRatioOutsideTheMeasuredRange) {
  SceneConfig c = Small();
  c.diameter_ratio = 1.0;
  EXPECT_THAT(ErrorOf(c), HasSubstr("diameter_ratio = 1; must be in [2, 3] (Dmax/Dmin"));
  c.diameter_ratio = 3.5;
  EXPECT_THAT(ErrorOf(c), HasSubstr("diameter_ratio = 3.5; must be in [2, 3]"));
}

TEST(SceneConfig, ConfinedNeedsAVerticalFront) {
  SceneConfig c = Small();
  c.confined = true;
  EXPECT_THAT(ErrorOf(c), HasSubstr("alpha0 = 60; must be 90 when confined = true"));
}

TEST(SceneConfig, EveryViolationIsReportedAtOnce) {
  SceneConfig c = Small();
  c.L_m = -1;
  c.alpha0_deg = 100;
  c.n0 = 1.2;
  c.rho_s_kg_per_m3 = 0;
  const auto v = c.Validate();
  ASSERT_EQ(v.size(), 4u);
  EXPECT_THAT(v[0], HasSubstr("alpha0 = 100"));
  EXPECT_THAT(v[1], HasSubstr("L = -1"));
  EXPECT_THAT(v[2], HasSubstr("n0 = 1.2"));
  EXPECT_THAT(v[3], HasSubstr("rho_s = 0"));
  const std::string e = ErrorOf(c);
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 3);
}

TEST(PackingOptions, BadOptionsAreInputErrors) {
  PackingOptions o;
  o.inflation = 0;
  o.max_iterations = 0;
  o.insertion_margin = 1.5;
  try {
    GeneratePacking(Small(), o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("inflation = 0; must be in [1e-8, 0.01]"));
    EXPECT_THAT(e.what(), HasSubstr("max_iterations = 0; must be >= 1"));
    EXPECT_THAT(e.what(), HasSubstr("insertion_margin = 1.5; must be in [0, 1]"));
  }
}

}  // namespace
}  // namespace impactfit::scene
