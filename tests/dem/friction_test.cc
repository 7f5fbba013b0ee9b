// A grain sliding on a rough base: deceleration mu*g, stopping distance
// v0^2/(2*mu*g); and the at-rest stop rule that ends such a run.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "impactfit/dem/engine.h"

namespace impactfit::dem {
namespace {

constexpr double kG = 9.81;

struct Slider {
  EngineConfig config;
  std::vector<ParticleInit> grains;
  std::vector<Wall> walls;
};

Slider MakeSlider(double mu, double v0) {
  Slider s;
  s.config.time_step_safety = 0.1;
  const double r = 0.1;
  const double m = 2600.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double k = 300e6 * r;  // series rule on a wall: (kn/D)*D/2
  // Start at the static overlap m*g/k so that the normal force is m*g.
  s.grains.push_back({{0.0, 0.0, r - m * kG / k}, {v0, 0.0, 0.0}, r});
  s.walls.push_back(PlaneWall("base", {0, 0, 0}, {0, 0, 1}, mu));
  return s;
}

TEST(FrictionTest, SlidingGrainDeceleratesAtMuGAndStopsAfterTheClosedFormDistance) {
  const double mu = 0.3, v0 = 2.0;
  Slider s = MakeSlider(mu, v0);
  Engine e(s.config, s.grains, s.walls);
  // Deceleration from two velocity readings during the slide.
  ASSERT_TRUE(e.Advance(1000).ok);
  const double t1 = e.time_s(), v1 = e.velocity(0).x;
  ASSERT_TRUE(e.Advance(5000).ok);
  const double t2 = e.time_s(), v2 = e.velocity(0).x;
  const double decel = -(v2 - v1) / (t2 - t1);
  EXPECT_NEAR(decel / (mu * kG), 1.0, 0.01);
  // Stop: the first step at which the velocity changes sign.
  double x_stop = -1.0;
  for (int k = 0; k < 200000; ++k) {
    ASSERT_TRUE(e.Advance(1).ok);
    if (e.velocity(0).x <= 0.0) {
      x_stop = e.position(0).x;
      break;
    }
  }
  const double expected = v0 * v0 / (2.0 * mu * kG);  // 0.6797 m
  EXPECT_NEAR(x_stop / expected, 1.0, 0.01);
  // Energy: the kinetic energy went into friction.
  const double m = 2600.0 * 4.0 / 3.0 * std::numbers::pi * 1e-3;
  EXPECT_NEAR(e.energy().friction_dissipated_J / (0.5 * m * v0 * v0), 1.0, 0.01);
}

TEST(FrictionTest, RunStopsAtRestAndSaysSo) {
  Slider s = MakeSlider(0.3, 2.0);
  Engine e(s.config, s.grains, s.walls);
  StopRules rules;
  rules.end_time_s = 5.0;
  rules.at_rest_fraction = 1e-3;
  rules.at_rest_duration_s = 0.05;
  const RunSummary summary = e.Run(rules, nullptr);
  EXPECT_EQ(summary.reason, StopReason::kAtRest);
  EXPECT_TRUE(summary.at_rest);
  // KE < 1e-3*KE0 once v < sqrt(1e-3)*v0, i.e. at (1 - sqrt(1e-3))*v0/(mu*g)
  // = 0.658 s into the slide; the rule then waits 0.05 s.
  const double t_below = (1.0 - std::sqrt(1e-3)) * 2.0 / (0.3 * kG);
  EXPECT_NEAR(summary.time_s, t_below + 0.05, 0.005);
  EXPECT_NE(summary.message.find("at rest"), std::string::npos);
}

TEST(FrictionTest, RunStopsAtTheTimeLimit) {
  Slider s = MakeSlider(0.3, 2.0);
  Engine e(s.config, s.grains, s.walls);
  StopRules rules;
  rules.end_time_s = 0.1;
  const RunSummary summary = e.Run(rules, nullptr);
  EXPECT_EQ(summary.reason, StopReason::kTimeLimit);
  EXPECT_FALSE(summary.at_rest);
  EXPECT_NEAR(summary.time_s, 0.1, e.time_step_s());
}

}  // namespace
}  // namespace impactfit::dem
