// `impactfit wave-speed`: the JSON contract on a tiny confined scene and the
// one-line errors (exit 2) for bad options.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli_fixture.h"

namespace impactfit::testing_cli {
namespace {

class WaveSpeedCli : public CliFixture {
 protected:
  Result RunWave(const std::string& args) { return Run("wave-speed " + args); }
};

void ExpectErrorLine(const Result& r, const std::string& fragment) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(WaveSpeedCli, JsonHasTheContractKeysOnATinyScene) {
  const Result r = RunWave("--n0 0.45 --D 0.1 --h0 1 --L 5 --threads 1 --quiet --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"um_impulse_m_per_s", "um_front_m_per_s", "um_impulse_std_error_m_per_s",
                          "um_front_std_error_m_per_s", "particles", "wall_s", "stiffness_rule",
                          "agreement", "chain_speed_m_per_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["stiffness_rule"], "series");
  EXPECT_GT(j["particles"].get<int>(), 3000);
  const double c = j["chain_speed_m_per_s"].get<double>();
  for (const char* key : {"um_impulse_m_per_s", "um_front_m_per_s"}) {
    EXPECT_GT(j[key].get<double>(), 0.2 * c) << key;
    EXPECT_LT(j[key].get<double>(), c) << key;
  }
}

TEST_F(WaveSpeedCli, BadInputsGiveOneLineErrorsAndExit2) {
  ExpectErrorLine(RunWave("--n0 1.2"), "--n0 = 1.2; must be in (0, 1)");
  ExpectErrorLine(RunWave("--n0 abc"), "--n0 = 'abc'");
  ExpectErrorLine(RunWave(""), "--n0");
  ExpectErrorLine(RunWave("--n0 0.45 --preset fine"), "--preset = 'fine'; must be quick or paper");
  ExpectErrorLine(RunWave("--n0 0.45 --stiffness-rule harmonic"),
                  "--stiffness-rule = 'harmonic'; must be series, mean or constant");
  ExpectErrorLine(RunWave("--n0 0.45 --u0 -2"), "--u0 = -2; must be > 0");
  ExpectErrorLine(RunWave("--n0 0.45 --D 0"), "--D = 0; must be > 0");
  ExpectErrorLine(RunWave("--n0 0.45 --threads two"), "--threads = 'two'; must be an integer in [0, 1024]");
  ExpectErrorLine(RunWave("--n0 0.45 --seed -1"), "--seed = '-1'");
  ExpectErrorLine(RunWave("--n0 0.45 --arrival-fraction 1"), "--arrival-fraction = 1; must be in (0, 1)");
  // Infeasible porosity: the scene's own rule names n0 and its bound.
  ExpectErrorLine(RunWave("--n0 0.30"), "n0 = 0.3");
  // Stations beyond the mass: L too short for the default stations.
  ExpectErrorLine(RunWave("--n0 0.45 --L 3 --D 0.1 --h0 1"), "--L = 3; must be > 3.429 m");
  // Several problems: every one is reported, each on its own "error:" line.
  const Result many = RunWave("--n0 2 --u0 0 --preset x");
  EXPECT_EQ(many.code, 2);
  std::istringstream lines(many.err);
  int n = 0;
  for (std::string line; std::getline(lines, line); ++n) EXPECT_EQ(line.rfind("error: ", 0), 0u) << line;
  EXPECT_EQ(n, 3) << many.err;
}

}  // namespace
}  // namespace impactfit::testing_cli
