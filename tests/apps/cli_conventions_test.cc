// Command-line conventions of the `impactfit` binary: a bare call prints the
// usage and exits 2; an unknown command is named, with the near miss; --help
// names units; progress is rewritten in place only on a terminal.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "cli_fixture.h"
#include "impactfit/data/paths.h"

namespace impactfit::testing_cli {
namespace {

class CliConventions : public CliFixture {};

TEST_F(CliConventions, BareCallPrintsUsageAndExits2) {
  const Result r = Run("");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("Usage"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("predict"), std::string::npos) << r.err;
}

TEST_F(CliConventions, UnknownCommandIsNamedWithTheNearMiss) {
  Result r = Run("predcit --case T01");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: unknown command 'predcit'; did you mean 'predict'?"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  r = Run("recalibrat");
  EXPECT_NE(r.err.find("did you mean 'recalibrate'?"), std::string::npos) << r.err;
  r = Run("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: unknown command 'frobnicate' (commands: predict, check"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
  // Known commands and options are untouched.
  EXPECT_EQ(Run("--version").code, 0);
  EXPECT_EQ(Run("check --case T01 --D 0.2").code, 0);
}

TEST_F(CliConventions, HelpShowsUnitsOfNumericOptions) {
  // The case inputs (predict, check) and the run options (simulate, campaign,
  // recalibrate) name their unit instead of TEXT.
  Result r = Run("predict --help");
  EXPECT_EQ(r.code, 0);
  for (const char* shown : {"--h0 M ", "--alpha0 DEG ", "--u0 M/S ", "--n0 X ", "--rho-s KG/M3 "})
    EXPECT_NE(r.out.find(shown), std::string::npos) << shown << "\n" << r.out;
  r = Run("simulate --help");
  EXPECT_EQ(r.code, 0);
  for (const char* shown : {"--t-end S ", "--threads N ", "--um M/S ", "--D M "})
    EXPECT_NE(r.out.find(shown), std::string::npos) << shown << "\n" << r.out;
  EXPECT_EQ(r.out.find("--t-end TEXT"), std::string::npos) << r.out;
}

TEST_F(CliConventions, ProgressIsLinesWhenStderrIsNotATerminal) {
  // About 2 s: the progress (once a second) is written at least once on a
  // machine like the CI's. Not a terminal here (a file): no carriage return.
  const Result r = Run("wave-speed --n0 0.45 --D 0.1 --h0 1 --L 12 --threads 1 --json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  if (const std::size_t at = r.err.find("wave-speed: t = "); at != std::string::npos) {
    EXPECT_NE(r.err.find('\n', at), std::string::npos) << r.err;
  }
}

TEST_F(CliConventions, JsonOutputsCarrySchemaAndToolVersion) {
  for (const auto& [args, schema] :
       {std::pair<std::string, std::string>{"predict --case T01 --json", "impactfit.predict"},
        {"check --case T01 --json", "impactfit.check"}}) {
    const Result r = Run(args);
    ASSERT_EQ(r.code, 0) << args << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("schema"), schema) << args;
    EXPECT_EQ(j.at("schema_version"), 1) << args;
    EXPECT_FALSE(j.at("tool_version").get<std::string>().empty()) << args;
  }
}

TEST_F(CliConventions, CheckJsonSaysWhatTheTextAndExitCodeSay) {
  // Explicit inputs without L and D: those conditions cannot be checked;
  // every other one passes. Exit 0, the text "inside for every condition
  // checked", the JSON inside = true with the verdict saying so.
  const std::string partial = "check --h0 2.5 --alpha0 60 --u0 6 --n0 0.45";
  const Result text = Run(partial);
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("inside for every condition checked"), std::string::npos) << text.out;
  const Result json = Run(partial + " --json");
  ASSERT_EQ(json.code, 0) << json.err;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_TRUE(j.at("inside").get<bool>());
  EXPECT_EQ(j.at("verdict"), "inside_where_checked");
  EXPECT_TRUE(j.at("any_unknown").get<bool>());
  // Outside: exit 3, inside = false, verdict outside.
  const Result out = Run("check --h0 2.5 --alpha0 30 --u0 6 --n0 0.45 --json");
  EXPECT_EQ(out.code, 3);
  const auto o = nlohmann::json::parse(out.out);
  EXPECT_FALSE(o.at("inside").get<bool>());
  EXPECT_EQ(o.at("verdict"), "outside");
  // Fully inside (D given, so D/h0 is checked too): verdict inside.
  const Result full = Run("check --case T01 --D 0.1 --json");
  EXPECT_EQ(nlohmann::json::parse(full.out).at("verdict"), "inside");
}

TEST_F(CliConventions, CampaignProgressLinesGiveAnOverallEta) {
  const Result r = Run("campaign " + data::DefaultCampaignPath().string() +
                       " --cases C65,C72,C75 --preset quick --t-end 0.2 --um 150 --jobs 1 "
                       "--threads 1 -o " + (dir_ / "runs").string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  for (const char* first : {"[1/3] ", "[2/3] "}) {
    const auto at = r.out.find(first);
    ASSERT_NE(at, std::string::npos) << r.out;
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_NE(line.find("; ETA "), std::string::npos) << line;
  }
  const auto last = r.out.find("[3/3] ");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(r.out.substr(last, r.out.find('\n', last) - last).find("ETA"), std::string::npos);
}

TEST_F(CliConventions, RenamedOptionsKeepTheirOldSpellingWithAWarning) {
  const std::string f = (dir_ / "f.csv").string();
  ASSERT_EQ(Run("synthesize -o " + f).code, 0);
  // fit --seed is the bootstrap seed: now --bootstrap-seed, as in recalibrate.
  const std::string a = (dir_ / "a.json").string(), b = (dir_ / "b.json").string();
  const Result now = Run("fit " + f + " --laws a1 --bootstrap 20 --bootstrap-seed 7 -o " + a);
  ASSERT_EQ(now.code, 0) << now.err;
  EXPECT_EQ(now.err.find("deprecated"), std::string::npos) << now.err;
  const Result old = Run("fit " + f + " --laws a1 --bootstrap 20 --seed 7 -o " + b);
  ASSERT_EQ(old.code, 0) << old.err;
  EXPECT_NE(old.err.find("warning: fit --seed is deprecated: use --bootstrap-seed"), std::string::npos)
      << old.err;
  EXPECT_EQ(Slurp(a), Slurp(b));  // the same seed, the same bootstrap
  const Result both = Run("fit " + f + " --seed 7 --bootstrap-seed 7 -o " + (dir_ / "c.json").string());
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("give one"), std::string::npos) << both.err;
  // fit --cross-validate: now --cross-validation, as in recalibrate.
  const Result cv = Run("fit " + f + " --cross-validate -o " + (dir_ / "d.json").string());
  EXPECT_NE(cv.err.find("warning: fit --cross-validate is deprecated: use --cross-validation"),
            std::string::npos)
      << cv.err;
  EXPECT_NE(cv.err.find("--cross-validation"), std::string::npos) << cv.err;
  // recalibrate takes both spellings of its flag.
  EXPECT_NE(Run("recalibrate --help").out.find("--cross-validation"), std::string::npos);
}

}  // namespace
}  // namespace impactfit::testing_cli
