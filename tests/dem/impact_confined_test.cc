// The confined test (impact/confined_test.h): the front-arrival fit, the
// plateau statistics, the chain estimate, and one tiny confined DEM scene.
#include "impactfit/impact/confined_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "impactfit/core/error.h"

namespace impactfit::impact {
namespace {

TEST(FrontFit, RecoversAKnownSpeedFromExactTimes) {
  // t = t0 + d/u_m with u_m = 150 m/s, t0 = 3 ms, 6 stations 2..14 m.
  std::vector<double> d, t;
  for (int i = 0; i < 6; ++i) {
    d.push_back(2.0 + 2.4 * i);
    t.push_back(0.003 + d.back() / 150.0);
  }
  const FrontFit f = FitFrontSpeed(d, t);
  EXPECT_NEAR(f.um_m_per_s, 150.0, 1e-9);
  EXPECT_NEAR(f.t0_s, 0.003, 1e-12);
  EXPECT_LT(f.um_std_error_m_per_s, 1e-6);
  EXPECT_EQ(f.stations, 6u);
}

TEST(FrontFit, NoisyTimesGiveAnHonestStandardError) {
  // 200 synthetic experiments, 8 stations, arrival-time noise sigma = 0.5 ms:
  // the true speed lies within 2 standard errors in about 95 % of them
  // (t distribution with 6 dof: P(|t| < 2) = 0.908; we ask for >= 85 %).
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, 5e-4);
  int covered = 0;
  double sum_um = 0;
  for (int k = 0; k < 200; ++k) {
    std::vector<double> d, t;
    for (int i = 0; i < 8; ++i) {
      d.push_back(2.0 + 2.0 * i);
      t.push_back(0.002 + d.back() / 160.0 + noise(rng));
    }
    const FrontFit f = FitFrontSpeed(d, t);
    sum_um += f.um_m_per_s;
    if (std::abs(f.um_m_per_s - 160.0) < 2.0 * f.um_std_error_m_per_s) ++covered;
    EXPECT_GT(f.um_std_error_m_per_s, 0.0);
  }
  EXPECT_GE(covered, 170);
  EXPECT_LE(covered, 200);
  EXPECT_NEAR(sum_um / 200.0, 160.0, 1.0);
}

TEST(FrontFit, RejectsDegenerateInput) {
  EXPECT_THROW(FitFrontSpeed({1.0}, {0.1}), std::invalid_argument);
  EXPECT_THROW(FitFrontSpeed({1.0, 2.0}, {0.1}), std::invalid_argument);
  EXPECT_THROW(FitFrontSpeed({2.0, 2.0, 2.0}, {0.1, 0.2, 0.3}), std::invalid_argument);
  EXPECT_THROW(FitFrontSpeed({1.0, 2.0, 3.0}, {0.3, 0.2, 0.1}), std::invalid_argument);
}

TEST(Plateau, MeanScatterTrendAndBlockError) {
  // y = 100 + 10 t/s on t = 0.001..1 s; window [0.2, 0.6] holds 401 samples.
  std::vector<double> t, y;
  for (int i = 1; i <= 1000; ++i) {
    t.push_back(0.001 * i);
    y.push_back(100.0 + 10.0 * t.back());
  }
  const PlateauStats p = Plateau(t, y, 0.2, 0.6);
  EXPECT_EQ(p.samples, 401u);
  EXPECT_NEAR(p.mean, 104.0, 1e-9);
  EXPECT_NEAR(p.line_begin, 102.0, 1e-9);
  EXPECT_NEAR(p.line_end, 106.0, 1e-9);
  // n = 401 equally spaced values, spacing h = 0.01: the sample standard
  // deviation (n - 1 denominator) is h sqrt(n (n + 1)/12).
  EXPECT_NEAR(p.std_dev, 0.01 * std::sqrt(401.0 * 402.0 / 12.0), 1e-9);
  EXPECT_GT(p.std_error, 0.0);
  EXPECT_THROW(Plateau(t, y, 0.2, 0.2101), std::invalid_argument);  // 11 samples < 16
}

TEST(ChainWaveSpeed, MatchesTheClosedForm) {
  // Series: k = (kn/D) D/2, m = rho_s pi D^3/6 => c = sqrt(3 (kn/D)/(pi rho_s)),
  // = 331.94 m/s for kn/D = 300 MPa, rho_s = 2600 kg/m^3 (docs/model.md §2.1), any D.
  dem::MaterialConfig m;
  m.stiffness_rule = dem::StiffnessRule::kSeries;
  const double series = std::sqrt(3.0 * 300e6 / (std::numbers::pi * 2600.0));
  EXPECT_NEAR(ChainWaveSpeed_m_per_s(m, 0.2), series, 1e-9 * series);
  EXPECT_NEAR(ChainWaveSpeed_m_per_s(m, 0.05), series, 1e-9 * series);
  EXPECT_NEAR(series, 331.94, 0.01);
  m.stiffness_rule = dem::StiffnessRule::kMean;
  EXPECT_NEAR(ChainWaveSpeed_m_per_s(m, 0.2), std::sqrt(2.0) * series, 1e-9 * series);
}

TEST(ConfinedTestConfig, ValidateNamesEveryBadField) {
  ConfinedTestConfig c;
  c.scene.h0_m = 1.0;
  c.scene.L_m = 5.0;
  c.scene.D_m = 0.1;
  c.station_count = 1;
  c.last_station_fraction = 1.5;
  c.u0_m_per_s = -1.0;
  c.arrival_fraction = 0.0;
  const auto v = c.Validate();
  std::string all;
  for (const auto& m : v) all += m + "\n";
  EXPECT_NE(all.find("station_count = 1; must be in [2, 100]"), std::string::npos) << all;
  EXPECT_NE(all.find("last_station_fraction = 1.5; must be in (0, 1)"), std::string::npos) << all;
  EXPECT_NE(all.find("u0 = "), std::string::npos) << all;
  EXPECT_NE(all.find("arrival_fraction = 0; must be in (0, 1)"), std::string::npos) << all;
  ConfinedTestConfig ok;
  ok.scene.h0_m = 1.0;
  ok.scene.L_m = 5.0;
  ok.scene.D_m = 0.1;
  ok.first_station_distance_m = 0.8;
  EXPECT_TRUE(ok.Validate().empty());
  ok.first_station_distance_m = 3.4;  // beyond 0.7 L - 2 * 0.2 = 3.1 m
  ASSERT_EQ(ok.Validate().size(), 1u);
  EXPECT_NE(ok.Validate()[0].find("first_station_distance = 3.4"), std::string::npos);
  EXPECT_THROW(RunConfinedTest(c), InputError);
}

// A tiny confined scene: h0 = 1 m, L = 5 m, D = 0.1 m (b = 0.8 m), n0 = 0.45,
// u0 = 4 m/s, series rule, seed 1: ~3,600 grains, ~850 steps.
TEST(ConfinedTest, TinySceneMeasuresAgreeAndArePlausible) {
  ConfinedTestConfig c;
  c.scene.h0_m = 1.0;
  c.scene.L_m = 5.0;
  c.scene.D_m = 0.1;
  c.scene.n0 = 0.45;
  c.scene.seed = 1;
  c.u0_m_per_s = 4.0;
  c.first_station_distance_m = 0.8;
  c.slab_half_width_m = 0.1;
  c.engine.material.stiffness_rule = dem::StiffnessRule::kSeries;
  c.engine.threads = 1;
  const ConfinedTestResult r = RunConfinedTest(c);
  EXPECT_GT(r.particles, 3000u);
  EXPECT_NEAR(r.porosity, 0.45, 0.003);
  EXPECT_EQ(r.front.stations, 6u);
  // Arrival times grow with distance from the obstacle.
  for (std::size_t s = 1; s < r.arrival_s.size(); ++s) EXPECT_GT(r.arrival_s[s], r.arrival_s[s - 1]);
  // The plateau window lies between the first and last arrivals.
  EXPECT_DOUBLE_EQ(r.window_begin_s, r.arrival_s.front());
  EXPECT_DOUBLE_EQ(r.window_end_s, r.arrival_s.back());
  // Plausible range: below the straight-chain speed D sqrt(k/m) = 332 m/s and
  // above a fifth of it (a loose packing is softer than a chain, but the front
  // must outrun the grains by far: u_m >> u0).
  const double c_chain = r.chain_speed_m_per_s;
  EXPECT_NEAR(c_chain, 331.94, 0.01);
  for (double um : {r.um_impulse_m_per_s, r.front.um_m_per_s}) {
    EXPECT_GT(um, 0.2 * c_chain);
    EXPECT_LT(um, c_chain);
  }
  // Agreement. Measured with this set-up: seed 1 impulse 178.9 +- 3.0, front
  // 182.6 +- 3.5 m/s (-2 %); seeds 2, 3, 4 give 138/146, 114/143, 133/141
  // (-6 %, -20 %, -6 %: the impulse reads low when the grains behind the
  // front keep creeping, see docs/wave-speed.md). The tolerance, 25 %, covers
  // every seed measured at this size; seed 1 itself must stay within 10 %.
  EXPECT_LT(std::abs(r.relative_difference), 0.10)
      << r.um_impulse_m_per_s << " vs " << r.front.um_m_per_s;
}

}  // namespace
}  // namespace impactfit::impact
