// Smoke test of the resolution study (bench/resolution_study.h): T01 at two
// very coarse resolutions, one seed, a short time limit, into a temporary
// folder: the CSVs hold the expected rows, and a second call resumes every
// run without simulating anything (a few seconds in all).
#include "resolution_study.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "impactfit/core/error.h"
#include "support/temp_dir.h"

namespace impactfit::bench {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> Lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The study's output folder is a missing subfolder of the test's temporary
// folder: the study creates it (and must not when it refuses its input).
class ResolutionStudySmoke : public test_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    dir_ = dir_ / "study";
  }
  ResolutionStudyConfig Config() const {
    ResolutionStudyConfig c;
    c.output_dir = dir_;
    c.cases = {"T01"};
    // The coarsest the packing accepts at n0 = 0.45 (D = 0.75 and 0.6 m; D/h0 0.3
    // is refused: there the packing needs n0 >= 0.465).
    c.d_over_h0 = {0.25, 0.2};
    c.extra_safety = {};
    c.seeds = {1};
    c.jobs = 2;
    c.t_end_s = 0.4;
    return c;
  }
};

TEST_F(ResolutionStudySmoke, WritesTablesAndResumes) {
  std::ostringstream out, err;
  ASSERT_EQ(RunResolutionStudy(Config(), out, err), 0) << err.str();
  const std::string e1 = err.str();
  EXPECT_EQ(Count(e1, "done T01 D/h0 "), 2u) << e1;
  EXPECT_NE(e1.find("(2/2 runs)"), std::string::npos) << e1;
  const fs::path f1 = dir_ / "runs" / "T01_Dh0.25_s0.2_seed1.h5";
  const fs::path f2 = dir_ / "runs" / "T01_Dh0.2_s0.2_seed1.h5";
  ASSERT_TRUE(fs::exists(f1));
  ASSERT_TRUE(fs::exists(f2));
  const auto t1 = fs::last_write_time(f1), t2 = fs::last_write_time(f2);

  const auto res = Lines(dir_ / "resolution.csv");
  ASSERT_EQ(res.size(), 3u);  // header + D/h0 0.25 and 0.2
  EXPECT_EQ(res[0].rfind("case,campaign_row,preset,d_over_h0,D_m,time_step_safety,is_reference,seeds,", 0), 0u);
  EXPECT_NE(res[0].find("f_max_mean_kN_per_m"), std::string::npos);
  EXPECT_NE(res[0].find("impulse_error_percent"), std::string::npos);
  EXPECT_EQ(res[1].rfind("T01,\"C23, T01\",paper,0.25,0.75,0.2,0,1,", 0), 0u) << res[1];
  EXPECT_EQ(res[2].rfind("T01,\"C23, T01\",paper,0.2,0.6,0.2,1,1,", 0), 0u)
      << res[2];
  const auto runs = Lines(dir_ / "runs.csv");
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_NE(runs[1].find("runs/T01_Dh0.25_s0.2_seed1.h5,done,"), std::string::npos) << runs[1];
  EXPECT_NE(out.str().find("## T01 (C23, T01)"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("| 0.25 | 0.75 | 0.2 | 1 |"), std::string::npos) << out.str();

  // Again: nothing runs, both files are kept as they are.
  std::ostringstream out2, err2;
  ASSERT_EQ(RunResolutionStudy(Config(), out2, err2), 0) << err2.str();
  const std::string e2 = err2.str();
  EXPECT_EQ(Count(e2, "resumed T01 D/h0 "), 2u) << e2;
  EXPECT_EQ(Count(e2, "start "), 0u) << e2;
  EXPECT_NE(e2.find("is complete, not re-run (2/2 runs)"), std::string::npos) << e2;
  EXPECT_EQ(fs::last_write_time(f1), t1);
  EXPECT_EQ(fs::last_write_time(f2), t2);
  EXPECT_EQ(Lines(dir_ / "resolution.csv"), res);
  EXPECT_NE(Lines(dir_ / "runs.csv")[1].find(",resumed,"), std::string::npos);

  // The plan alone runs and rewrites nothing.
  ResolutionStudyConfig plan = Config();
  plan.plan_only = true;
  std::ostringstream out3, err3;
  ASSERT_EQ(RunResolutionStudy(plan, out3, err3), 0);
  EXPECT_NE(out3.str().find("plan of the resolution study: 2 run(s)"), std::string::npos) << out3.str();
  EXPECT_EQ(fs::last_write_time(f1), t1);

  // Another time limit is another run: the file is not reused but run again.
  ResolutionStudyConfig other = Config();
  other.t_end_s = 0.3;
  other.d_over_h0 = {0.25};
  std::ostringstream out4, err4;
  ASSERT_EQ(RunResolutionStudy(other, out4, err4), 0) << err4.str();
  EXPECT_NE(err4.str().find("it holds another run (end_time_s 0.4 (wanted 0.3))"), std::string::npos)
      << err4.str();
  EXPECT_EQ(Count(err4.str(), "done T01 D/h0 0.25"), 1u) << err4.str();
}

TEST_F(ResolutionStudySmoke, BadInputIsRefusedBeforeAnythingRuns) {
  ResolutionStudyConfig c = Config();
  c.cases = {"T01", "medium"};
  c.d_over_h0 = {0.6};
  c.seeds = {};
  try {
    std::ostringstream out, err;
    RunResolutionStudy(c, out, err);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--cases = 'medium'; must be one of T01, high, low"), std::string::npos) << m;
    EXPECT_NE(m.find("--seeds: empty"), std::string::npos) << m;
  }
  c.cases = {"T01"};
  c.seeds = {1};
  try {
    std::ostringstream out, err;
    RunResolutionStudy(c, out, err);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    // D = 1.8 m: the packing cannot reach n0 = 0.45.
    EXPECT_NE(std::string(e.what()).find("T01 D/h0 0.6 safety 0.2 seed 1: n0 = 0.45; must be >="),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_));
}

}  // namespace
}  // namespace impactfit::bench
