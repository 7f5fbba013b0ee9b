// Binary collisions against closed forms: contact time pi*sqrt(m_eff/k),
// restitution 1 without damping (second-order convergence in dt), and the
// restitution set through the dashpot.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "impactfit/dem/engine.h"

namespace impactfit::dem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDensity = 2600.0;

double Mass(double r) { return kDensity * 4.0 / 3.0 * kPi * r * r * r; }

struct Collision {
  double contact_time_s = 0.0;
  double restitution = 0.0;
  double steps_per_contact = 0.0;
};

// Linear interpolation of the time at which the overlap crosses zero.
double Crossing(double t0, double d0, double t1, double d1) {
  return t0 + (t1 - t0) * (0.0 - d0) / (d1 - d0);
}

// Two grains approaching head-on along x at +-v (no gravity, no walls), or
// one grain falling on a wall when `wall` is set. Overlap is computed from
// positions after each step.
Collision Collide(double r1, double r2, double safety, StiffnessRule rule, double restitution,
                  bool wall, double phase = 0.0) {
  EngineConfig c;
  c.gravity_m_per_s2 = {0, 0, 0};
  c.time_step_safety = safety;
  c.material.stiffness_rule = rule;
  c.material.normal_restitution = restitution;
  const double v = 0.5;
  // The gap is a whole number of steps of approach plus `phase` of one step,
  // so that the first overlapping step falls at a chosen phase.
  double dt = 0.0;
  {
    Engine probe(c, {{{0, 0, 0}, {0, 0, 0}, r1}, {{1, 0, 0}, {0, 0, 0}, r2}}, {});
    dt = probe.time_step_s();
  }
  const double per_step = wall ? v * dt : 2.0 * v * dt;  // closing distance per step
  const double gap_total = (20.0 + phase) * per_step;
  const double gap = wall ? gap_total : 0.5 * gap_total;
  std::vector<ParticleInit> p;
  std::vector<Wall> walls;
  if (wall) {
    p.push_back({{0, 0, r1 + gap}, {0, 0, -v}, r1});
    walls.push_back(PlaneWall("base", {0, 0, 0}, {0, 0, 1}, 0.0));
  } else {
    p.push_back({{-r1 - gap, 0, 0}, {v, 0, 0}, r1});
    p.push_back({{r2 + gap, 0, 0}, {-v, 0, 0}, r2});
  }
  Engine e(c, p, walls);
  auto overlap = [&]() {
    return wall ? r1 - e.position(0).z : r1 + r2 - (e.position(1).x - e.position(0).x);
  };
  auto rel_velocity = [&]() {
    return wall ? e.velocity(0).z : e.velocity(1).x - e.velocity(0).x;
  };
  const double v_before = rel_velocity();
  double t_prev = e.time_s(), d_prev = overlap();
  double t_in = -1.0, t_out = -1.0;
  for (int k = 0; k < 100000 && t_out < 0.0; ++k) {
    EXPECT_TRUE(e.Advance(1).ok);
    const double t = e.time_s(), d = overlap();
    if (t_in < 0.0 && d > 0.0 && d_prev <= 0.0) t_in = Crossing(t_prev, d_prev, t, d);
    if (t_in >= 0.0 && d <= 0.0 && d_prev > 0.0) t_out = Crossing(t_prev, d_prev, t, d);
    t_prev = t;
    d_prev = d;
  }
  EXPECT_TRUE(e.Advance(3).ok);  // free flight: the half-step velocity is exact
  Collision out;
  out.contact_time_s = t_out - t_in;
  out.restitution = -rel_velocity() / v_before;
  out.steps_per_contact = e.steps_per_contact();
  return out;
}

// safety giving `steps` steps per contact for two equal grains:
// dt = s*sqrt(m/k), T = pi*sqrt(m/(2k))  =>  s = pi/(sqrt(2)*steps).
double SafetyFor(double steps) { return kPi / (std::sqrt(2.0) * steps); }

TEST(CollisionTest, HeadOnContactTimeAndRestitutionWithoutDamping) {
  const double r = 0.1;
  const Collision c = Collide(r, r, SafetyFor(50), StiffnessRule::kSeries, 1.0, false);
  EXPECT_NEAR(c.steps_per_contact, 50.0, 1e-9);
  // series: k = (kn/D)*D1*D2/(D1+D2) = 300e6*0.2*0.2/0.4 = 3e7 N/m
  const double k = 3e7, m_eff = Mass(r) / 2.0;
  const double expected = kPi * std::sqrt(m_eff / k);  // 1.338e-3 s
  EXPECT_NEAR(c.contact_time_s / expected, 1.0, 0.01);
  EXPECT_NEAR(c.restitution, 1.0, 1e-3);
}

TEST(CollisionTest, RestitutionErrorShrinksAboutFourfoldWhenTheStepHalves) {
  const double r = 0.1;
  // Average |e - 1| over entry phases spread over one step, to measure the
  // order of the error rather than the luck of one phase.
  auto mean_error = [&](double steps) {
    double sum = 0.0;
    const int phases = 16;
    for (int k = 0; k < phases; ++k) {
      sum += std::abs(Collide(r, r, SafetyFor(steps), StiffnessRule::kSeries, 1.0, false,
                              (k + 0.5) / phases)
                          .restitution -
                      1.0);
    }
    return sum / phases;
  };
  const double e50 = mean_error(50), e100 = mean_error(100);
  // Measured (this test, 16 phases): e50 = 8.1e-6, e100 = 1.0e-6, e200 = 1.3e-7,
  // i.e. 8x per halving. A second-order scheme gives "about 4x"; the
  // restitution error is in fact third order: leapfrog conserves a modified
  // energy H + O(dt^2) exactly for the linear spring, and the O(dt^2) term
  // is proportional to the overlap, which is itself O(dt) at the entry and
  // exit steps. We assert at least the second-order 4x and at most 10x.
  EXPECT_LT(e50, 1e-3);  // the 0.1 % tolerance
  EXPECT_GT(e50 / e100, 3.5);
  EXPECT_LT(e50 / e100, 10.0);
}

TEST(CollisionTest, DampingGivesTheRequestedRestitution) {
  const Collision c = Collide(0.1, 0.1, SafetyFor(100), StiffnessRule::kSeries, 0.7, false);
  EXPECT_NEAR(c.restitution, 0.7, 0.007);
}

TEST(CollisionTest, UnequalGrainsFollowTheSeriesRule) {
  const double r1 = 0.075, r2 = 0.125;
  const Collision c = Collide(r1, r2, 0.05, StiffnessRule::kSeries, 1.0, false);
  const double k = 300e6 * 0.15 * 0.25 / 0.4;  // 28.125e6 N/m
  const double m_eff = Mass(r1) * Mass(r2) / (Mass(r1) + Mass(r2));
  EXPECT_NEAR(c.contact_time_s / (kPi * std::sqrt(m_eff / k)), 1.0, 0.01);
}

TEST(CollisionTest, UnequalGrainsFollowTheMeanRule) {
  const double r1 = 0.075, r2 = 0.125;
  const Collision c = Collide(r1, r2, 0.05, StiffnessRule::kMean, 1.0, false);
  const double k = 300e6 * (0.15 + 0.25) / 2.0;  // 60e6 N/m
  const double m_eff = Mass(r1) * Mass(r2) / (Mass(r1) + Mass(r2));
  EXPECT_NEAR(c.contact_time_s / (kPi * std::sqrt(m_eff / k)), 1.0, 0.01);
}

TEST(CollisionTest, GrainOnWallFollowsTheRules) {
  const double r = 0.1, m = Mass(r);
  // series: a wall is a ball of the grain's size, k = (kn/D)*D/2 = 3e7 N/m
  const Collision s = Collide(r, r, 0.05, StiffnessRule::kSeries, 1.0, true);
  EXPECT_NEAR(s.contact_time_s / (kPi * std::sqrt(m / 3e7)), 1.0, 0.01);
  EXPECT_NEAR(s.restitution, 1.0, 1e-3);
  // mean: k = (kn/D)*D = 6e7 N/m
  const Collision mean = Collide(r, r, 0.05, StiffnessRule::kMean, 1.0, true);
  EXPECT_NEAR(mean.contact_time_s / (kPi * std::sqrt(m / 6e7)), 1.0, 0.01);
  // constant: (kn/D)*D_mean with D_mean = 0.2 m here, 6e7 N/m
  const Collision k = Collide(r, r, 0.05, StiffnessRule::kConstant, 1.0, true);
  EXPECT_NEAR(k.contact_time_s / (kPi * std::sqrt(m / 6e7)), 1.0, 0.01);
}

}  // namespace
}  // namespace impactfit::dem
