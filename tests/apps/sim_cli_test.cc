// `impactfit simulate`, `export` and `campaign`: bad input gives one-line
// errors, exit 2 and no output file (no engine runs here: fast).
#include <gtest/gtest.h>

#include <sstream>

#include "cli_fixture.h"
#include "impactfit/data/paths.h"

namespace impactfit::testing_cli {
namespace {

class SimCli : public CliFixture {
 protected:
  void ExpectRefused(const std::string& args, const std::vector<std::string>& fragments) {
    const Result r = Run(args);
    EXPECT_EQ(r.code, 2) << r.err;
    for (const auto& f : fragments) EXPECT_NE(r.err.find(f), std::string::npos) << f << "\n" << r.err;
    std::istringstream lines(r.err);
    int count = 0;
    for (std::string line; std::getline(lines, line); ++count)
      EXPECT_EQ(line.rfind("error: ", 0), 0u) << line;
    EXPECT_GE(count, static_cast<int>(fragments.size()));
    EXPECT_EQ(FileCount(), 0u) << "no output may be written";
  }
  std::string Out() const { return (dir_ / "run.h5").string(); }
};

TEST_F(SimCli, ObstacleHeightLengthAngleAreChecked) {
  ExpectRefused("simulate --h0 9 --alpha0 60 --u0 8 --n0 0.45 --L 60 -o " + Out(),
                {"error: h0 = 9; must be in (0, H) with H = 9 m"});
  ExpectRefused("simulate --h0 3 --alpha0 60 --u0 8 --n0 0.45 --L 0 -o " + Out(),
                {"error: L = 0; must be > 0 (mass base length, m)"});
  ExpectRefused("simulate --h0 3 --alpha0 0 --u0 8 --n0 0.45 --L 60 -o " + Out(),
                {"error: alpha0 = 0; must be in (0, 90]"});
  ExpectRefused("simulate --h0 3 --alpha0 91 --u0 8 --n0 0.45 --L 60 -o " + Out(),
                {"error: alpha0 = 91; must be in (0, 90]"});
}

TEST_F(SimCli, AllProblemsAtOnce) {
  ExpectRefused("simulate --h0 12 --alpha0 120 --u0 -1 --n0 0.45 --L -5 --preset fast -o " + Out(),
                {"error: --preset = 'fast'; must be one of quick, paper", "error: h0 = 12",
                 "error: alpha0 = 120", "error: L = -5", "error: u0 = "});
}

TEST_F(SimCli, InfeasiblePorosityForTheResolution) {
  // quick at h0 = 1, L = 3 with --D 0.15: n_min = 0.3325 + 0.3 x 0.15 (1 + 1/3 + 1/1.2) = 0.430.
  ExpectRefused("simulate --h0 1 --alpha0 60 --u0 4 --n0 0.40 --L 3 --D 0.15 -o " + Out(),
                {"error: n0 = 0.4; must be >= 0.430 here"});
}

TEST_F(SimCli, MissingInputsAndBadNumbers) {
  ExpectRefused("simulate --h0 3 --alpha0 abc --u0 8 -o " + Out(),
                {"error: --alpha0 = 'abc': not a finite number", "error: --n0: required",
                 "error: --L: required"});
  ExpectRefused("simulate --case T01 --h0 3 -o " + Out(), {"error: --case: give either --case"});
  ExpectRefused("simulate --case T99 -o " + Out(), {"T99"});
  ExpectRefused("simulate --case T01 --stiffness-rule soft --threads -1 -o " + Out(),
                {"error: --stiffness-rule = 'soft'; must be series, mean or constant",
                 "error: --threads = '-1'; must be an integer in [0, 1024]"});
  ExpectRefused("simulate --case T01 -o " + (dir_ / "nowhere" / "run.h5").string(),
                {"does not exist"});
}

TEST_F(SimCli, TimeStepSafetyRange) {
  ExpectRefused("simulate --case T01 --time-step-safety 0 -o " + Out(),
                {"error: --time-step-safety = 0; must be in (0, 0.5]"});
  ExpectRefused("simulate --case T01 --time-step-safety 0.6 -o " + Out(),
                {"error: --time-step-safety = 0.6; must be in (0, 0.5]"});
  ExpectRefused("simulate --case T01 --time-step-safety fast -o " + Out(),
                {"error: --time-step-safety = 'fast': not a finite number"});
  // campaign checks it per case while planning, before anything runs.
  const Result r = Run("campaign " + data::DefaultCampaignPath().string() +
                       " --cases C23 --um 160 --time-step-safety 0.7 -o " + (dir_ / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: case C23: --time-step-safety = 0.7; must be in (0, 0.5]"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(SimCli, WidthFactorRange) {
  ExpectRefused("simulate --case T01 --width-factor 2.5 -o " + Out(),
                {"error: --width-factor = 2.5; must be in [3, 16] (channel width / D)"});
  ExpectRefused("simulate --case T01 --width-factor 17 -o " + Out(),
                {"error: --width-factor = 17; must be in [3, 16] (channel width / D)"});
  ExpectRefused("simulate --case T01 --width-factor nan -o " + Out(),
                {"error: --width-factor = 'nan': not a finite number"});
  const Result r = Run("campaign " + data::DefaultCampaignPath().string() +
                       " --cases C23 --um 160 --width-factor 1 -o " + (dir_ / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: case C23: --width-factor = 1; must be in [3, 16]"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(SimCli, ExportAndCampaignInputs) {
  ExpectRefused("export " + Out(), {"error: "});
  ExpectRefused("campaign " + (dir_ / "none.csv").string() + " -o " + (dir_ / "out").string(),
                {"error: "});
  std::ofstream(dir_ / "c.csv") << "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n"
                                   "X1,A,1,60,3,0.45,4,\n"
                                   "X2,A,1,60,0,0.45,4,\n";
  const Result r = Run("campaign " + (dir_ / "c.csv").string() + " --cases X1,X2,X9 --jobs 0 -o " +
                       (dir_ / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("X9"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--jobs = '0'; must be auto or an integer in [1, 1024]"), std::string::npos) << r.err;
  const Result r2 = Run("campaign " + (dir_ / "c.csv").string() + " -o " + (dir_ / "out").string());
  EXPECT_EQ(r2.code, 2);
  EXPECT_NE(r2.err.find("error: case X2: L = 0; must be > 0"), std::string::npos) << r2.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(SimCli, CampaignMpiOptions) {
  std::ofstream(dir_ / "c.csv") << "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n"
                                   "X1,A,1,60,3,0.45,4,\n";
  const std::string base = "campaign " + (dir_ / "c.csv").string() + " -o " + (dir_ / "out").string();
  const Result jobs = Run(base + " --mpi --jobs 2");
  EXPECT_EQ(jobs.code, 2);
  EXPECT_EQ(jobs.err,
            "error: --jobs = '2'; must be 1 with --mpi (each rank runs one case at a time; start "
            "more ranks instead)\n");
#if !IMPACTFIT_TEST_HAVE_MPI
  const Result r = Run(base + " --mpi --jobs auto");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: --mpi: this impactfit was built without MPI"), std::string::npos) << r.err;
#endif
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

}  // namespace
}  // namespace impactfit::testing_cli
