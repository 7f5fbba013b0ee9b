// `impactfit campaign FILE --plan`: one row per case with EstimateCost's
// figures, totals that add up, a CPU estimate = particle-steps x the given
// ns, and nothing run or written (no engine runs here: fast).
#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"
#include "impactfit/data/paths.h"

namespace impactfit::testing_cli {
namespace {

struct PlanRow {
  double L_sim_m = 0, particles = 0, dt_s = 0, t_limit_s = 0, steps = 0, particle_steps = 0;
};

class CampaignPlanCli : public CliFixture {
 protected:
  std::string Campaign() const { return data::DefaultCampaignPath().string(); }
  // The case rows of the table (lines starting with a case id "C..").
  static std::map<std::string, PlanRow> Rows(const std::string& out) {
    std::map<std::string, PlanRow> rows;
    std::istringstream lines(out);
    for (std::string line; std::getline(lines, line);) {
      std::istringstream in(line);
      std::string id, tag;
      PlanRow r;
      if (line.rfind("C", 0) == 0 && in >> id >> tag >> r.L_sim_m >> r.particles >> r.dt_s >>
                                         r.t_limit_s >> r.steps >> r.particle_steps)
        rows[id] = r;
    }
    return rows;
  }
  static double NumberAfter(const std::string& out, const std::string& key) {
    const auto at = out.find(key);
    EXPECT_NE(at, std::string::npos) << key << "\n" << out;
    return at == std::string::npos ? -1 : std::stod(out.substr(at + key.size()));
  }
};

TEST_F(CampaignPlanCli, RowsTotalsAndCpuEstimate) {
  const Result r = Run("campaign " + Campaign() +
                       " --plan --preset quick --cases C23,C68,T01 --ns-per-particle-step 200 "
                       "--steps-ratio 0.5");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const auto rows = Rows(r.out);
  ASSERT_EQ(rows.size(), 2u) << r.out;  // T01 is C23: listed once
  const PlanRow& c23 = rows.at("C23");
  const PlanRow& c68 = rows.at("C68");
  // Measured on the quick campaign (seed 1, time-step safety 0.3): C23 5,099
  // grains, dt 1.7167e-4 s (26,662 upper-bound steps to 4.577 s); C68 (L 120 m)
  // 10,272 grains. The
  // packing hits n0 within 0.003 and the count estimate is within 2 % of it
  // (SimulationTest); dt is the engine's own rule, so it matches to 0.1 %.
  EXPECT_EQ(c23.L_sim_m, 60.0);
  EXPECT_EQ(c68.L_sim_m, 120.0);
  EXPECT_NEAR(c23.particles, 5099, 0.02 * 5099);
  EXPECT_NEAR(c68.particles, 10272, 0.02 * 10272);
  EXPECT_NEAR(c23.dt_s, 4.577 / 26662, 1e-3 * 4.577 / 26662);
  EXPECT_NEAR(c23.t_limit_s, 1.5 * 8 / (0.3 * 9.81) + 0.5, 1e-3);
  // dt is printed to 4 significant digits (%.3e): up to 5e-4 relative.
  EXPECT_NEAR(c23.steps, c23.t_limit_s / c23.dt_s, 5e-4 * c23.steps);
  EXPECT_NEAR(c23.particle_steps, c23.particles * c23.steps, 1e-3 * c23.particle_steps);
  // Same inputs except L: the same D, dt and time limit, twice the length.
  EXPECT_DOUBLE_EQ(c68.dt_s, c23.dt_s);
  EXPECT_NEAR(c68.particles / c23.particles, 2.0, 0.05);

  const double total = NumberAfter(r.out, "steps, ");
  EXPECT_NEAR(total, c23.particle_steps + c68.particle_steps, 1e-3 * total);
  const double cpu_ub = NumberAfter(r.out, "x 200 ns = ");
  EXPECT_NEAR(cpu_ub, total * 200e-9, 1.0);
  const double cpu_expected = NumberAfter(r.out, "cpu time, expected: x 0.5 (steps ratio: runs stop at rest) = ");
  EXPECT_NEAR(cpu_expected, 0.5 * cpu_ub, 1.0);
  // The wall estimate spreads the expected CPU over this machine's cores.
  const double cores = NumberAfter(r.out, "wall time, expected: on ");
  EXPECT_GE(cores, 1.0);
  const double wall = NumberAfter(r.out, "with --jobs auto about cpu / " + std::to_string(static_cast<int>(cores)) + " = ");
  EXPECT_NEAR(wall, cpu_expected / cores, 1.0);
  EXPECT_NE(r.out.find("confined tests: 1 (n0 = 0.45)"), std::string::npos) << r.out;
  EXPECT_EQ(FileCount(), 0u) << "the plan writes nothing";
}

TEST_F(CampaignPlanCli, EffectiveLengthShrinksOnlyTheLongCases) {
  const Result r = Run("campaign " + Campaign() + " --plan --cases C23,C68,C07 --effective-length");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = Rows(r.out);
  ASSERT_EQ(rows.size(), 3u) << r.out;
  const Result full = Run("campaign " + Campaign() + " --plan --cases C23,C68,C07");
  ASSERT_EQ(full.code, 0) << full.err;
  const auto whole = Rows(full.out);
  // C68 (L 120 m, h0 3 m) is simulated over 90 m: 3/4 of the prism (the
  // front wedge, 1.7 m long, is the same), so 0.74-0.76 of the grains.
  EXPECT_EQ(rows.at("C68").L_sim_m, 90.0);
  EXPECT_EQ(whole.at("C68").L_sim_m, 120.0);
  const double ratio = rows.at("C68").particles / whole.at("C68").particles;
  EXPECT_GT(ratio, 0.74);
  EXPECT_LT(ratio, 0.76);
  // L = 60 m rows at h0 2 and 3 m are not shorter than 30 h0: unchanged.
  EXPECT_EQ(rows.at("C23").particles, whole.at("C23").particles);
  EXPECT_EQ(rows.at("C07").particles, whole.at("C07").particles);
}

TEST_F(CampaignPlanCli, TimeStepSafetyScalesTheTimeStep) {
  // dt = safety x sqrt(m_min/k_max): half the preset's 0.2 halves dt and
  // doubles the upper-bound steps; the particles do not change.
  const Result def = Run("campaign " + Campaign() + " --plan --preset paper --cases C23");
  const Result half =
      Run("campaign " + Campaign() + " --plan --preset paper --cases C23 --time-step-safety 0.1");
  ASSERT_EQ(def.code, 0) << def.err;
  ASSERT_EQ(half.code, 0) << half.err;
  const PlanRow a = Rows(def.out).at("C23"), b = Rows(half.out).at("C23");
  EXPECT_NEAR(b.dt_s / a.dt_s, 0.5, 1e-3);
  EXPECT_NEAR(b.steps / a.steps, 2.0, 2e-3);
  EXPECT_EQ(b.particles, a.particles);
}

TEST_F(CampaignPlanCli, WidthFactorScalesTheGrainCount) {
  // b = factor x D: at the same D (paper preset: D = min(0.2 m, h0/15)), 6 D
  // instead of 8 D holds 3/4 of the grains; dt does not change.
  const Result def = Run("campaign " + Campaign() + " --plan --preset paper --cases C23");
  const Result narrow =
      Run("campaign " + Campaign() + " --plan --preset paper --cases C23 --width-factor 6");
  ASSERT_EQ(def.code, 0) << def.err;
  ASSERT_EQ(narrow.code, 0) << narrow.err;
  const PlanRow a = Rows(def.out).at("C23"), b = Rows(narrow.out).at("C23");
  EXPECT_NEAR(b.particles / a.particles, 0.75, 0.01);
  EXPECT_EQ(b.dt_s, a.dt_s);
}

TEST_F(CampaignPlanCli, WholeCampaignNeedsNoOutputFolderAndDefaultsAreStated) {
  const Result r = Run("campaign " + Campaign() + " --plan");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Rows(r.out).size(), 80u);
  EXPECT_NE(r.out.find("preset quick"), std::string::npos);
  EXPECT_NE(r.out.find("x 60 ns = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("x 0.418 (steps ratio"), std::string::npos) << r.out;
  EXPECT_EQ(FileCount(), 0u);
}

TEST_F(CampaignPlanCli, TheCpuCostPerParticleStepIsThePresets) {
  // Paper-sized scenes cost more per particle-step than quick ones (bigger
  // scenes, more contacts per grain in their piles): the plan costs each
  // preset at its own measured figure, and --ns-per-particle-step overrides it.
  const Result quick = Run("campaign " + Campaign() + " --plan --preset quick --cases C23");
  const Result paper = Run("campaign " + Campaign() + " --plan --preset paper --cases C23");
  const Result given =
      Run("campaign " + Campaign() + " --plan --preset paper --cases C23 --ns-per-particle-step 120");
  ASSERT_EQ(quick.code, 0) << quick.err;
  ASSERT_EQ(paper.code, 0) << paper.err;
  ASSERT_EQ(given.code, 0) << given.err;
  EXPECT_NE(quick.out.find("x 60 ns = "), std::string::npos) << quick.out;
  EXPECT_NE(paper.out.find("x 76 ns = "), std::string::npos) << paper.out;
  // Each preset's own steps ratio, measured on its whole campaign.
  EXPECT_NE(quick.out.find("x 0.418 (steps ratio"), std::string::npos) << quick.out;
  EXPECT_NE(paper.out.find("x 0.47 (steps ratio"), std::string::npos) << paper.out;
  EXPECT_NE(given.out.find("x 120 ns = "), std::string::npos) << given.out;
}

TEST_F(CampaignPlanCli, BadOptionsAreRefused) {
  const Result ns = Run("campaign " + Campaign() + " --plan --ns-per-particle-step -3 --steps-ratio 2");
  EXPECT_EQ(ns.code, 2);
  EXPECT_NE(ns.err.find("--ns-per-particle-step = -3; must be a finite number > 0"), std::string::npos)
      << ns.err;
  EXPECT_NE(ns.err.find("--steps-ratio = 2; must be in (0, 1]"), std::string::npos) << ns.err;
  const Result no_out = Run("campaign " + Campaign() + " --cases C23");
  EXPECT_EQ(no_out.code, 2);
  EXPECT_NE(no_out.err.find("-o/--output: required"), std::string::npos) << no_out.err;
  const Result only_plan = Run("campaign " + Campaign() + " --cases C23 --ns-per-particle-step 90 -o " +
                               (dir_ / "out").string());
  EXPECT_EQ(only_plan.code, 2);
  EXPECT_NE(only_plan.err.find("only with --plan"), std::string::npos) << only_plan.err;
  EXPECT_EQ(FileCount(), 0u);
}

}  // namespace
}  // namespace impactfit::testing_cli
