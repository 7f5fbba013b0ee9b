// End-to-end tests of the `impactfit` binary: exit codes, one-line errors,
// JSON keys of the public contract (README, "Command line"), no partial output files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_fixture.h"
#include "impactfit/data/paths.h"

namespace {
namespace fs = std::filesystem;

using impactfit::testing_cli::CliFixture;
using impactfit::testing_cli::Result;

class Cli : public CliFixture {
 protected:
  // Every line of stderr is "error: ...", and there is at least one.
  static void ExpectErrorLines(const Result& r, const std::string& fragment) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    std::istringstream lines(r.err);
    for (std::string line; std::getline(lines, line);) EXPECT_EQ(line.rfind("error: ", 0), 0u);
  }
};

TEST_F(Cli, PredictJsonHasTheContractKeys) {
  const Result r = Run("predict --case T01 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"Fr0", "t_bar_s", "T_s", "t_p_s", "f_p_kN_per_m", "f_res_kN_per_m",
                          "h_res_m", "impulse_kNs_per_m", "validity"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["Fr0"].get<double>(), 1.474670, 1e-6);
  EXPECT_NEAR(j["f_res_kN_per_m"].get<double>(), 345.812, 1e-3);
  EXPECT_NEAR(j["t_p_first_s"].get<double>(), 0.0907162, 1e-7);
  EXPECT_GE(j["f_p_kN_per_m"].get<double>(), j["f_res_kN_per_m"].get<double>());
  EXPECT_TRUE(j["validity"]["conditions"].is_array());
}

TEST_F(Cli, PredictWritesCsvAtomically) {
  const fs::path csv = dir_ / "t01.csv";
  const Result r = Run("predict --h0 3 --alpha0 60 --u0 8 --n0 0.45 --t-end 1 --dt 0.01 -o " +
                       csv.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  // The force first (the columns every reader relies on), then the design
  // channels.
  EXPECT_EQ(header,
            "t_s,force_kN_per_m,contact_height_m,resultant_height_m,overturning_moment_kNm_per_m");
  int rows = 0;
  for (std::string line; std::getline(in, line);) {
    ++rows;
    double t, f, h, y, m;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &t, &f, &h, &y, &m), 5) << line;
    if (f > 0) {
      // Uniform (inertial) and linear (residual) pressures over h: the
      // resultant lies between h/3 and h/2, and M = f y.
      EXPECT_GE(y, h / 3 - 1e-9) << line;
      EXPECT_LE(y, h / 2 + 1e-9) << line;
      EXPECT_NEAR(m, f * y, 1e-9 * std::abs(m) + 1e-12) << line;
    }
  }
  EXPECT_EQ(rows, 101);  // t = 0, 0.01, ..., 1
  // Only the CSV is left (no temporary files).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.path().filename() != "t01.csv";
  EXPECT_EQ(files, 0);
}

TEST_F(Cli, BadInputsGiveOneLineErrorsAndExit2) {
  ExpectErrorLines(Run("predict --h0 -1 --alpha0 60 --u0 8 --n0 0.45"), "h0 = -1");
  ExpectErrorLines(Run("predict --h0 0 --alpha0 60 --u0 8 --n0 0.45"), "h0 = 0");
  ExpectErrorLines(Run("predict --h0 3 --alpha0 0 --u0 8 --n0 0.45"), "alpha0 = 0");
  ExpectErrorLines(Run("predict --h0 3 --alpha0 91 --u0 8 --n0 0.45"),
                   "alpha0 = 91; must be in (0, 90]");
  ExpectErrorLines(Run("predict --h0 3 --alpha0 60 --u0 -2 --n0 0.45"), "u0 = -2");
  ExpectErrorLines(Run("predict --h0 3 --alpha0 60 --u0 8 --n0 1"), "n0 = 1; must be in (0, 1)");
  ExpectErrorLines(Run("predict --h0 abc --alpha0 60 --u0 8 --n0 0.45"),
                   "--h0 = 'abc': not a finite number");
  ExpectErrorLines(Run("predict --h0 nan --alpha0 60 --u0 8 --n0 0.45"), "--h0 = 'nan'");
  ExpectErrorLines(Run("predict --h0 3 --alpha0 60 --u0 8"), "--n0: required");
  ExpectErrorLines(Run("predict --case T01 --bogus 1"), "bogus");
  ExpectErrorLines(Run("predict --case T01 --coeffs " + (dir_ / "none.json").string()),
                   "cannot open coefficient file");
  ExpectErrorLines(Run("predict --h0 3 --alpha0 20 --u0 1 --n0 0.45"), "Fr0^2 + a1");
  // Every violation is reported, not only the first.
  const Result many = Run("predict --h0 -1 --alpha0 100 --u0 abc --n0 0.45");
  ExpectErrorLines(many, "--u0 = 'abc'");
  EXPECT_NE(many.err.find("h0 = -1"), std::string::npos);
  EXPECT_NE(many.err.find("alpha0 = 100"), std::string::npos);
}

TEST_F(Cli, FailedPredictLeavesNoOutputFile) {
  const fs::path csv = dir_ / "bad.csv";
  const Result r = Run("predict --h0 3 --alpha0 20 --u0 1 --n0 0.45 -o " + csv.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(csv));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 0);
}

// The per-t_bar contact height is undefined at alpha0 = 90 (t_bar = 0):
// exit 2, one error line naming alpha0 and its range, nothing written.
TEST_F(Cli, PredictContactHeightTBar) {
  const Result ok = Run("predict --case T01 --contact-height tbar --json");
  ASSERT_EQ(ok.code, 0) << ok.err;
  // The published file states no form (it reads as exponential): no warning.
  EXPECT_EQ(ok.err, "");
  const auto j = nlohmann::json::parse(ok.out);
  EXPECT_EQ(j["contact_height_shape"].get<std::string>().rfind("tbar", 0), 0u);
  const fs::path csv = dir_ / "t90.csv";
  const Result r =
      Run("predict --h0 3 --alpha0 90 --u0 8 --n0 0.45 --contact-height tbar -o " + csv.string());
  ExpectErrorLines(r, "alpha0 = 90; must be in (0, 90) deg for the contact height tbar");
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(csv));
  EXPECT_EQ(FileCount(), 0u);
  // The default form is defined there.
  EXPECT_EQ(Run("predict --h0 3 --alpha0 90 --u0 8 --n0 0.45").code, 0);
  ExpectErrorLines(Run("predict --case T01 --contact-height per_tbar"), "--contact-height");
  // check lists the condition for the form.
  const Result c = Run("check --h0 3 --alpha0 90 --u0 8 --n0 0.45 --contact-height tbar --json");
  EXPECT_EQ(c.code, 3) << c.out << c.err;
}

// A coefficient file's contact_height_shape is used unless --contact-height
// says otherwise; the option wins, with a warning when they differ.
TEST_F(Cli, PredictUsesTheFilesContactHeight) {
  std::ifstream in(impactfit::data::PublishedCoefficientsPath());
  auto doc = nlohmann::json::parse(in);
  doc["contact_height_shape"] = "tbar";
  const fs::path coeffs = dir_ / "tbar.json";
  std::ofstream(coeffs) << doc.dump();
  const Result file = Run("predict --case T01 --json --coeffs " + coeffs.string());
  ASSERT_EQ(file.code, 0) << file.err;
  EXPECT_EQ(file.err, "");
  const auto jf = nlohmann::json::parse(file.out);
  EXPECT_EQ(jf["contact_height_shape"].get<std::string>().rfind("tbar", 0), 0u);
  const Result opt = Run("predict --case T01 --json --contact-height tbar");
  ASSERT_EQ(opt.code, 0) << opt.err;
  EXPECT_EQ(nlohmann::json::parse(opt.out)["f_p_kN_per_m"], jf["f_p_kN_per_m"]);
  const Result over =
      Run("predict --case T01 --json --contact-height exponential --coeffs " + coeffs.string());
  ASSERT_EQ(over.code, 0) << over.err;
  EXPECT_NE(over.err.find("warning: --contact-height exponential differs from"), std::string::npos)
      << over.err;
  EXPECT_NE(over.err.find("contact_height_shape tbar"), std::string::npos) << over.err;
  EXPECT_EQ(nlohmann::json::parse(over.out)["contact_height_shape"].get<std::string>().rfind(
                "exponential", 0),
            0u);
  ExpectErrorLines(Run("predict --h0 3 --alpha0 90 --u0 8 --n0 0.45 --coeffs " + coeffs.string()),
                   "alpha0 = 90; must be in (0, 90) deg");
}

TEST_F(Cli, CheckExitCodes) {
  EXPECT_EQ(Run("check --case T01 --D 0.2").code, 0);
  const Result outside = Run("check --h0 1 --alpha0 60 --u0 12 --n0 0.45 --L 60");  // Fr0 3.8
  EXPECT_EQ(outside.code, 3);
  EXPECT_NE(outside.out.find("OUTSIDE"), std::string::npos);
  const Result j = Run("check --h0 1 --alpha0 60 --u0 12 --n0 0.45 --L 60 --json");
  EXPECT_EQ(j.code, 3);
  EXPECT_TRUE(nlohmann::json::parse(j.out)["any_fail"].get<bool>());
  ExpectErrorLines(Run("check --h0 3 --alpha0 95 --u0 8 --n0 0.45"), "alpha0 = 95");
}

TEST_F(Cli, UsageErrors) {
  EXPECT_EQ(Run("").code, 2);
  EXPECT_EQ(Run("frobnicate").code, 2);
  EXPECT_EQ(Run("--help").code, 0);
  EXPECT_EQ(Run("predict --help").code, 0);
}

}  // namespace

namespace {

TEST_F(Cli, SynthesizeFitPredictChain) {
  const std::string features = (dir_ / "syn.csv").string();
  const std::string coeffs = (dir_ / "fitted.json").string();
  ASSERT_EQ(Run("synthesize -o " + features + " --noise-seed 5").code, 0);
  const Result fit = Run("fit " + features + " --bootstrap 20 --include-outside -o " + coeffs);
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_NE(fit.out.find("a2_quad"), std::string::npos);
  std::ifstream in(coeffs);
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["coefficients"].size(), 18u);
  for (const auto& c : j["coefficients"]) {
    for (const char* key : {"name", "law", "published", "value", "std_error", "ci95", "cases",
                            "identifiable"})
      EXPECT_TRUE(c.contains(key)) << key;
    EXPECT_TRUE(c["identifiable"].get<bool>());
    EXPECT_EQ(c["cases"].get<int>() > 0, true);
    // Synthetic data from the published laws: the fit lands within 5 standard
    // errors of the published value (a loose check of the chain's wiring; the
    // statistical recovery is tested in tests/fit).
    const double value = c["value"].get<double>(), se = c["std_error"].get<double>();
    EXPECT_LT(std::abs(value - c["published"].get<double>()), 5 * se) << c["name"];
  }
  const Result p = Run("predict --case T01 --json --coeffs " + coeffs);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_NEAR(nlohmann::json::parse(p.out)["f_res_kN_per_m"].get<double>(), 345.8, 20.0);
}

// fit --contact-height tbar writes the form into the coefficient file, and
// predict then uses it without being told.
TEST_F(Cli, FitWritesItsContactHeight) {
  const std::string features = (dir_ / "syn.csv").string();
  const std::string coeffs = (dir_ / "fitted.json").string();
  ASSERT_EQ(Run("synthesize -o " + features + " --noise-seed 5").code, 0);
  const Result fit = Run("fit " + features + " --include-outside --contact-height tbar -o " + coeffs);
  ASSERT_EQ(fit.code, 0) << fit.err;
  {
    std::ifstream in(coeffs);
    EXPECT_EQ(nlohmann::json::parse(in)["contact_height_shape"], "tbar");
  }
  const Result p = Run("predict --case T01 --json --coeffs " + coeffs);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(nlohmann::json::parse(p.out)["contact_height_shape"].get<std::string>().rfind("tbar", 0),
            0u);
  const std::string plain = (dir_ / "plain.json").string();
  ASSERT_EQ(Run("fit " + features + " --include-outside -o " + plain).code, 0);
  std::ifstream in(plain);
  EXPECT_EQ(nlohmann::json::parse(in)["contact_height_shape"], "exponential");
  ExpectErrorLines(Run("fit " + features + " --contact-height hyperbolic"), "--contact-height");
}

TEST_F(Cli, SingleInclinationDesignCannotIdentifyA2) {
  const std::string features = (dir_ / "syn.csv").string();
  const std::string coeffs = (dir_ / "b.json").string();
  ASSERT_EQ(Run("synthesize -o " + features + " --cases T01,T08,T09,T10,T11,T12").code, 0);
  const Result fit = Run("fit " + features + " --laws b --include-outside -o " + coeffs);
  std::ifstream in(coeffs);
  const auto j = nlohmann::json::parse(in);
  int not_identifiable = 0;
  for (const auto& c : j["coefficients"]) {
    const std::string name = c["name"];
    if (name.rfind("a2_", 0) == 0) {
      EXPECT_FALSE(c["identifiable"].get<bool>()) << name;
      EXPECT_TRUE(c["value"].is_null()) << name;
      EXPECT_FALSE(c.value("reason", std::string()).empty()) << name;
      ++not_identifiable;
    }
  }
  EXPECT_EQ(not_identifiable, 3);
  EXPECT_NE(fit.out.find("not identifiable"), std::string::npos) << fit.out;
  // predict uses the published value for each coefficient without one, and
  // says so on stderr, one line each; the curve equals the published one.
  const Result p = Run("predict --case T01 --json --coeffs " + coeffs);
  EXPECT_EQ(p.code, 0) << p.err;
  for (const char* name : {"a2_quad", "a2_lin", "a2_const"})
    EXPECT_NE(p.err.find(std::string("warning: ") + coeffs + ": " + name + " has no fitted value"),
              std::string::npos)
        << p.err;
  const Result pub = Run("predict --case T01 --json");
  ASSERT_EQ(pub.code, 0);
  const auto jp = nlohmann::json::parse(p.out), jq = nlohmann::json::parse(pub.out);
  // b_decay was fitted (degree-reduced a2): only the a2 terms fall back.
  EXPECT_GT(jp["b"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(jp["Fr0"].get<double>(), jq["Fr0"].get<double>());
}

TEST_F(Cli, IngestWritesDatasetAndRejectsBadInput) {
  const fs::path csv = dir_ / "rec.csv";
  {
    std::ofstream out(csv);
    out << "# load cell\nt_ms,force_N\n";
    for (int i = 0; i < 400; ++i) out << i << ',' << (i < 100 ? 2.0 : 500.0 + i) << '\n';
  }
  const fs::path h5 = dir_ / "rec.h5";
  const std::string inputs = " --h0 0.1 --u0 2 --alpha0 60 --n0 0.45 --width 0.2 -o ";
  const Result ok = Run("ingest " + csv.string() + inputs + h5.string());
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(h5));
  const fs::path bad = dir_ / "bad.h5";
  ExpectErrorLines(Run("ingest " + csv.string() + inputs + bad.string() + " --force-col forse"),
                   "no column \"forse\"");
  ExpectErrorLines(Run("ingest " + csv.string() +
                       " --h0 0.1 --u0 2 --alpha0 60 --width -1 -o " + bad.string()),
                   "missing n0");
  ExpectErrorLines(Run("ingest " + csv.string() + inputs + bad.string() + " --force-unit lbf"),
                   "lbf");
  EXPECT_FALSE(fs::exists(bad));
}

}  // namespace

namespace {

// predict -> CSV -> ingest -> validate: a record that is the loading function
// itself validates with (near) zero errors; its validity flags are reported.
TEST_F(Cli, ValidateOnTheFunctionsOwnCurve) {
  const std::string csv = (dir_ / "curve.csv").string(), h5 = (dir_ / "curve.h5").string();
  const std::string json = (dir_ / "val.json").string();
  ASSERT_EQ(Run("predict --h0 3 --alpha0 60 --u0 8 --n0 0.45 --t-end 6 -o " + csv).code, 0);
  const Result ing =
      Run("ingest " + csv + " --h0 3 --alpha0 60 --u0 8 --n0 0.45 --L 60 --source field -o " + h5);
  ASSERT_EQ(ing.code, 0) << ing.err;
  const Result val = Run("validate " + h5 + " -o " + json);
  ASSERT_EQ(val.code, 0) << val.err;
  std::ifstream in(json);
  const auto j = nlohmann::json::parse(in)["datasets"].at(0);
  EXPECT_LT(j["nrmse"].get<double>(), 1e-6);
  EXPECT_NEAR(j["peak_error"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(j["impulse_error"].get<double>(), 0.0, 1e-6);
  // The measured residual is the mean over the last part of the record,
  // where the curve is within 1e-3 of f_res.
  EXPECT_NEAR(j["residual_error"].get<double>(), 0.0, 5e-3);
  EXPECT_FALSE(j["validity"]["any_fail"].get<bool>());
  const Result bad = Run("validate " + (dir_ / "none.h5").string());
  ExpectErrorLines(bad, "no such file");
}

}  // namespace

namespace {

// fit --cross-validation on ingested records of the loading function itself
// (no h(t) channel: only the laws the records inform are fitted, here ur).
TEST_F(Cli, FitCrossValidateOnIngestedRecords) {
  std::string inputs;
  int k = 0;
  for (const char* u0 : {"4", "6", "8", "10", "12"}) {
    const std::string csv = (dir_ / ("c" + std::to_string(k) + ".csv")).string();
    const std::string h5 = (dir_ / ("c" + std::to_string(k) + ".h5")).string();
    ++k;
    ASSERT_EQ(Run(std::string("predict --h0 3 --alpha0 60 --n0 0.45 --t-end 4 --u0 ") + u0 +
                  " -o " + csv)
                  .code,
              0);
    ASSERT_EQ(Run("ingest " + csv + " --h0 3 --alpha0 60 --n0 0.45 --L 60 --u0 " + u0 +
                  " -o " + h5)
                  .code,
              0);
    inputs += " " + h5;
  }
  const Result r = Run("fit" + inputs + " --laws ur --cross-validation");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("leave-one-case-out"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mean over 5 cases"), std::string::npos) << r.out;
  // The joint fit runs from the staged values and reports its error change;
  // without h(t) the 18 coefficients are not jointly identifiable, and it says so.
  const Result g = Run("fit" + inputs + " --laws ur --global");
  EXPECT_EQ(g.code, 0) << g.err;
  EXPECT_NE(g.out.find("global fit of all coefficients"), std::string::npos) << g.out;
  EXPECT_NE(g.out.find("RMS case NRMSE"), std::string::npos) << g.out;
  const Result bad = Run("fit " + (dir_ / "c0.csv").string() + " --cross-validation");
  EXPECT_EQ(bad.code, 2);
}

}  // namespace
