// RunImpact, the deposit profile and the preset rules.
#include "impactfit/impact/impact_run.h"

#include <gtest/gtest.h>

#include <cmath>

#include "impactfit/impact/presets.h"
#include "impactfit/scene/scene.h"

namespace impactfit::impact {
namespace {

dem::ParticleInit Grain(double x, double z, double r) {
  dem::ParticleInit p;
  p.position_m = {x, 0.5, z};
  p.radius_m = r;
  return p;
}

TEST(DepositProfile, BinsOfWidthDFromTheObstacle) {
  // Bins of 0.5 m: [-0.5, 0) holds grains topping at 1.1 and 0.7 -> 1.1;
  // [-1, -0.5) is empty -> 0; [-1.5, -1) tops at 0.3. A grain above H = 9 m
  // and one thrown over the obstacle (x > 0) are ignored, as are non-finite ones.
  const std::vector<dem::ParticleInit> g = {Grain(-0.2, 1.0, 0.1), Grain(-0.4, 0.6, 0.1),
                                            Grain(-1.2, 0.2, 0.1), Grain(-0.3, 9.5, 0.1),
                                            Grain(0.4, 0.2, 0.1), Grain(NAN, 0.2, 0.1)};
  std::vector<double> x, z;
  DepositProfile(g, 0.5, 9.0, &x, &z);
  ASSERT_EQ(x.size(), 3u);
  EXPECT_DOUBLE_EQ(x[0], -1.25);
  EXPECT_DOUBLE_EQ(x[1], -0.75);
  EXPECT_DOUBLE_EQ(x[2], -0.25);
  EXPECT_DOUBLE_EQ(z[0], 0.3);
  EXPECT_DOUBLE_EQ(z[1], 0.0);
  EXPECT_DOUBLE_EQ(z[2], 1.1);
}

TEST(Presets, PaperKeepsDOverH0AtMost0067) {
  const Preset& paper = *FindPreset("paper");
  EXPECT_DOUBLE_EQ(PresetDiameter_m(paper, 3.0, 60.0, 0.45), 0.2);      // Table 1's D
  EXPECT_DOUBLE_EQ(PresetDiameter_m(paper, 2.0, 60.0, 0.45), 2.0 / 15);  // D/h0 = 1/15
  EXPECT_DOUBLE_EQ(PresetDiameter_m(paper, 5.0, 60.0, 0.45), 0.2);
  EXPECT_EQ(FindPreset("fast"), nullptr);
  EXPECT_EQ(PresetNames(), "quick, paper");
}

TEST(Presets, QuickShrinksDOnlyWhereN0NeedsIt) {
  const Preset& quick = *FindPreset("quick");
  // n0 = 0.45 is reachable at D = h0/6 (n_min = 0.3325 + 0.3 D (1/3 + 1/60 + 1/(8 D)) = 0.4225).
  EXPECT_DOUBLE_EQ(PresetDiameter_m(quick, 3.0, 60.0, 0.45), 0.5);
  // n0 = 0.40 is not: D shrinks until n_min = 0.40 - margin.
  const double d = PresetDiameter_m(quick, 3.0, 60.0, 0.40);
  EXPECT_LT(d, 0.5);
  scene::SceneConfig c;
  c.h0_m = 3.0;
  c.L_m = 60.0;
  c.n0 = 0.40;
  c.D_m = d;
  EXPECT_LE(c.MinReachablePorosity(), 0.40 - quick.porosity_margin);
  EXPECT_NEAR(c.MinReachablePorosity(), 0.40 - quick.porosity_margin, 1e-9);
  // By the formula: D = (0.398 - 0.3325 - 0.0375) / (0.3 (1/3 + 1/60)) = 0.2667 m.
  EXPECT_NEAR(d, 0.028 / (0.3 * (1.0 / 3 + 1.0 / 60)), 1e-9);
  EXPECT_TRUE(c.Validate().empty());
}

TEST(Presets, TimeLimitFromTheSlidingBlock) {
  const Preset& quick = *FindPreset("quick");
  // u0 = 8 m/s, mu_b = 0.3: t_stop = 8 / 2.943 = 2.718 s -> 1.5 x 2.718 + 0.5.
  EXPECT_NEAR(PresetTimeLimit_s(quick, 8.0, 0.3), 1.5 * 8.0 / (0.3 * 9.81) + 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(PresetTimeLimit_s(quick, 100.0, 0.3), quick.max_time_s);
}

scene::Scene TinyScene() {
  scene::SceneConfig c;
  c.h0_m = 1.0;
  c.L_m = 3.0;
  c.D_m = 0.15;
  c.n0 = 0.45;
  c.alpha0_deg = 60.0;
  c.seed = 7;
  return scene::BuildScene(c);
}

class Collect : public dem::RecordSink {
 public:
  void OnSample(const dem::Sample& s) override {
    t.push_back(s.end_time_s);
    for (const auto& r : s.readings)
      if (r.name == "obstacle.force") f.push_back(r.value[0]);
  }
  std::vector<double> t, f;
};

TEST(RunImpact, SameSeedSameSeriesBitwise) {
  const scene::Scene sc = TinyScene();
  ImpactSettings st;
  st.u0_m_per_s = 4.0;
  st.engine.output_interval_s = 2e-3;
  st.engine.threads = 1;
  dem::StopRules rules;
  rules.end_time_s = 0.04;
  Collect a, b;
  int progress_calls = 0, snapshots = 0;
  RunCallbacks cb;
  cb.progress = [&](const RunProgress& p) {
    ++progress_calls;
    EXPECT_EQ(p.particles, sc.packing.size());
    EXPECT_DOUBLE_EQ(p.end_time_s, 0.04);
  };
  cb.snapshot_interval_s = 0.01;
  cb.snapshot = [&](int index, double, const std::vector<dem::ParticleInit>& ps) {
    EXPECT_EQ(index, snapshots);
    EXPECT_EQ(ps.size(), sc.packing.size());
    ++snapshots;
  };
  const ImpactRunResult ra = RunImpact(sc, st, rules, &a, cb);
  const ImpactRunResult rb = RunImpact(TinyScene(), st, rules, &b);
  ASSERT_EQ(a.t.size(), 20u);  // 0.04 s / 2 ms
  EXPECT_EQ(progress_calls, 20);
  EXPECT_EQ(snapshots, 5);  // t = 0, 0.01, 0.02, 0.03, 0.04
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.f, b.f);  // bitwise
  EXPECT_EQ(ra.summary.reason, dem::StopReason::kTimeLimit);
  EXPECT_EQ(ra.summary.steps, rb.summary.steps);
  // The front reaches the wall: a positive force at the end.
  EXPECT_GT(a.f.back(), 0.0);
  // h_res / f_res: the mean over the last 10 % (2 samples).
  EXPECT_NEAR(ra.f_res_kN_per_m, 0.5 * (a.f[18] + a.f[19]) / ra.channel_width_m / 1000.0, 1e-12);
  EXPECT_NEAR(ra.residual_window_s, 2 * 2e-3, ra.summary.time_step_s);  // samples end on steps
  EXPECT_NEAR(ra.residual_from_s, a.t[17], 1e-15);
  EXPECT_GT(ra.h_res_m, 0.0);
  EXPECT_LT(ra.h_res_m, 1.2);
  // Initial state: every grain at u0 along x.
  ASSERT_EQ(ra.initial.size(), sc.packing.size());
  for (const auto& p : ra.initial) EXPECT_EQ(p.velocity_m_per_s.x, 4.0);
  double ke = 0;
  const auto m = sc.Masses_kg();
  for (double mi : m) ke += 0.5 * mi * 16.0;
  EXPECT_NEAR(ra.initial_kinetic_J, ke, 1e-9 * ke);
  // The deposit covers the mass from x = -L to the obstacle, below h0 + D.
  ASSERT_FALSE(ra.deposit_x_m.empty());
  EXPECT_LT(ra.deposit_x_m.front(), -2.7);
  EXPECT_GT(ra.deposit_x_m.back(), -0.15);
  for (double z : ra.deposit_z_m) EXPECT_LT(z, 1.3);
}

}  // namespace
}  // namespace impactfit::impact
