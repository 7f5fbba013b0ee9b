// `impactfit recalibrate` end to end on three cheap quick-preset cases (the
// short masses L = 7.5 m, outside the validity domain, kept with
// --include-outside): every output file, the report's sections, --resume
// reusing the runs, and bad input stopping before any run.
#include <gtest/gtest.h>

#include <cstdlib>

#include <nlohmann/json.hpp>

#include "cli_fixture.h"

namespace impactfit::testing_cli {
namespace {

class Recalibrate : public CliFixture {};

TEST_F(Recalibrate, RunsTheChainWritesEveryFileAndResumes) {
  const fs::path out = dir_ / "recal";
  const std::string args =
      "recalibrate --preset quick --cases C65,C72,C75 --include-outside --bootstrap 20 -o " +
      out.string();
  const Result r = Run(args);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  for (const char* f : {"runs/C65.h5", "runs/C72.h5", "runs/C75.h5", "runs/index.csv",
                        "features.csv", "coefficients.json", "cross_validation.csv", "report.md"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  for (const char* stage : {"1/4 campaign", "2/4 feature extraction", "3/4 law fits",
                            "4/4 cross-validation"})
    EXPECT_NE(r.out.find(stage), std::string::npos) << stage;
  const std::string report = Slurp(out / "report.md");
  for (const char* section : {"# ImpactFit recalibration report", "## Run time", "## Cases",
                              "## Coefficients: refitted against published", "### Per law",
                              "### Correlation matrices", "## Validation: leave-one-case-out",
                              "D/h0 <= 0.067 waived"})
    EXPECT_NE(report.find(section), std::string::npos) << section;
  // Three cases of one geometry cannot identify the alpha0 laws: said, not a number.
  EXPECT_NE(report.find("not identifiable"), std::string::npos);
  // Nor can three cases give the global fit a covariance: the staged fit is
  // the result, the report says why, and no second coefficient file exists.
  EXPECT_NE(report.find("Not the result: the global fit has no covariance"), std::string::npos)
      << report;
  EXPECT_FALSE(fs::exists(out / "coefficients_staged.json"));
  std::ifstream in(out / "coefficients.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["coefficients"].size(), 18u);
  ASSERT_EQ(j["laws"].size(), 7u);  // one summary per law, with its correlation matrix
  for (const auto& c : j["coefficients"])
    if (!c["identifiable"].get<bool>()) {
      EXPECT_TRUE(c["value"].is_null()) << c["name"];
    }
  // The refit is usable by predict.
  const Result p = Run("predict --case T01 --coeffs " + (out / "coefficients.json").string());
  EXPECT_EQ(p.code, 0) << p.err;

  const auto mtime = fs::last_write_time(out / "runs/C65.h5");
  const Result again = Run(args + " --resume");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("3 already complete, 0 to run"), std::string::npos) << again.out;
  EXPECT_EQ(fs::last_write_time(out / "runs/C65.h5"), mtime);
  // The reused runs' own cost is reported, not the zero of this run.
  EXPECT_NE(Slurp(out / "report.md").find("(3 of 3 runs)"), std::string::npos);
  // The quick preset's D/h0 waiver chose the cases; the refit's file keeps the bound.
  EXPECT_DOUBLE_EQ(j["validity"]["D_over_h0_max"].get<double>(), 0.067);
  EXPECT_FALSE(j["fitness"]["for_design"].get<bool>());
  EXPECT_NE(p.err.find("is not for design"), std::string::npos) << p.err;

  // Records mode: the runs bundled, then fitted without a campaign, and the
  // cheapest re-simulated with its own settings: bit for bit.
  const fs::path recs = dir_ / "recs";
  const Result b = Run("bundle " + (out / "runs").string() + " -o " + recs.string());
  ASSERT_EQ(b.code, 0) << b.out << b.err;
  EXPECT_NE(b.out.find("bundled 3 dataset(s)"), std::string::npos) << b.out;
  const fs::path out2 = dir_ / "from_records";
  const Result rr = Run("recalibrate --records " + recs.string() +
                        " --verify 1 --include-outside --bootstrap 0 -o " + out2.string());
  ASSERT_EQ(rr.code, 0) << rr.out << rr.err;
  const std::string rep = Slurp(out2 / "report.md");
  EXPECT_NE(rep.find("## Verdict"), std::string::npos);
  EXPECT_NE(rep.find("re-simulated (preset quick"), std::string::npos) << rep;
  EXPECT_NE(rep.find("bit for bit"), std::string::npos) << rep;
  // The figures, drawn with Debian's python3-matplotlib (setup.sh installs it).
  if (std::system("/usr/bin/python3 -c 'import matplotlib, numpy' 2>/dev/null") == 0) {
    for (const char* png : {"laws.png", "loo.png"}) {
      EXPECT_TRUE(fs::exists(out2 / png)) << png;
      EXPECT_GT(fs::file_size(out2 / png), 1000u) << png;
      EXPECT_NE(rep.find(std::string("](") + png + ")"), std::string::npos) << png;
    }
  }
  // The records carry their settings: a run option is refused.
  const Result bad = Run("recalibrate --records " + recs.string() + " --seed 3 -o " + (dir_ / "x").string());
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

TEST_F(Recalibrate, BadInputStopsBeforeAnyRun) {
  const fs::path out = dir_ / "recal";
  for (const std::string bad :
       {"--bootstrap -3", "--bootstrap 2.5", "--jobs 0", "--cases NOPE", "--preset fast",
        "--estimator best", "--decay-laws none", "--global --estimator staged"}) {
    const Result r = Run("recalibrate " + bad + " -o " + out.string());
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("error: "), std::string::npos) << bad;
    if (bad == "--jobs 0") {
      EXPECT_NE(r.err.find("--jobs = '0'; must be auto or an integer in [1, 1024]"), std::string::npos) << r.err;
    }
    EXPECT_FALSE(fs::exists(out / "runs")) << bad;
    EXPECT_FALSE(fs::exists(out / "report.md")) << bad;
  }
}

}  // namespace
}  // namespace impactfit::testing_cli
