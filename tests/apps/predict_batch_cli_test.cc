// End-to-end tests of `impactfit predict --batch`: every row holds the
// numbers a single `predict --json` gives for the same case (compared with
// the binary's own single-case output, no stored goldens), bad rows are
// refused with exit 2 and nothing written, a case for which the function is
// undefined is a row with a note, a campaign file is a valid case table, and
// the band's intervals bracket the values.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"
#include "impactfit/data/paths.h"

namespace {
namespace fs = std::filesystem;

using impactfit::testing_cli::CliFixture;
using impactfit::testing_cli::Result;
using Row = std::map<std::string, std::string>;

// The summary values `predict --json` and a batch row share (README,
// "impactfit predict").
const std::vector<std::string> kSummaryKeys = {
    "h0_m",          "alpha0_deg",     "u0_m_per_s", "n0",          "rho_kg_per_m3",
    "u_m_m_per_s",   "Fr0",            "t_bar_s",    "T_s",         "t_p_s",
    "f_p_kN_per_m",  "t_p_first_s",    "f_res_kN_per_m", "h_res_m", "h_res_star",
    "k_res_star",    "u_r_m_per_s",    "c_n",        "b",           "c1",
    "c2",            "impulse_kNs_per_m", "t_end_s", "dt_s"};
const std::vector<std::string> kBandKeys = {
    "band_level_percent",   "f_p_kN_per_m_lo",   "f_p_kN_per_m_hi", "impulse_kNs_per_m_lo",
    "impulse_kNs_per_m_hi", "f_res_kN_per_m_lo", "f_res_kN_per_m_hi"};

// Splits one CSV line; double-quoted fields may hold commas and "" quotes.
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

std::vector<Row> ParseTable(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::vector<Row> rows;
  if (!std::getline(in, line)) return rows;
  const auto header = SplitCsv(line);
  while (std::getline(in, line)) {
    const auto cells = SplitCsv(line);
    EXPECT_EQ(cells.size(), header.size()) << line;
    Row r;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) r[header[i]] = cells[i];
    rows.push_back(std::move(r));
  }
  return rows;
}

double Num(const Row& r, const std::string& key) {
  const auto it = r.find(key);
  EXPECT_NE(it, r.end()) << key;
  EXPECT_FALSE(it == r.end() || it->second.empty()) << key;
  return it == r.end() || it->second.empty() ? std::nan("") : std::stod(it->second);
}

class PredictBatch : public CliFixture {
 protected:
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  void WriteText(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
  }
  static std::string Published() { return impactfit::data::PublishedCoefficientsPath().string(); }
  // A copy of the published set with a change.
  std::string CoefficientsWith(const std::string& name,
                               const std::function<void(nlohmann::json&)>& change) const {
    std::ifstream in(Published());
    nlohmann::json doc = nlohmann::json::parse(in);
    change(doc);
    WriteText(name, doc.dump(2));
    return P(name);
  }
  std::vector<Row> RunTable(const std::string& args, Result* r = nullptr) {
    const Result res = Run("predict --batch " + args + " -o " + P("out.csv"));
    if (r) *r = res;
    EXPECT_EQ(res.code, 0) << res.err;
    return ParseTable(Slurp(dir_ / "out.csv"));
  }
  // The single-case `predict --json` of a row's inputs.
  nlohmann::json Single(const Row& row, const std::string& extra) {
    std::string args = "predict --json --h0 " + row.at("h0_m") + " --alpha0 " +
                       row.at("alpha0_deg") + " --u0 " + row.at("u0_m_per_s") + " --n0 " +
                       row.at("n0");
    if (!row.at("L_m").empty()) args += " --L " + row.at("L_m");
    if (!row.at("D_m").empty()) args += " --D " + row.at("D_m");
    const Result r = Run(args + " " + extra);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  }
  // Every value of the row equals the single prediction's, and the
  // validity columns say what its "validity" object says.
  static void ExpectRowIsSingle(const Row& row, const nlohmann::json& j, bool band) {
    for (const auto& k : kSummaryKeys) EXPECT_DOUBLE_EQ(Num(row, k), j.at(k).get<double>()) << k;
    if (band) {
      for (const auto& k : kBandKeys) EXPECT_DOUBLE_EQ(Num(row, k), j.at(k).get<double>()) << k;
      EXPECT_EQ(row.at("band_note"), j.at("band_note").get<std::string>());
    }
    const auto& v = j.at("validity");
    const std::string verdict = v.at("any_fail").get<bool>()      ? "outside"
                                : v.at("any_unknown").get<bool>() ? "inside_where_checked"
                                                                  : "inside";
    EXPECT_EQ(row.at("validity"), verdict);
    std::string failed, unknown;
    for (const auto& c : v.at("conditions")) {
      const std::string status = c.at("status");
      if (status == "pass") continue;
      std::string& list = status == "fail" ? failed : unknown;
      if (!list.empty()) list += "; ";
      list += c.at(status == "fail" ? "expression" : "name").get<std::string>();
    }
    EXPECT_EQ(row.at("validity_failed"), failed);
    EXPECT_EQ(row.at("validity_unknown"), unknown);
    EXPECT_EQ(row.at("note"), "");
  }
  static void ExpectErrorLines(const Result& r, const std::vector<std::string>& fragments) {
    EXPECT_EQ(r.code, 2) << r.err;
    std::istringstream lines(r.err);
    for (std::string line; std::getline(lines, line);)
      EXPECT_EQ(line.rfind("error: ", 0), 0u) << line;
    for (const auto& f : fragments) EXPECT_NE(r.err.find(f), std::string::npos) << f << "\n" << r.err;
  }
};

constexpr const char* kCases =
    "id,h0_m,alpha0_deg,L_m,D_m,n0,u0_m_per_s\n"
    "T01,3,60,60,0.2,0.45,8\n"        // inside the domain
    "front,2,90,,,0.5,4\n"            // vertical front, no L nor D
    "fast,1,60,60,,0.45,12\n"         // Fr0 3.8: outside
    "slow,4.5,42.5,100,0.1,0.41,2.5\n";

TEST_F(PredictBatch, RowsEqualSinglePredictCalls) {
  WriteText("cases.csv", kCases);
  for (const std::string extra : {"", "--contact-height hyperbolic --dt 5e-4"}) {
    const auto rows = RunTable(P("cases.csv") + " " + extra);
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_EQ(rows[0].at("id"), "T01");
    EXPECT_EQ(rows[3].at("id"), "slow");
    for (const auto& row : rows) ExpectRowIsSingle(row, Single(row, extra), false);
    EXPECT_EQ(rows[0].at("validity"), "inside");
    EXPECT_EQ(rows[2].at("validity"), "outside");
    EXPECT_NE(rows[2].at("validity_failed").find("Fr0 < 3"), std::string::npos);
  }
  // -o - writes the same table to standard output, and nothing else there.
  const std::string file = Slurp(dir_ / "out.csv");
  const Result r = Run("predict --batch " + P("cases.csv") +
                       " --contact-height hyperbolic --dt 5e-4 -o -");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, file);
}

TEST_F(PredictBatch, ACampaignFileIsACaseTable) {
  const std::string campaign = impactfit::data::DefaultCampaignPath().string();
  const auto rows = RunTable(campaign);
  ASSERT_EQ(rows.size(), 80u);
  EXPECT_EQ(rows.front().at("id"), "C01");
  EXPECT_EQ(rows.back().at("id"), "C80");
  // The same rows as `predict --case ID` (which reads the campaign itself).
  for (const int i : {0, 21, 47, 79}) {
    const Row& row = rows[static_cast<std::size_t>(i)];
    const Result r = Run("predict --json --case " + row.at("id"));
    ASSERT_EQ(r.code, 0) << r.err;
    ExpectRowIsSingle(row, nlohmann::json::parse(r.out), false);
  }
}

TEST_F(PredictBatch, ABadRowIsRefusedWithExit2AndNothingWritten) {
  WriteText("bad.csv", std::string(kCases) + "neg,-1,60,60,,0.45,8\n");
  ExpectErrorLines(Run("predict --batch " + P("bad.csv") + " -o " + P("out.csv")),
                   {P("bad.csv") + ":6 (id neg): column h0_m = -1", "must be a finite number > 0"});
  WriteText("nan.csv", "h0_m,alpha0_deg,n0,u0_m_per_s\n3,60,0.45,8\n3,sixty,0.45,8\n");
  ExpectErrorLines(Run("predict --batch " + P("nan.csv") + " -o " + P("out.csv")),
                   {P("nan.csv") + ":3: column alpha0_deg = 'sixty': not a finite number",
                    "(0, 90]"});
  WriteText("fast.csv", "h0_m,alpha0_deg,n0,u0_m_per_s\n2,90,0.45,1e12\n");
  ExpectErrorLines(Run("predict --batch " + P("fast.csv") + " -o " + P("out.csv")),
                   {P("fast.csv") + ":2: column u0_m_per_s = 1e+12", "must be in (0, "});
  WriteText("extra.csv", "h0_m,alpha0_deg,n0,u0_m_per_s,L\n3,60,0.45,8,60\n");
  ExpectErrorLines(Run("predict --batch " + P("extra.csv") + " -o " + P("out.csv")),
                   {"column \"L\" is not a case-table column"});
  ExpectErrorLines(Run("predict --batch " + P("bad.csv") + " --case T01 -o " + P("out.csv")),
                   {"--batch"});
  EXPECT_FALSE(fs::exists(dir_ / "out.csv"));
  EXPECT_EQ(FileCount(), 4u);  // the inputs only, no temporary
  // To standard output: nothing on it.
  const Result r = Run("predict --batch " + P("bad.csv") + " -o -");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
}

TEST_F(PredictBatch, AnUndefinedCaseIsARowWithANote) {
  // Fr0^2 + a1 <= 0 with the published set; a set whose c2 is negative
  // (a4_intercept lowered) does not decay.
  WriteText("cases.csv", "id,h0_m,alpha0_deg,n0,u0_m_per_s\nok,3,60,0.45,8\nlow,3,20,0.45,1\n");
  const auto rows = RunTable(P("cases.csv"));
  ASSERT_EQ(rows.size(), 2u);
  ExpectRowIsSingle(rows[0], Single({{"h0_m", "3"}, {"alpha0_deg", "60"}, {"u0_m_per_s", "8"},
                                     {"n0", "0.45"}, {"L_m", ""}, {"D_m", ""}},
                                    ""),
                    false);
  EXPECT_NE(rows[1].at("note").find("Fr0^2 + a1"), std::string::npos) << rows[1].at("note");
  EXPECT_EQ(rows[1].at("f_p_kN_per_m"), "");
  EXPECT_EQ(rows[1].at("impulse_kNs_per_m"), "");
  EXPECT_EQ(rows[1].at("validity"), "outside");  // alpha0 < 40

  const std::string coeffs = CoefficientsWith("nodecay.json", [](nlohmann::json& doc) {
    for (auto& c : doc["coefficients"])
      if (c["name"] == "a4_intercept") c["value"] = -5.0;
  });
  const auto bad = RunTable(P("cases.csv") + " --coeffs " + coeffs);
  ASSERT_EQ(bad.size(), 2u);
  for (const auto& row : bad) EXPECT_EQ(row.at("f_p_kN_per_m"), "");
  EXPECT_NE(bad[0].at("note").find("the decay function does not decay"), std::string::npos)
      << bad[0].at("note");
}

TEST_F(PredictBatch, TheBandBracketsTheValuesAndTheFitnessWarningIsPrintedOnce) {
  const std::string coeffs = CoefficientsWith("refit.json", [](nlohmann::json& doc) {
    doc["prediction_scatter"] = {{"log_f_p", 0.2}, {"log_impulse", 0.1}, {"log_f_res", 0.05},
                                 {"nrmse", 0.12}, {"cases", 40}};
    doc["fitness"] = {{"for_design", false}, {"verdict", "a test set"}};
  });
  WriteText("cases.csv", std::string(kCases) + "low,3,20,,,0.45,1\n");
  Result r;
  const auto rows = RunTable(P("cases.csv") + " --band 90 --coeffs " + coeffs, &r);
  ASSERT_EQ(rows.size(), 5u);
  const std::string warning = "warning: " + coeffs + " is not for design: a test set";
  const auto first = r.err.find(warning);
  EXPECT_NE(first, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(warning, first + 1), std::string::npos) << r.err;
  for (std::size_t i = 0; i < 4; ++i) {
    const Row& row = rows[i];
    for (const std::string q : {"f_p_kN_per_m", "impulse_kNs_per_m", "f_res_kN_per_m"}) {
      EXPECT_LE(Num(row, q + "_lo"), Num(row, q)) << q;
      EXPECT_LE(Num(row, q), Num(row, q + "_hi")) << q;
      EXPECT_LT(Num(row, q + "_lo"), Num(row, q + "_hi")) << q;
    }
    EXPECT_DOUBLE_EQ(Num(row, "band_level_percent"), 90.0);
    ExpectRowIsSingle(row, Single(row, "--band 90 --coeffs " + coeffs), true);
  }
  EXPECT_EQ(rows[4].at("f_p_kN_per_m_lo"), "");
  EXPECT_FALSE(rows[4].at("note").empty());
  // The published set has no band: refused before any row.
  ExpectErrorLines(Run("predict --batch " + P("cases.csv") + " --band 90 -o " + P("x.csv")),
                   {"--band", "neither a covariance nor the scatter"});
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
}

}  // namespace
