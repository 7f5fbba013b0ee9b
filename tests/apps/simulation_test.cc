// The simulate glue (pipeline/simulation.h): plan validation, the dataset of a
// simulated run and its HDF5 round trip.
#include "impactfit/pipeline/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "impactfit/core/error.h"
#include "impactfit/data/dataset.h"
#include "support/temp_dir.h"

namespace impactfit::pipeline {
namespace {
namespace fs = std::filesystem;

SimulationRequest Tiny() {
  SimulationRequest q;
  q.id = "tiny";
  q.h0_m = 1.0;
  q.alpha0_deg = 60.0;
  q.u0_m_per_s = 4.0;
  q.n0 = 0.45;
  q.L_m = 3.0;
  q.D_m = 0.15;
  q.t_end_s = 0.03;
  q.threads = 1;
  q.seed = 3;
  q.u_m_m_per_s = 150.0;
  return q;
}

std::string Message(const SimulationRequest& q) {
  try {
    PlanSimulation(q);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PlanSimulation, EveryBadInputOneLineEach) {
  SimulationRequest q = Tiny();
  q.h0_m = 9.0;
  q.L_m = 0.0;
  q.alpha0_deg = 95.0;
  q.preset = "fast";
  const std::string m = Message(q);
  EXPECT_NE(m.find("--preset = 'fast'; must be one of quick, paper"), std::string::npos) << m;
  EXPECT_NE(m.find("h0 = 9; must be in (0, H) with H = 9 m"), std::string::npos) << m;
  EXPECT_NE(m.find("alpha0 = 95; must be in (0, 90]"), std::string::npos) << m;
  EXPECT_NE(m.find("L = 0; must be > 0"), std::string::npos) << m;
  q = Tiny();
  q.n0 = 0.40;  // n_min = 0.3325 + 0.3 x 0.15 (1 + 1/3 + 1/1.2) = 0.43
  EXPECT_NE(Message(q).find("n0 = 0.4; must be >= 0.430"), std::string::npos) << Message(q);
  q = Tiny();
  q.t_end_s = -1;
  EXPECT_NE(Message(q).find("--t-end = -1; must be a finite number > 0"), std::string::npos);
  q = Tiny();
  q.output_interval_s = 0.0;
  EXPECT_NE(Message(q).find("--output-interval = 0; must be a finite number > 0 (s)"),
            std::string::npos)
      << Message(q);
}

TEST(PlanSimulation, OutputIntervalOverridesThePreset) {
  SimulationRequest q = Tiny();
  EXPECT_EQ(PlanSimulation(q).settings.engine.output_interval_s, 5e-3);  // quick's
  q.output_interval_s = 5e-4;
  EXPECT_EQ(PlanSimulation(q).settings.engine.output_interval_s, 5e-4);
}

TEST(PlanSimulation, PresetsFillTheSettings) {
  SimulationRequest q = Tiny();
  q.D_m.reset();
  q.t_end_s.reset();
  q.preset = "paper";
  const SimulationPlan p = PlanSimulation(q);
  EXPECT_DOUBLE_EQ(p.scene.D_m, 1.0 / 15.0);
  EXPECT_DOUBLE_EQ(p.settings.engine.output_interval_s, 1e-3);
  EXPECT_DOUBLE_EQ(p.rules.end_time_s, 1.5 * 4.0 / (0.3 * 9.81) + 1.0);
}

TEST(RunSimulation, DatasetHoldsEverythingAndRoundTrips) {
  const SimulationPlan plan = PlanSimulation(Tiny());
  const SimulationOutput out = RunSimulation(plan, {});
  const data::Dataset& ds = out.dataset;
  EXPECT_EQ(ds.stop_reason, "time limit");
  EXPECT_EQ(ds.series.t_s.size(), 6u);  // 0.03 s at the quick preset's 5 ms
  ASSERT_TRUE(ds.packing.has_value());
  EXPECT_EQ(ds.packing->radii_m.size(), out.summary.particles);
  EXPECT_EQ(ds.packing->velocities_m_per_s[0][0], 4.0);
  ASSERT_TRUE(ds.deposit.has_value());
  ASSERT_TRUE(ds.h_res_m.has_value());
  for (const char* key :
       {"case_id", "preset", "h0_m", "alpha0_deg", "u0_m_per_s", "n0", "L_m", "D_m", "seed",
        "diameter_ratio", "rho_s_kg_per_m3", "width_factor", "channel_width_m",
        "obstacle_height_m", "packing.inflation", "packing.insertion_margin",
        "packing.max_iterations", "friction.grain", "friction.base", "friction.obstacle",
        "friction.side_walls", "material.normal_stiffness_per_diameter_Pa",
        "material.shear_stiffness_per_diameter_Pa", "material.stiffness_rule",
        "material.normal_restitution", "material.tangential_restitution", "gravity_z_m_per_s2",
        "time_step_safety", "dt_s", "skin_m", "reorder_every_rebuilds", "max_overlap_fraction",
        "output_interval_s", "threads", "end_time_s", "at_rest_fraction", "at_rest_duration_s",
        "coordination_radius_m", "coordination_upstream_m", "u_m_m_per_s"})
    EXPECT_TRUE(ds.config.count(key)) << key;
  EXPECT_FALSE(ds.config.count("t_rest_s"));  // stopped by the time limit
  EXPECT_EQ(std::get<std::string>(ds.config.at("material.stiffness_rule")), "series");
  EXPECT_EQ(std::get<double>(ds.config.at("u_m_m_per_s")), 150.0);
  EXPECT_EQ(std::get<std::int64_t>(ds.config.at("seed")), 3);

  const test_support::TempDir dir;
  const fs::path path = dir / "roundtrip.h5";
  data::WriteDataset(path, ds);
  data::Dataset back = data::ReadDataset(path);
  fs::remove(path);
  data::Dataset expected = ds;
  expected.tool_version = back.tool_version;  // stamped by the writer
  expected.git_revision = back.git_revision;
  expected.created_utc = back.created_utc;
  EXPECT_EQ(back.config, expected.config);
  EXPECT_EQ(back.series, expected.series);
  EXPECT_EQ(back.packing, expected.packing);
  EXPECT_EQ(back.deposit, expected.deposit);
  EXPECT_TRUE(back == expected);
  // The summary agrees with the series.
  double fmax = -1e300;
  for (double f : ds.series.Find(data::kForceChannel)->values) fmax = std::max(fmax, f);
  EXPECT_EQ(out.summary.f_max_kN_per_m, fmax);
  EXPECT_NEAR(out.summary.porosity, 0.45, 0.003);

  // The cost estimate `campaign` schedules by, against the run: the engine
  // takes dt from the packing's actual extreme radii, which lie inside the
  // nominal [Dmin, Dmax] the estimate uses, so its dt is a little larger.
  const CostEstimate cost = EstimateCost(plan);
  EXPECT_LE(cost.dt_s, out.summary.dt_s);
  EXPECT_GT(cost.dt_s, 0.9 * out.summary.dt_s);
  EXPECT_NEAR(cost.particles, static_cast<double>(out.summary.particles), 0.02 * cost.particles);
  EXPECT_NEAR(cost.steps, static_cast<double>(out.summary.steps), 0.1 * cost.steps);
  EXPECT_DOUBLE_EQ(cost.particle_steps, cost.particles * cost.steps);
}

TEST(EstimateCost, GrowsWithLengthAndFinerGrains) {
  SimulationRequest q = Tiny();
  const double base = EstimateCost(PlanSimulation(q)).particle_steps;
  q.L_m = 6.0;
  EXPECT_NEAR(EstimateCost(PlanSimulation(q)).particle_steps / base, 2.0, 0.2);
  q.L_m = 3.0;
  // (0.15/0.1)^2 more grains (b = 8 D narrows with D), 1.5 times more steps (dt ~ D).
  q.D_m = 0.1;
  EXPECT_NEAR(EstimateCost(PlanSimulation(q)).particle_steps / base, std::pow(1.5, 3), 0.3);
  q.D_m = 0.15;
  q.t_end_s = 0.06;
  EXPECT_NEAR(EstimateCost(PlanSimulation(q)).particle_steps / base, 2.0, 1e-9);
}

TEST(PlanSimulation, NoStopAtRestDisablesOnlyTheAtRestRule) {
  SimulationRequest q = Tiny();
  q.t_end_s.reset();
  const SimulationPlan stop = PlanSimulation(q);
  EXPECT_EQ(stop.rules.at_rest_fraction, stop.preset.at_rest_fraction);
  EXPECT_GT(stop.rules.at_rest_fraction, 0.0);
  q.stop_at_rest = false;
  const SimulationPlan run_on = PlanSimulation(q);
  EXPECT_EQ(run_on.rules.at_rest_fraction, 0.0);  // the engine's "disabled"
  EXPECT_EQ(run_on.rules.end_time_s, stop.rules.end_time_s);
  EXPECT_EQ(run_on.rules.at_rest_duration_s, stop.rules.at_rest_duration_s);
}

TEST(PlanSimulation, EffectiveLengthIsOptInAndCapsTheMassAt30h0) {
  SimulationRequest q;
  q.h0_m = 3.0;
  q.alpha0_deg = 60.0;
  q.u0_m_per_s = 8.0;
  q.n0 = 0.45;
  q.L_m = 120.0;
  EXPECT_EQ(PlanSimulation(q).scene.L_m, 120.0);  // off by default
  q.effective_length = true;
  const SimulationPlan c68 = PlanSimulation(q);
  EXPECT_EQ(c68.scene.L_m, 90.0);
  EXPECT_EQ(c68.request.L_m, 120.0);  // the nominal length is kept
  q.L_m = 90.0;
  EXPECT_DOUBLE_EQ(EstimateCost(c68).particle_steps, EstimateCost(PlanSimulation(q)).particle_steps);
  q.L_m = 60.0;
  EXPECT_EQ(PlanSimulation(q).scene.L_m, 60.0);  // T01: shorter than 30 h0, whole mass
  q.h0_m = 2.0;
  EXPECT_EQ(PlanSimulation(q).scene.L_m, 60.0);  // L = 30 h0: nothing dropped
  q.h0_m = 1.5;
  EXPECT_EQ(PlanSimulation(q).scene.L_m, 45.0);
  q.L_m = 0.0;  // still reported as the case's input
  EXPECT_NE(Message(q).find("L = 0; must be > 0"), std::string::npos) << Message(q);
}

TEST(RunSimulation, EffectiveLengthIsRecordedAndNoGrainLiesBehindIt) {
  SimulationRequest q = Tiny();
  q.L_m = 36.0;
  q.D_m = 0.2;  // n0 = 0.45 reachable: n_min = 0.3325 + 0.3 x 0.2 (1 + 1/30 + 1/1.6) = 0.432
  q.t_end_s = 0.01;
  q.effective_length = true;
  const SimulationOutput out = RunSimulation(PlanSimulation(q), {});
  const data::Dataset& ds = out.dataset;
  EXPECT_EQ(std::get<double>(ds.config.at("L_m")), 36.0);
  EXPECT_EQ(ds.inputs.L_m, 36.0);
  EXPECT_EQ(std::get<double>(ds.config.at("effective_length_m")), 30.0);
  EXPECT_EQ(std::get<std::string>(ds.config.at("effective_length_rule")),
            "min(L, 30 h0) (--effective-length)");
  ASSERT_TRUE(ds.packing.has_value());
  double x_min = 0;
  for (const auto& p : ds.packing->positions_m) x_min = std::min(x_min, p[0]);
  EXPECT_GE(x_min, -30.0);
  EXPECT_LT(x_min, -29.0);  // the mass does reach back to the effective length
  q.effective_length = false;
  q.L_m = 3.0;
  const SimulationOutput full = RunSimulation(PlanSimulation(q), {});
  EXPECT_EQ(std::get<double>(full.dataset.config.at("effective_length_m")), 3.0);
  EXPECT_EQ(std::get<std::string>(full.dataset.config.at("effective_length_rule")), "off (whole mass)");
  EXPECT_EQ(std::get<std::int64_t>(full.dataset.config.at("stop_at_rest")), 1);
}

}  // namespace
}  // namespace impactfit::pipeline
