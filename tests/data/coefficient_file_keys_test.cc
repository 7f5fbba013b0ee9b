// Coefficient files, beyond coefficient_file_test.cc and
// fit_result_file_test.cc: every key of the format written and read back
// with values no default could produce, unknown keys ignored, every missing
// required key and every bad value refused with the file and its JSON path.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "impactfit/core/error.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

constexpr std::size_t N = fit::kNumCoefficients;

json Published() {
  std::ifstream in(PublishedCoefficientsPath());
  return json::parse(in);
}

class CoefficientFileKeys : public test_support::TempDirTest {
 protected:
  fs::path Write(const json& doc) {
    const fs::path p = dir_ / ("c" + std::to_string(n_++) + ".json");
    std::ofstream(p) << doc.dump();
    return p;
  }
  // The InputError of reading `doc` ("read" when none).
  std::string Error(const json& doc, bool allow_missing = false) {
    const fs::path p = Write(doc);
    try {
      ReadCoefficientFile(p, allow_missing);
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(p.string() + ": ", 0), 0u) << what;  // names the file first
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;     // one line
      return what;
    }
    return "read";
  }
  // The published document changed by `edit`.
  static json Edited(const std::function<void(json&)>& edit) {
    json doc = Published();
    edit(doc);
    return doc;
  }
  int n_ = 0;
};

// A file in which every key holds a value of its own.
CoefficientFile Everything() {
  CoefficientFile f = ReadCoefficientFile(PublishedCoefficientsPath());
  for (std::size_t k = 0; k < N; ++k) {
    CoefficientRecord& r = f.records[k];
    const double x = 0.5 + static_cast<double>(k);
    r.published = -x;
    r.value = x / 3.0;  // not representable in few digits: the text must keep all of them
    r.fitted = k % 2 == 0;
    r.std_error = x / 7.0;
    r.ci95 = std::pair{x / 3.0 - 0.25, x / 3.0 + 0.375};
    r.bootstrap_ci95 = std::pair{x / 3.0 - 0.5, x / 3.0 + 0.625};
    r.cases = static_cast<int>(10 + k);
    r.termination = k % 3 == 0 ? "CONVERGENCE" : "NO_CONVERGENCE";
    f.set.values[k] = *r.value;
  }
  // One coefficient with no value (not identifiable).
  CoefficientRecord& ni = f.records[fit::Index(fit::Coef::kA2Quad)];
  ni.value.reset();
  ni.std_error.reset();
  ni.ci95.reset();
  ni.bootstrap_ci95.reset();
  ni.identifiable = false;
  ni.reason = "a single alpha0 in the cases, \"quoted\"";
  f.set[fit::Coef::kA2Quad] = std::numeric_limits<double>::quiet_NaN();
  f.set.source = "a test set";
  f.set.contact_height_shape = fit::ContactHeightShape::kHyperbolic;
  f.set.material.k_p = 4.125;
  f.set.material.n_cr = 0.4375;
  f.set.material.u_m_m_per_s = 171.25;
  f.set.material.u_m_by_n0 = {{0.41, 200.5}, {0.47, 120.25}};
  f.set.fitness.for_design = false;
  f.set.fitness.verdict = "exploratory only";
  f.set.domain.fr0_max = 11.5;
  f.set.domain.alpha0_min_deg = 31.25;
  f.set.domain.l_over_h0_min = 4.5;
  f.set.domain.d_over_h0_max = 0.3125;
  f.set.domain.h0_m = {1.25, 4.75};
  f.set.domain.alpha0_deg = {32.5, 89.5};
  f.set.domain.n0 = {0.405, 0.545};
  f.set.domain.u0_m_per_s = {1.5, 19.5};
  f.set.domain.L_m = {25.5, 95.5};
  f.set.covariance.assign(N * N, 0.0);
  for (std::size_t a = 0; a < N; ++a)
    for (std::size_t b = 0; b < N; ++b)
      f.set.covariance[a * N + b] =
          a == b ? 1.0 + static_cast<double>(a) : (a + b) % 5 == 0 ? -0.03125 * static_cast<double>(a + b) : 0.0;
  for (std::size_t a = 0; a < N; ++a)
    for (std::size_t b = 0; b < a; ++b) f.set.covariance[a * N + b] = f.set.covariance[b * N + a];
  f.set.scatter.log_f_p = 0.125;
  f.set.scatter.log_impulse = 0.25;
  f.set.scatter.log_f_res = 0.375;
  f.set.scatter.nrmse = 0.0625;
  f.set.scatter.cases = 31;
  LawRecord law;
  law.law = "kres";
  law.cases = 77;
  law.dof = 74;
  law.termination = "CONVERGENCE";
  law.sigma = 0.0875;
  law.whitened = true;
  law.coefficients = {"kres_break", "kres_exponent", "a2_quad"};
  law.correlation = {{1.0, -0.5, std::numeric_limits<double>::quiet_NaN()},
                     {-0.5, 1.0, std::numeric_limits<double>::quiet_NaN()},
                     {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                      std::numeric_limits<double>::quiet_NaN()}};
  f.laws = {law};
  return f;
}

TEST_F(CoefficientFileKeys, EveryKeyRoundTrips) {
  const CoefficientFile f = Everything();
  const fs::path p = dir_ / "all.json";
  WriteCoefficientFile(p, f);
  const CoefficientFile g = ReadCoefficientFile(p, /*allow_missing_values=*/true);
  for (std::size_t k = 0; k < N; ++k) {
    const CoefficientRecord &a = f.records[k], &b = g.records[k];
    SCOPED_TRACE(a.name);
    EXPECT_EQ(b.name, std::string(fit::CoefficientTable()[k].name));
    EXPECT_EQ(b.law, std::string(fit::CoefficientTable()[k].law));
    EXPECT_EQ(b.equation, std::string(fit::CoefficientTable()[k].equation));
    EXPECT_EQ(b.unit, std::string(fit::CoefficientTable()[k].unit));
    EXPECT_EQ(b.published, a.published);
    EXPECT_EQ(b.value, a.value);
    EXPECT_EQ(b.fitted, a.fitted);
    EXPECT_EQ(b.std_error, a.std_error);
    EXPECT_EQ(b.ci95, a.ci95);
    EXPECT_EQ(b.bootstrap_ci95, a.bootstrap_ci95);
    EXPECT_EQ(b.cases, a.cases);
    EXPECT_EQ(b.identifiable, a.identifiable);
    EXPECT_EQ(b.reason, a.reason);
    EXPECT_EQ(b.termination, a.termination);
    if (a.value)
      EXPECT_EQ(g.set.values[k], *a.value);
    else
      EXPECT_TRUE(std::isnan(g.set.values[k]));
  }
  EXPECT_EQ(g.set.source, f.set.source);
  EXPECT_EQ(g.set.contact_height_shape, fit::ContactHeightShape::kHyperbolic);
  EXPECT_TRUE(g.set.contact_height_shape_stated);
  EXPECT_EQ(g.set.material.k_p, f.set.material.k_p);
  EXPECT_EQ(g.set.material.n_cr, f.set.material.n_cr);
  EXPECT_EQ(g.set.material.u_m_m_per_s, f.set.material.u_m_m_per_s);
  EXPECT_EQ(g.set.material.u_m_by_n0, f.set.material.u_m_by_n0);
  EXPECT_EQ(g.set.fitness.for_design, false);
  EXPECT_EQ(g.set.fitness.verdict, "exploratory only");
  const auto &d = f.set.domain, &e = g.set.domain;
  EXPECT_EQ(e.fr0_max, d.fr0_max);
  EXPECT_EQ(e.alpha0_min_deg, d.alpha0_min_deg);
  EXPECT_EQ(e.l_over_h0_min, d.l_over_h0_min);
  EXPECT_EQ(e.d_over_h0_max, d.d_over_h0_max);
  for (const auto& [x, y] : {std::pair{d.h0_m, e.h0_m}, std::pair{d.alpha0_deg, e.alpha0_deg},
                             std::pair{d.n0, e.n0}, std::pair{d.u0_m_per_s, e.u0_m_per_s},
                             std::pair{d.L_m, e.L_m}}) {
    EXPECT_EQ(y.lo, x.lo);
    EXPECT_EQ(y.hi, x.hi);
  }
  EXPECT_EQ(g.set.covariance, f.set.covariance);
  EXPECT_EQ(g.set.scatter.log_f_p, 0.125);
  EXPECT_EQ(g.set.scatter.log_impulse, 0.25);
  EXPECT_EQ(g.set.scatter.log_f_res, 0.375);
  EXPECT_EQ(g.set.scatter.nrmse, 0.0625);
  EXPECT_EQ(g.set.scatter.cases, 31);
  ASSERT_EQ(g.laws.size(), 1u);
  const LawRecord &la = f.laws[0], &lb = g.laws[0];
  EXPECT_EQ(lb.law, la.law);
  EXPECT_EQ(lb.cases, la.cases);
  EXPECT_EQ(lb.dof, la.dof);
  EXPECT_EQ(lb.termination, la.termination);
  EXPECT_EQ(lb.sigma, la.sigma);
  EXPECT_EQ(lb.whitened, la.whitened);
  EXPECT_EQ(lb.coefficients, la.coefficients);
  ASSERT_EQ(lb.correlation.size(), 3u);
  for (std::size_t a = 0; a < 3; ++a) {
    ASSERT_EQ(lb.correlation[a].size(), 3u);
    for (std::size_t b = 0; b < 3; ++b) {
      if (std::isnan(la.correlation[a][b]))
        EXPECT_TRUE(std::isnan(lb.correlation[a][b])) << a << "," << b;  // null in the file
      else
        EXPECT_EQ(lb.correlation[a][b], la.correlation[a][b]) << a << "," << b;
    }
  }
  // Written twice, the same bytes (a stable key order).
  const fs::path q = dir_ / "again.json";
  WriteCoefficientFile(q, g);
  std::stringstream sp, sq;
  sp << std::ifstream(p).rdbuf();
  sq << std::ifstream(q).rdbuf();
  EXPECT_EQ(sq.str(), sp.str());
}

TEST_F(CoefficientFileKeys, UnknownKeysAreIgnored) {
  const json doc = Edited([](json& d) {
    d["comment"] = "written by hand";
    d["coefficients"][0]["note"] = {{"any", "thing"}};
    d["validity"]["envelope"]["D_m"] = json::array({0.1, 0.2});
    d["constants"][0]["source"] = "Table 1";
  });
  const CoefficientFile plain = ReadCoefficientFile(PublishedCoefficientsPath());
  const CoefficientFile extra = ReadCoefficientFile(Write(doc));
  EXPECT_EQ(extra.set.values, plain.set.values);
  EXPECT_EQ(extra.set.material.k_p, plain.set.material.k_p);
  EXPECT_EQ(extra.set.domain.L_m.hi, plain.set.domain.L_m.hi);
}

TEST_F(CoefficientFileKeys, MissingRequiredKeysAreNamed) {
  for (const char* key : {"schema", "schema_version", "source", "coefficients", "constants", "validity"})
    EXPECT_THAT(Error(Edited([&](json& d) { d.erase(key); })),
                HasSubstr(std::string("$: missing key \"") + key + "\""))
        << key;
  for (const char* key : {"Fr0_max", "alpha0_min_deg", "L_over_h0_min", "D_over_h0_max", "envelope"})
    EXPECT_THAT(Error(Edited([&](json& d) { d["validity"].erase(key); })),
                HasSubstr(std::string("$.validity: missing key \"") + key + "\""))
        << key;
  for (const char* key : {"h0_m", "alpha0_deg", "n0", "u0_m_per_s", "L_m"})
    EXPECT_THAT(Error(Edited([&](json& d) { d["validity"]["envelope"].erase(key); })),
                HasSubstr(std::string("$.validity.envelope: missing key \"") + key + "\""))
        << key;
  EXPECT_THAT(Error(Edited([](json& d) { d["coefficients"][4].erase("name"); })),
              HasSubstr("$.coefficients[4]: missing key \"name\""));
  EXPECT_THAT(Error(Edited([](json& d) { d["coefficients"][4].erase("published"); })),
              HasSubstr("$.coefficients[4]: missing key \"published\""));
  EXPECT_THAT(Error(Edited([](json& d) { d["coefficients"][4].erase("value"); })),
              HasSubstr("$.coefficients[4].value: coefficient \""));
  for (const char* c : {"k_p", "n_cr", "u_m"}) {
    const json doc = Edited([&](json& d) {
      json kept = json::array();
      for (const json& e : d["constants"])
        if (e["name"] != c) kept.push_back(e);
      d["constants"] = kept;
    });
    EXPECT_THAT(Error(doc), HasSubstr(std::string("$.constants: missing constant \"") + c + "\"")) << c;
  }
  EXPECT_THAT(Error(Edited([](json& d) { d["constants"][1].erase("value"); })),
              HasSubstr("$.constants[1]: missing key \"value\""));
  EXPECT_THAT(Error(Edited([](json& d) { d["laws"] = json::parse(R"([{"cases": 3}])"); })),
              HasSubstr("$.laws[0]: missing key \"law\""));
}

TEST_F(CoefficientFileKeys, UnknownAndRepeatedNamesAreRefused) {
  EXPECT_THAT(Error(Edited([](json& d) { d["coefficients"].push_back(d["coefficients"][2]); })),
              HasSubstr("$.coefficients[18].name: coefficient \"" +
                        Published()["coefficients"][2]["name"].get<std::string>() + "\" given twice"));
  EXPECT_THAT(Error(Edited([](json& d) { d["constants"][2]["name"] = "u_max"; })),
              HasSubstr("$.constants[2].name: unknown constant \"u_max\" (expected k_p, n_cr, u_m)"));
  EXPECT_THAT(Error(Edited([](json& d) { d["schema_version"] = 2; })),
              HasSubstr("$.schema_version: version 2"));
  EXPECT_THAT(Error(Edited([](json& d) { d["schema"] = "impactfit.dataset"; })),
              HasSubstr("$.schema: expected \"impactfit.coefficients\""));
}

TEST_F(CoefficientFileKeys, BadValuesAreNamedWithTheirPlace) {
  struct Case {
    std::function<void(json&)> edit;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](json& d) { d["coefficients"] = {{"name", "a1_slope"}}; }, "$.coefficients: expected a list"},
      {[](json& d) { d["coefficients"][1] = 3; }, "$.coefficients[1]: expected an object"},
      {[](json& d) { d["coefficients"][1]["name"] = 12; }, "$.coefficients[1].name: expected a string"},
      {[](json& d) { d["coefficients"][1]["published"] = "1"; },
       "$.coefficients[1].published: expected a number"},
      {[](json& d) { d["coefficients"][1]["std_error"] = true; },
       "$.coefficients[1].std_error: expected a number"},
      {[](json& d) { d["coefficients"][1]["ci95"] = json::array({1.0}); },
       "$.coefficients[1].ci95: expected [low, high]"},
      {[](json& d) { d["coefficients"][1]["bootstrap_ci95"] = json::array({1.0, "2"}); },
       "$.coefficients[1].bootstrap_ci95: expected [low, high]"},
      {[](json& d) { d["constants"] = {{"k_p", 3.85}}; }, "$.constants: expected a list"},
      {[](json& d) { d["constants"][0]["value"] = 0.5; }, "$.constants: k_p = 0.5; must be in (1, 100]"},
      {[](json& d) { d["constants"][1]["value"] = 1.5; }, "$.constants: n_cr = 1.5; must be in (0, 1)"},
      {[](json& d) { d["constants"][2]["value"] = -160; }, "$.constants: u_m = -160; must be in (0, 10000]"},
      {[](json& d) { d["u_m_by_n0"] = json::parse(R"({"table": []})"); },
       "$.u_m_by_n0.table: expected a non-empty list"},
      {[](json& d) { d["u_m_by_n0"] = json::parse(R"({"table": [{"n0": 1.2, "u_m": 150}]})"); },
       "$.u_m_by_n0.table[0].n0: must be in (0, 1)"},
      {[](json& d) { d["u_m_by_n0"] = json::parse(R"({"table": [{"n0": 0.45, "u_m": 0}]})"); },
       "$.u_m_by_n0.table[0].u_m: must be a finite number > 0 (m/s)"},
      {[](json& d) { d["u_m_by_n0"] = json::parse(R"({"table": [{"n0": 0.45}]})"); },
       "$.u_m_by_n0.table[0]: missing key \"u_m\""},
      {[](json& d) { d["fitness"] = {{"for_design", "yes"}}; }, "$.fitness.for_design: expected true or false"},
      {[](json& d) { d["validity"]["Fr0_max"] = "12"; }, "$.validity.Fr0_max: expected a number"},
      {[](json& d) { d["validity"]["envelope"]["n0"] = json::array({0.4, 0.5, 0.6}); },
       "$.validity.envelope.n0: expected [low, high]"},
      {[](json& d) { d["contact_height_shape"] = "linear"; },
       "$.contact_height_shape: unknown contact height shape \"linear\""},
      {[](json& d) { d["laws"] = {{"law", "a1"}}; }, "$.laws: expected a list"},
      {[](json& d) {
         d["laws"] = json::parse(R"([{"law": "a1", "coefficients": ["a1_slope", "a1_intercept"],
                                      "correlation": [[1.0, 0.5], [0.5]]}])");
       },
       "$.laws[0].correlation: expected one row of 2 numbers per coefficient"},
      {[](json& d) { d["covariance"] = json::parse(R"({"order": [], "matrix": []})"); },
       "covariance must have an \"order\" of the 18 coefficient names"},
  };
  for (const Case& c : cases) EXPECT_THAT(Error(Edited(c.edit)), HasSubstr(c.expected)) << c.expected;
}

TEST_F(CoefficientFileKeys, CovarianceEntriesAreChecked) {
  const CoefficientFile f = Everything();
  const fs::path p = dir_ / "all.json";
  WriteCoefficientFile(p, f);
  std::ifstream in(p);
  const json good = json::parse(in);
  json doc = good;
  doc["covariance"]["order"][3] = "not_a_coefficient";
  EXPECT_THAT(Error(doc, true), HasSubstr("covariance order entry 4 is not a coefficient name"));
  doc = good;
  doc["covariance"]["matrix"][2][5] = "0.1";
  EXPECT_THAT(Error(doc, true), HasSubstr("covariance matrix entry (3, 6) must be a finite number or null"));
  doc = good;
  doc["covariance"]["matrix"][7].erase(0);
  EXPECT_THAT(Error(doc, true), HasSubstr("covariance matrix row 8 must hold 18 numbers or nulls"));
  // A null entry reads as zero.
  doc = good;
  doc["covariance"]["matrix"][0][0] = nullptr;
  const CoefficientFile g = ReadCoefficientFile(Write(doc), true);
  EXPECT_EQ(g.set.covariance[0], 0.0);
  EXPECT_EQ(g.set.covariance[N + 1], f.set.covariance[N + 1]);
}

}  // namespace
}  // namespace impactfit::data
