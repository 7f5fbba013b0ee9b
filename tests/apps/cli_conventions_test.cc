// Command-line conventions of the `impactfit` binary: a bare call prints the
// usage and exits 2; an unknown command is named, with the near miss; --help
// names units; progress is rewritten in place only on a terminal; --quiet
// means the same on every command.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

// Lines of `err` that are neither warnings nor empty.
std::string NotWarnings(const std::string& err) {
  std::string other;
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line.rfind("warning: ", 0) != 0) other += line + "\n";
  return other;
}

TEST_F(CliConventions, QuietPrintsOnlyWhatAnOptionAsksFor) {
  // Every command takes -q/--quiet.
  for (const char* command : {"predict", "check", "ingest", "fit", "synthesize", "extract",
                              "validate", "simulate", "export", "campaign", "wave-speed",
                              "recalibrate", "bundle", "design"}) {
    const Result help = Run(std::string(command) + " --help");
    EXPECT_NE(help.out.find("-q,--quiet"), std::string::npos) << command << "\n" << help.out;
  }
  const auto P = [this](const std::string& name) { return (dir_ / name).string(); };
  const std::string run = "--h0 2 --alpha0 90 --u0 4 --n0 0.45 --L 4 --preset quick --t-end 0.3 "
                          "--threads 1";
  {
    std::ofstream csv(dir_ / "m.csv");
    csv << "t_s,force_kN_per_m\n";
    for (int k = 0; k <= 200; ++k) csv << k * 0.01 << "," << (k < 20 ? 50.0 * k : 400.0) << "\n";
    std::ofstream(dir_ / "c3.csv") << "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n"
                                      "X01,A,2,90,4,0.45,4,\nX02,A,2,60,4,0.45,4,\n"
                                      "X03,A,2,75,4,0.45,5,\n";
  }
  // Each command as it runs without --quiet (text on stdout) and with it
  // (nothing, the same exit code and files); a command that writes a file
  // writes it under a new name the second time.
  struct Case {
    std::string args;  // "@" is replaced by "" and "-q" in turn
    std::string output;  // a file or folder the command writes ("" none); "@" as above
    int code = 0;
  };
  const std::vector<Case> cases = {
      {"synthesize -o " + P("f@.csv"), P("f@.csv")},
      {"fit " + P("f.csv") + " -o " + P("c@.json"), P("c@.json")},
      {"design --coeffs " + P("c.json") + " --features " + P("f.csv") + " --count 3 --pool 200 -o " +
           P("next@.csv"),
       P("next@.csv")},
      {"predict --case T01 -o " + P("p@.csv"), P("p@.csv")},
      {"predict --case T01", ""},
      {"check --case T01", ""},
      {"check --h0 3 --alpha0 60 --u0 30 --n0 0.45", "", 3},
      {"ingest " + P("m.csv") + " --h0 3 --alpha0 60 --u0 8 --n0 0.45 --L 60 -o " + P("m@.h5"),
       P("m@.h5")},
      {"simulate " + run + " -o " + P("s@.h5"), P("s@.h5")},
      {"extract " + P("s.h5") + " -o " + P("x@.csv"), P("x@.csv")},
      {"validate " + P("s.h5") + " -o " + P("v@.json"), P("v@.json")},
      {"export " + P("s.h5") + " -o " + P("e@.csv"), P("e@.csv")},
      {"campaign " + P("c3.csv") + " --preset quick --t-end 0.3 --um 150 --jobs 1 --threads 1 -o " +
           P("runs@"),
       P("runs@/index.csv")},
      {"bundle " + P("runs") + " -o " + P("b@"), P("b@/X01.h5")},
      {"recalibrate --campaign " + P("c3.csv") +
           " --preset quick --t-end 0.3 --um 150 --bootstrap 0 --jobs 1 --threads 1 -o " + P("r@"),
       P("r@/report.md")},
      {"wave-speed --n0 0.45 --D 0.1 --h0 1 --L 5 --threads 1", ""},
  };
  const auto With = [](std::string s, const std::string& what) {
    for (std::size_t at; (at = s.find('@')) != std::string::npos;) s.replace(at, 1, what);
    return s;
  };
  for (const Case& c : cases) {
    const Result loud = Run(With(c.args, ""));
    ASSERT_EQ(loud.code, c.code) << c.args << "\n" << loud.out << loud.err;
    EXPECT_FALSE(loud.out.empty()) << c.args;  // the text --quiet drops
    const Result quiet = Run(With(c.args, "-q") + " --quiet");
    EXPECT_EQ(quiet.code, c.code) << c.args << "\n" << quiet.err;
    EXPECT_TRUE(quiet.out.empty()) << c.args << "\n" << quiet.out;
    EXPECT_EQ(NotWarnings(quiet.err), "") << c.args;
    if (!c.output.empty()) {
      EXPECT_TRUE(fs::exists(With(c.output, ""))) << c.args;
      EXPECT_TRUE(fs::exists(With(c.output, "-q"))) << c.args;
    }
  }
  // What an option asks for still prints: JSON, the curve on -o -, the plan.
  for (const std::string& args :
       {std::string("predict --case T01 --json"), std::string("check --case T01 --json"),
        "simulate " + run + " --json -o " + P("j.h5")}) {
    const Result r = Run(args + " --quiet");
    ASSERT_EQ(r.code, 0) << args << r.err;
    EXPECT_TRUE(nlohmann::json::accept(r.out)) << args << "\n" << r.out;
    EXPECT_EQ(NotWarnings(r.err), "") << args;
  }
  const Result curve = Run("predict --case T01 -o - --quiet");
  EXPECT_EQ(curve.out.rfind("t_s,force_kN_per_m", 0), 0u) << curve.out.substr(0, 200);
  const Result plan = Run("campaign " + P("c3.csv") + " --plan --quiet");
  EXPECT_NE(plan.out.find("X02"), std::string::npos) << plan.out;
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
  EXPECT_NE(both.err.find("error: --bootstrap-seed excludes --seed"), std::string::npos) << both.err;
  EXPECT_FALSE(fs::exists(dir_ / "c.json"));
  // fit --cross-validate: now --cross-validation, as in recalibrate.
  const Result cv = Run("fit " + f + " --cross-validate -o " + (dir_ / "d.json").string());
  EXPECT_NE(cv.err.find("warning: fit --cross-validate is deprecated: use --cross-validation"),
            std::string::npos)
      << cv.err;
  EXPECT_NE(cv.err.find("--cross-validation"), std::string::npos) << cv.err;
  // synthesize --seed is the noise seed: now --noise-seed.
  const std::string g = (dir_ / "g.csv").string(), h = (dir_ / "h.csv").string();
  ASSERT_EQ(Run("synthesize --noise-seed 3 -o " + g).code, 0);
  const Result noise = Run("synthesize --seed 3 -o " + h);
  ASSERT_EQ(noise.code, 0) << noise.err;
  EXPECT_NE(noise.err.find("warning: synthesize --seed is deprecated: use --noise-seed"),
            std::string::npos)
      << noise.err;
  EXPECT_EQ(Slurp(g), Slurp(h));
  EXPECT_NE(Slurp(g), Slurp(f));  // another seed, other noise
  // design --seed is the candidate pool's seed: now --pool-seed.
  const std::string coeffs = (dir_ / "k.json").string();
  ASSERT_EQ(Run("fit " + f + " -o " + coeffs).code, 0);
  const std::string design = "design --coeffs " + coeffs + " --features " + f + " --count 3 --pool 200";
  const std::string n1 = (dir_ / "n1.csv").string(), n2 = (dir_ / "n2.csv").string();
  ASSERT_EQ(Run(design + " --pool-seed 4 -o " + n1).code, 0);
  const Result pool = Run(design + " --seed 4 -o " + n2);
  ASSERT_EQ(pool.code, 0) << pool.err;
  EXPECT_NE(pool.err.find("warning: design --seed is deprecated: use --pool-seed"), std::string::npos)
      << pool.err;
  EXPECT_EQ(Slurp(n1).substr(Slurp(n1).find("\nid,")), Slurp(n2).substr(Slurp(n2).find("\nid,")));
  // The old spellings are listed apart in --help.
  EXPECT_NE(Run("design --help").out.find("Deprecated"), std::string::npos);
  // recalibrate takes both spellings of its flag.
  EXPECT_NE(Run("recalibrate --help").out.find("--cross-validation"), std::string::npos);
}

}  // namespace
}  // namespace impactfit::testing_cli
