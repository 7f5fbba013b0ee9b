// The design formats of `predict -o` (curve_csv.h), read back by small
// parsers of the formats' syntax: Abaqus *AMPLITUDE (keyword line with its
// parameters, data lines of up to four comma-separated (time, value) pairs)
// and OpenSees `timeSeries Path <tag> -fileTime F -filePath F -factor X`
// with one number per line in each file. Each must give back the curve
// exactly.
#include "impactfit/data/curve_csv.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
  while (!s.empty() && s.front() == ' ') s.erase(s.begin());
  return s;
}

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, sep)) out.push_back(Trim(f));
  return out;
}

// name -> (t, v) pairs; fails the test on a syntax error.
std::map<std::string, std::vector<std::pair<double, double>>> ParseAbaqus(const fs::path& p) {
  std::map<std::string, std::vector<std::pair<double, double>>> out;
  std::ifstream in(p);
  std::string line, current;
  while (std::getline(in, line)) {
    if (line.rfind("**", 0) == 0) continue;  // comment
    if (line.rfind("*", 0) == 0) {
      const auto parts = Split(line.substr(1), ',');
      EXPECT_EQ(parts.at(0), "AMPLITUDE") << line;
      std::map<std::string, std::string> params;
      for (std::size_t i = 1; i < parts.size(); ++i) {
        const auto eq = parts[i].find('=');
        EXPECT_NE(eq, std::string::npos) << line;
        params[parts[i].substr(0, eq)] = parts[i].substr(eq + 1);
      }
      EXPECT_EQ(params["DEFINITION"], "TABULAR");
      EXPECT_FALSE(params["NAME"].empty());
      current = params["NAME"];
      out[current];
      continue;
    }
    EXPECT_FALSE(current.empty()) << "data line before any keyword: " << line;
    const auto fields = Split(line, ',');
    EXPECT_EQ(fields.size() % 2, 0u) << line;
    EXPECT_LE(fields.size(), 8u) << "more than four pairs: " << line;
    for (std::size_t i = 0; i + 1 < fields.size(); i += 2)
      out[current].emplace_back(std::stod(fields[i]), std::stod(fields[i + 1]));
  }
  return out;
}

std::vector<double> Numbers(const fs::path& p) {
  std::ifstream in(p);
  std::vector<double> v;
  std::string line;
  while (std::getline(in, line)) {
    EXPECT_EQ(Split(line, ' ').size(), 1u) << line;
    v.push_back(std::stod(line));
  }
  return v;
}

class DesignCurve : public test_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    curve_.dt_s = 1e-3;
    for (int i = 0; i < 11; ++i) {
      curve_.t_s.push_back(1e-3 * i);
      curve_.force_kN_per_m.push_back(100.0 + 7.25 * i + 1.0 / 3.0);
      lo_.push_back(curve_.force_kN_per_m.back() * 0.8);
      hi_.push_back(curve_.force_kN_per_m.back() * 1.25);
    }
    c_.curve = &curve_;
    c_.f_lo = &lo_;
    c_.f_hi = &hi_;
    c_.title = "test case";
  }
  fit::Curve curve_;
  std::vector<double> lo_, hi_;
  data::DesignCurve c_;
};

TEST_F(DesignCurve, AbaqusAmplitudesGiveTheCurveAndItsBandBack) {
  const fs::path p = dir_ / "f.inp";
  WriteDesignCurve(p, CurveFormat::kAbaqus, c_);
  const auto amps = ParseAbaqus(p);
  ASSERT_EQ(amps.size(), 3u);
  for (const auto& [name, values] : {std::pair{"IMPACT_FORCE", &curve_.force_kN_per_m},
                                     {"IMPACT_FORCE_LO", &lo_}, {"IMPACT_FORCE_HI", &hi_}}) {
    const auto& a = amps.at(name);
    ASSERT_EQ(a.size(), curve_.t_s.size()) << name;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].first, curve_.t_s[i]);
      EXPECT_EQ(a[i].second, (*values)[i]);
    }
  }
}

TEST_F(DesignCurve, OpenSeesTimeSeriesPathReadsItsFilesBack) {
  const fs::path p = dir_ / "f.tcl";
  const auto written = WriteDesignCurve(p, CurveFormat::kOpenSees, c_);
  EXPECT_EQ(written.size(), 5u);
  std::ifstream in(p);
  std::string line;
  std::map<int, std::vector<double>> series;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto w = Split(line, ' ');
    ASSERT_GE(w.size(), 7u) << line;
    EXPECT_EQ(w[0], "timeSeries");
    EXPECT_EQ(w[1], "Path");
    const int tag = std::stoi(w[2]);
    std::map<std::string, std::string> opt;
    for (std::size_t i = 3; i + 1 < w.size(); i += 2) opt[w[i]] = w[i + 1];
    ASSERT_TRUE(opt.count("-fileTime") && opt.count("-filePath")) << line;
    EXPECT_EQ(std::stod(opt["-factor"]), 1.0);
    EXPECT_EQ(Numbers(dir_ / opt["-fileTime"]), curve_.t_s);
    series[tag] = Numbers(dir_ / opt["-filePath"]);
  }
  ASSERT_EQ(series.size(), 3u);
  EXPECT_EQ(series[1], curve_.force_kN_per_m);
  EXPECT_EQ(series[2], lo_);
  EXPECT_EQ(series[3], hi_);
}

TEST_F(DesignCurve, CsvKeepsTheFirstTwoColumnsAndAddsTheBandAndDesignColumns) {
  std::vector<double> h(curve_.t_s.size(), 2.0), m;
  for (double f : curve_.force_kN_per_m) m.push_back(f * 0.75);
  c_.contact_height_m = &h;
  c_.moment_kNm_per_m = &m;
  const fs::path p = dir_ / "f.csv";
  WriteDesignCurve(p, CurveFormat::kCsv, c_);
  std::ifstream in(p);
  std::string header, row;
  std::getline(in, header);
  EXPECT_EQ(header,
            "t_s,force_kN_per_m,f_lo_kN_per_m,f_hi_kN_per_m,contact_height_m,resultant_height_m,"
            "overturning_moment_kNm_per_m");
  std::getline(in, row);
  const auto f = Split(row, ',');
  ASSERT_EQ(f.size(), 7u);
  EXPECT_EQ(std::stod(f[1]), curve_.force_kN_per_m[0]);
  EXPECT_DOUBLE_EQ(std::stod(f[5]), 0.75);  // resultant height = M / f
}

}  // namespace
}  // namespace impactfit::data
