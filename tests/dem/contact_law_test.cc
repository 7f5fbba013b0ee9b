// Kernel-level properties of the linear contact law (contact_law.h).
#include "impactfit/dem/contact_law.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace impactfit::dem {
namespace {

ContactCoefficients Coefficients(double mu) {
  ContactCoefficients c;
  c.kn_N_per_m = 3e7;
  c.kt_N_per_m = 7.5e6;
  c.friction = mu;
  return c;
}

TEST(ContactLawTest, SwappingBodiesFlipsTheForceExactly) {
  const Vec3 n = (1.0 / std::sqrt(1.0 + 4.0 + 0.25)) * Vec3{1.0, -2.0, 0.5};
  const Vec3 v_rel{0.3, 0.7, -1.1};
  ContactCoefficients c = Coefficients(0.3);
  c.cn_N_s_per_m = 1234.5;
  c.ct_N_s_per_m = 321.0;
  Vec3 spring_ab{1e-5, 2e-5, -3e-6};
  Vec3 spring_ba = -spring_ab;
  ContactEnergy e_ab, e_ba;
  const Vec3 f_ab = LinearContactForce(n, 1e-4, v_rel, c, 1e-5, spring_ab, e_ab);
  const Vec3 f_ba = LinearContactForce(-n, 1e-4, -v_rel, c, 1e-5, spring_ba, e_ba);
  EXPECT_EQ(f_ab.x, -f_ba.x);
  EXPECT_EQ(f_ab.y, -f_ba.y);
  EXPECT_EQ(f_ab.z, -f_ba.z);
  EXPECT_EQ(spring_ab.x, -spring_ba.x);
  EXPECT_EQ(e_ab.elastic_J, e_ba.elastic_J);
  // The normal part is kn*delta - cn*(v_rel.n) along n.
  const double fn = 3e7 * 1e-4 - 1234.5 * Dot(v_rel, n);
  EXPECT_NEAR(Dot(f_ab, n), fn, 1e-9 * fn);
}

TEST(ContactLawTest, StaticNormalSpringIsLinear) {
  const ContactCoefficients c = Coefficients(0.3);
  Vec3 spring;
  ContactEnergy e;
  const Vec3 f = LinearContactForce({0, 0, 1}, 2e-4, {0, 0, 0}, c, 1e-5, spring, e);
  EXPECT_DOUBLE_EQ(f.z, 3e7 * 2e-4);  // 6000 N
  EXPECT_DOUBLE_EQ(f.x, 0.0);
  EXPECT_DOUBLE_EQ(e.elastic_J, 0.5 * 3e7 * 2e-4 * 2e-4);
}

// A constant tangential sliding velocity on a constant overlap: the spring
// loads at kt*s until kt*s reaches mu*Fn, then the force stays on the Coulomb
// limit and the extra displacement is slip, dissipating mu*Fn per metre.
TEST(ContactLawTest, TangentialSpringSticksThenSlipsAtMuFn) {
  const double mu = 0.3, overlap = 1e-4, dt = 1e-5, v = 0.01;
  const ContactCoefficients c = Coefficients(mu);
  const double fn = c.kn_N_per_m * overlap;  // 3000 N
  const double limit = mu * fn;              // 900 N
  const double s_stick = limit / c.kt_N_per_m;  // 1.2e-4 m
  Vec3 spring;
  double friction_J = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    ContactEnergy e;
    // a moves in +x relative to b; the force on a opposes it.
    const Vec3 f = LinearContactForce({0, 0, 1}, overlap, {v, 0, 0}, c, dt, spring, e);
    friction_J += e.friction_J;
    const double s = v * dt * k;
    EXPECT_DOUBLE_EQ(f.z, fn);
    if (s < s_stick * (1.0 - 1e-9)) {
      ASSERT_NEAR(f.x, -c.kt_N_per_m * s, 1e-9 * limit) << "step " << k;
      ASSERT_EQ(e.friction_J, 0.0);
    } else {
      ASSERT_NEAR(f.x, -limit, 1e-9 * limit) << "step " << k;
    }
  }
  const double slip = v * dt * 3000 - s_stick;  // 3e-4 - 1.2e-4 m
  EXPECT_NEAR(friction_J, limit * slip, 1e-6 * limit * slip);
}

TEST(ContactLawTest, HistoryIsRotatedIntoTheTangentPlaneKeepingItsLength) {
  const ContactCoefficients c = Coefficients(10.0);  // never slips here
  Vec3 spring{1e-5, 0.0, 0.0};
  ContactEnergy e;
  // The normal has turned by 45 degrees in the x-z plane.
  const Vec3 n = (1.0 / std::sqrt(2.0)) * Vec3{1.0, 0.0, 1.0};
  const Vec3 f = LinearContactForce(n, 1e-4, {0, 0, 0}, c, 1e-5, spring, e);
  EXPECT_NEAR(Dot(spring, n), 0.0, 1e-20);
  EXPECT_NEAR(Norm(spring), 1e-5, 1e-18);
  EXPECT_NEAR(Norm(f - Dot(f, n) * n), c.kt_N_per_m * 1e-5, 1e-9);
}

TEST(ContactLawTest, StiffnessRulesGiveTheStatedContactStiffness) {
  const double kn_per_d = 300e6;  // docs/model.md §2.1, kn/D
  // series: (kn/D)*D1*D2/(D1+D2) = 300e6*0.1*0.3/0.4
  EXPECT_DOUBLE_EQ(GrainGrainStiffness(StiffnessRule::kSeries, kn_per_d, 0.1, 0.3, 0.2), 22.5e6);
  // mean: (kn/D)*(D1+D2)/2 = 300e6*0.2
  EXPECT_DOUBLE_EQ(GrainGrainStiffness(StiffnessRule::kMean, kn_per_d, 0.1, 0.3, 0.2), 60e6);
  // constant: (kn/D)*D_mean whatever the sizes
  EXPECT_DOUBLE_EQ(GrainGrainStiffness(StiffnessRule::kConstant, kn_per_d, 0.1, 0.3, 0.25), 75e6);
  // wall = a ball of the grain's size: series (kn/D)*D/2, mean (kn/D)*D
  EXPECT_DOUBLE_EQ(GrainWallStiffness(StiffnessRule::kSeries, kn_per_d, 0.2, 0.2), 30e6);
  EXPECT_DOUBLE_EQ(GrainWallStiffness(StiffnessRule::kMean, kn_per_d, 0.2, 0.2), 60e6);
  EXPECT_DOUBLE_EQ(GrainWallStiffness(StiffnessRule::kConstant, kn_per_d, 0.1, 0.2), 60e6);
}

TEST(ContactLawTest, DampingRatioFromRestitution) {
  EXPECT_EQ(DampingRatioFromRestitution(1.0), 0.0);
  // zeta = -ln e / sqrt(pi^2 + ln^2 e); invert: e = exp(-pi zeta/sqrt(1-zeta^2)).
  for (double e : {0.9, 0.5, 0.1}) {
    const double z = DampingRatioFromRestitution(e);
    EXPECT_NEAR(std::exp(-std::numbers::pi * z / std::sqrt(1.0 - z * z)), e, 1e-14);
  }
}

}  // namespace
}  // namespace impactfit::dem
