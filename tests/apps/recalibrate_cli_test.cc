// `impactfit recalibrate` end to end on three cheap quick-preset cases (the
// short masses L = 7.5 m, outside the validity domain, kept with
// --include-outside): every output file, the report's sections, --resume
// reusing the runs, and bad input stopping before any run.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.h"

namespace impactfit::testing_cli {
namespace {

class Recalibrate : public CliFixture {};

TEST_F(Recalibrate, RunsTheChainWritesEveryFileAndResumes) {
  const fs::path out = dir_ / "recal";
  const std::string args = "recalibrate --cases C65,C72,C75 --include-outside --bootstrap 20 -o " +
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
}

TEST_F(Recalibrate, BadInputStopsBeforeAnyRun) {
  const fs::path out = dir_ / "recal";
  for (const std::string bad :
       {"--bootstrap -3", "--bootstrap 2.5", "--jobs 0", "--cases NOPE", "--preset fast"}) {
    const Result r = Run("recalibrate " + bad + " -o " + out.string());
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("error: "), std::string::npos) << bad;
    if (bad == "--jobs 0") {
      EXPECT_NE(r.err.find("--jobs = 0: must be auto or a whole number in [1, 1024]"), std::string::npos) << r.err;
    }
    EXPECT_FALSE(fs::exists(out / "runs")) << bad;
    EXPECT_FALSE(fs::exists(out / "report.md")) << bad;
  }
}

}  // namespace
}  // namespace impactfit::testing_cli
