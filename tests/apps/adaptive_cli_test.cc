// `impactfit recalibrate --adaptive` at the quick preset: a seed, at least
// one designed round within the wall-time budget, the rounds table, the
// final analysis, and --resume going on from the design (bad input:
// design_cli_test.cc).
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <set>
#include <sstream>

#include "cli_fixture.h"
#include "impactfit/data/campaign_file.h"

namespace impactfit::testing_cli {
namespace {

class Adaptive : public CliFixture {
 protected:
  // Small quick cases (h0 2-3 m, short masses) so that the rounds take seconds.
  std::string Args(const fs::path& out, const std::string& budget) const {
    return "recalibrate --adaptive --budget " + budget +
           " --preset quick --h0 2:3 --L 40:60 --seed-cases 5 --batch 3 --pool 200 "
           "--bootstrap 0 --estimator staged --no-cross-validation --jobs 2 -o " +
           out.string();
  }
  static int Rows(const fs::path& csv) {
    std::ifstream in(csv);
    int n = 0;
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') ++n;
    return n - 1;  // the header
  }
};

TEST_F(Adaptive, SeedsDesignsRoundsWithinTheBudgetAndResumes) {
  const fs::path out = dir_ / "adaptive";
  const auto t0 = std::chrono::steady_clock::now();
  const Result r = Run(Args(out, "75s"));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  for (const char* f : {"campaign.csv", "rounds.csv", "adaptive.md", "features.csv",
                        "coefficients.json", "report.md", "rounds/0/features.csv",
                        "rounds/0/coefficients.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const std::vector<data::CampaignCase> design = data::ReadCampaign(out / "campaign.csv");
  std::set<std::string> groups;
  for (const auto& c : design) {
    groups.insert(c.group);
    EXPECT_GE(c.h0_m, 2.0);
    EXPECT_LE(c.h0_m, 3.0);
    EXPECT_TRUE(fs::exists(out / "runs" / (c.id + ".h5"))) << c.id;
  }
  EXPECT_TRUE(groups.count("seed"));
  EXPECT_TRUE(groups.count("round1")) << r.out;
  EXPECT_GE(design.size(), 8u);
  const int rounds = Rows(out / "rounds.csv");
  EXPECT_GE(rounds, 2);
  // The budget is the whole job's wall time (a run already started is
  // finished, so allow one round's overrun).
  EXPECT_LT(wall, 75 + 60) << r.out;
  EXPECT_NE(Slurp(out / "adaptive.md").find("| seed | 5 |"), std::string::npos);

  // --resume: the design so far is kept and the rounds go on from it.
  const Result again = Run(Args(out, "40s") + " --resume");
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("resuming the design"), std::string::npos) << again.out;
  const std::vector<data::CampaignCase> more = data::ReadCampaign(out / "campaign.csv");
  ASSERT_GE(more.size(), design.size());
  for (std::size_t i = 0; i < design.size(); ++i) EXPECT_EQ(more[i].id, design[i].id);
  // Without --resume a folder holding a design is refused.
  const Result refused = Run(Args(out, "40s"));
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("--resume"), std::string::npos) << refused.err;
}

}  // namespace
}  // namespace impactfit::testing_cli
