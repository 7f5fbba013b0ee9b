// `impactfit design` end to end: synthetic features over the 80-case design
// are fitted (`impactfit fit`, a coefficient file with its covariance), and
// the proposed cases are a campaign file that `impactfit campaign --plan`
// reads back; bad input exits 2 with one error line per problem and no file,
// also for `recalibrate --adaptive`.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>

#include "cli_fixture.h"
#include "impactfit/data/campaign_file.h"

namespace impactfit::testing_cli {
namespace {

class DesignCli : public CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    features_ = (dir_ / "features.csv").string();
    coeffs_ = (dir_ / "coeffs.json").string();
    ASSERT_EQ(Run("synthesize -o " + features_).code, 0);
    const Result fit = Run("fit " + features_ + " -o " + coeffs_);
    ASSERT_EQ(fit.code, 0) << fit.err;
  }
  std::string Base() const { return "design --coeffs " + coeffs_ + " --features " + features_; }
  std::string features_, coeffs_;
};

TEST_F(DesignCli, ProposesACampaignThatTheCampaignCommandReads) {
  const std::string out = (dir_ / "next.csv").string();
  const Result r = Run(Base() + " --count 5 --pool 300 -o " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<data::CampaignCase> cases = data::ReadCampaign(out);
  ASSERT_EQ(cases.size(), 5u);
  std::set<std::string> ids;
  for (const auto& c : cases) {
    ids.insert(c.id);
    EXPECT_EQ(c.group, "design");
    EXPECT_GE(c.h0_m, 2.0);
    EXPECT_LE(c.h0_m, 3.0);
    EXPECT_GE(c.alpha0_deg, 40.0);
    EXPECT_LE(c.alpha0_deg, 90.0);
  }
  EXPECT_EQ(ids.size(), 5u);
  EXPECT_TRUE(ids.count("D1"));
  // Gain and cost are columns of the file, the report on stdout.
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(",rank,expected_gain,cpu_s,gain_per_cpu_s\n"), std::string::npos) << text;
  EXPECT_NE(r.out.find("Predicted 95 % interval widths"), std::string::npos);
  EXPECT_NE(r.out.find("cn_slope"), std::string::npos);
  const Result plan = Run("campaign " + out + " --plan --preset paper");
  EXPECT_EQ(plan.code, 0) << plan.err;
  // A budget: fewer cases, and their expected cost within it.
  const std::string cheap = (dir_ / "cheap.csv").string();
  const Result b = Run(Base() + " --count 50 --pool 300 --cpu-budget 10m --preset paper -o " + cheap);
  ASSERT_EQ(b.code, 0) << b.err;
  double cpu = 0;
  std::ifstream cin(cheap);
  std::string line;
  int rows = 0;
  while (std::getline(cin, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("id,", 0) == 0) continue;
    ++rows;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 12u) << line;
    cpu += std::stod(cells[10]);
  }
  EXPECT_GT(rows, 0);
  EXPECT_LT(rows, 50);
  EXPECT_LE(cpu, 600.0 + 0.05 * rows);
}

TEST_F(DesignCli, BadInputExitsTwoWithoutAFile) {
  const std::string out = (dir_ / "bad.csv").string();
  for (const std::string& args :
       {Base() + " --count 0 -o " + out, Base() + " --cpu-budget soon -o " + out,
        Base() + " --criterion best -o " + out, Base() + " --criterion band -o " + out,
        Base() + " --alpha0 40:95 -o " + out, Base() + " --preset huge -o " + out,
        "design --from " + (dir_ / "nothing").string() + " -o " + out,
        Base() + " -o " + features_}) {
    const Result r = Run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  const Result r = Run(Base() + " --count 0 --criterion best -o " + out);
  EXPECT_NE(r.err.find("--count = 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--criterion = best"), std::string::npos) << r.err;
}

class AdaptiveCli : public CliFixture {};

// `recalibrate --adaptive`'s bad input (the run itself: adaptive_cli_test.cc).
TEST_F(AdaptiveCli, BadInputStopsBeforeAnyRun) {
  const fs::path out = dir_ / "bad";
  for (const std::string& args :
       {std::string("recalibrate --adaptive --preset quick -o ") + out.string(),
        "recalibrate --adaptive --budget soon --preset quick -o " + out.string(),
        "recalibrate --budget 10m --preset quick -o " + out.string(),
        "recalibrate --adaptive --budget 10m --cases C01 --preset quick -o " + out.string(),
        "recalibrate --adaptive --budget 10m --seed-cases 2 --preset quick -o " + out.string(),
        "recalibrate --adaptive --budget 10m --alpha0 40:95 --preset quick -o " + out.string(),
        "recalibrate --adaptive --budget 10m --h0 3:2 --preset quick -o " + out.string()}) {
    const Result r = Run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
}  // namespace impactfit::testing_cli
