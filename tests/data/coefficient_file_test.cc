#include "impactfit/data/coefficient_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "impactfit/core/error.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/loading_function.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;

class CoefficientFileTest : public test_support::TempDirTest {
 protected:
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
};

std::string Published() {
  std::ifstream in(PublishedCoefficientsPath());
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void ExpectInputError(const fs::path& p, const std::string& fragment) {
  try {
    ReadCoefficientFile(p);
    FAIL() << "expected an InputError containing " << fragment;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST_F(CoefficientFileTest, PublishedFileHasEveryCoefficientWithValueEqualToPublished) {
  const CoefficientFile f = ReadCoefficientFile(PublishedCoefficientsPath());
  ASSERT_EQ(f.records.size(), fit::kNumCoefficients);
  for (std::size_t k = 0; k < fit::kNumCoefficients; ++k) {
    const auto& info = fit::CoefficientTable()[k];
    EXPECT_EQ(f.records[k].name, info.name);
    ASSERT_TRUE(f.records[k].value.has_value());
    EXPECT_EQ(*f.records[k].value, f.records[k].published) << info.name;
    EXPECT_EQ(f.set[info.id], f.records[k].published);
  }
  EXPECT_GT(f.set.material.u_m_m_per_s, 0.0);
  EXPECT_LT(f.set.domain.h0_m.lo, f.set.domain.h0_m.hi);
}

TEST_F(CoefficientFileTest, RoundTrip) {
  CoefficientFile f = ReadCoefficientFile(PublishedCoefficientsPath());
  f.records[3].value = -2.25;
  f.set[fit::Coef::kKresExponent] = -2.25;
  f.records[3].fitted = true;
  f.records[3].std_error = 0.125;
  f.records[3].ci95 = std::pair{-2.5, -2.0};
  f.records[3].cases = 77;
  f.records[3].termination = "CONVERGENCE";
  f.records[7].value.reset();
  f.records[7].identifiable = false;
  f.records[7].reason = "a single alpha0 in the cases";
  f.set.source = "impactfit fit test";
  const fs::path p = dir_ / "c.json";
  WriteCoefficientFile(p, f);
  const CoefficientFile g = ReadCoefficientFile(p, /*allow_missing_values=*/true);
  EXPECT_EQ(g.set.source, "impactfit fit test");
  EXPECT_EQ(g.set[fit::Coef::kKresExponent], -2.25);
  EXPECT_EQ(*g.records[3].std_error, 0.125);
  EXPECT_EQ(g.records[3].ci95->first, -2.5);
  EXPECT_EQ(*g.records[3].cases, 77);
  EXPECT_TRUE(g.records[3].fitted);
  EXPECT_EQ(g.records[3].termination, "CONVERGENCE");
  EXPECT_FALSE(g.records[7].identifiable);
  EXPECT_EQ(g.records[7].reason, "a single alpha0 in the cases");
  EXPECT_TRUE(std::isnan(g.set[fit::Coef::kA2Quad]));
  EXPECT_EQ(g.set.domain.d_over_h0_max, f.set.domain.d_over_h0_max);
  // Without allow_missing_values, a coefficient without a value is an error.
  ExpectInputError(p, "coefficient \"a2_quad\" has no value (a single alpha0 in the cases)");
  // Nothing but the destination is left in the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(CoefficientFileTest, PublishedFileReadsAsExponentialContactHeight) {
  EXPECT_EQ(nlohmann::json::parse(Published()).count("contact_height_shape"), 0u);
  const CoefficientFile f = ReadCoefficientFile(PublishedCoefficientsPath());
  EXPECT_EQ(f.set.contact_height_shape, fit::ContactHeightShape::kExponential);
  EXPECT_FALSE(f.set.contact_height_shape_stated);
}

TEST_F(CoefficientFileTest, ContactHeightShapeRoundTrips) {
  CoefficientFile f = ReadCoefficientFile(PublishedCoefficientsPath());
  for (const auto shape : {fit::ContactHeightShape::kPerTBar, fit::ContactHeightShape::kHyperbolic,
                           fit::ContactHeightShape::kExponential}) {
    f.set.contact_height_shape = shape;
    const fs::path p = dir_ / "c.json";
    WriteCoefficientFile(p, f);
    std::ifstream in(p);
    EXPECT_EQ(nlohmann::json::parse(in)["contact_height_shape"],
              std::string(fit::ContactHeightShapeName(shape)));
    EXPECT_EQ(ReadCoefficientFile(p).set.contact_height_shape, shape);
    EXPECT_TRUE(ReadCoefficientFile(p).set.contact_height_shape_stated);
  }
  auto doc = nlohmann::json::parse(Published());
  doc["contact_height_shape"] = "per_tbar";
  ExpectInputError(Write("shape.json", doc.dump()),
                   "$.contact_height_shape: unknown contact height shape \"per_tbar\"");
  doc["contact_height_shape"] = 2;
  ExpectInputError(Write("shape2.json", doc.dump()), "$.contact_height_shape: expected a string");
}

TEST_F(CoefficientFileTest, UmPerPorosityIsWrittenReadAndUsedByPrediction) {
  CoefficientFile f = ReadCoefficientFile(PublishedCoefficientsPath());
  EXPECT_TRUE(f.set.material.u_m_by_n0.empty());  // the published set: one u_m
  EXPECT_EQ(f.set.material.UmAt(0.52), f.set.material.u_m_m_per_s);
  f.set.material.u_m_by_n0 = {{0.40, 204.7}, {0.45, 152.4}, {0.50, 60.5}, {0.55, 35.7}};
  const fs::path p = dir_ / "c.json";
  WriteCoefficientFile(p, f);
  const CoefficientFile g = ReadCoefficientFile(p);
  ASSERT_EQ(g.set.material.u_m_by_n0.size(), 4u);
  EXPECT_EQ(g.set.material.u_m_by_n0[2].second, 60.5);
  EXPECT_DOUBLE_EQ(g.set.material.UmAt(0.475), 0.5 * (152.4 + 60.5));
  EXPECT_EQ(g.set.material.UmAt(0.30), 204.7);  // end values beyond the table
  EXPECT_EQ(g.set.material.UmAt(0.60), 35.7);
  // Prediction at n0 = 0.5 uses the table's 60.5 m/s, not the single 160.
  fit::ImpactCase c;
  c.h0_m = 3;
  c.alpha0_deg = 60;
  c.u0_m_per_s = 8;
  c.n0 = 0.5;
  const fit::LoadingFunction with_table(c, g.set);
  fit::CoefficientSet single = g.set;
  single.material.SetCaseUm(60.5);
  const fit::LoadingFunction with_single(c, single);
  EXPECT_EQ(with_table.terms().u_r_m_per_s, with_single.terms().u_r_m_per_s);
  EXPECT_EQ(with_table.terms().fr_um, with_single.terms().fr_um);
  // A table whose n0 does not increase is refused with its place.
  std::ifstream in(p);
  auto doc = nlohmann::json::parse(in);
  doc["u_m_by_n0"]["table"][1]["n0"] = 0.40;
  const fs::path bad = Write("bad.json", doc.dump());
  ExpectInputError(bad, "$.u_m_by_n0.table[1].n0");
}

TEST_F(CoefficientFileTest, BadFilesNameFileAndKey) {
  ExpectInputError(dir_ / "absent.json", "cannot open");
  ExpectInputError(Write("garbage.json", "{ not json"), "not valid JSON");
  auto doc = nlohmann::json::parse(Published());
  doc["coefficients"].erase(doc["coefficients"].begin() + 5);
  ExpectInputError(Write("missing.json", doc.dump()), "missing coefficient \"cn_intercept\"");
  doc = nlohmann::json::parse(Published());
  doc["coefficients"][2]["name"] = "kres_brake";
  ExpectInputError(Write("typo.json", doc.dump()), "unknown coefficient \"kres_brake\"");
  doc = nlohmann::json::parse(Published());
  doc["coefficients"][0]["value"] = "0.015";
  ExpectInputError(Write("string.json", doc.dump()), "$.coefficients[0].value: expected a number");
  doc = nlohmann::json::parse(Published());
  doc["schema"] = "something.else";
  ExpectInputError(Write("schema.json", doc.dump()), "$.schema");
  doc = nlohmann::json::parse(Published());
  doc["validity"].erase("Fr0_max");
  ExpectInputError(Write("validity.json", doc.dump()), "missing key \"Fr0_max\"");
}

TEST_F(CoefficientFileTest, WriteIntoMissingFolderFailsCleanly) {
  const CoefficientFile f = ReadCoefficientFile(PublishedCoefficientsPath());
  EXPECT_THROW(WriteCoefficientFile(dir_ / "no" / "such" / "c.json", f), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

}  // namespace
}  // namespace impactfit::data
