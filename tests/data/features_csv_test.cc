#include "impactfit/data/features_csv.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "impactfit/core/error.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;

TEST(FeaturesCsv, RoundTripKeepsValuesErrorsAndQuality) {
  fit::CaseFeatures a;
  a.id = "C23";
  a.source = "dem";
  a.impact.h0_m = 3;
  a.impact.alpha0_deg = 60;
  a.impact.u0_m_per_s = 8;
  a.impact.n0 = 0.45;
  a.impact.L_m = 60;
  a.u_m_m_per_s = 158.5;
  a.at_rest = true;
  a.weight = 0.5;
  a.f_res_kN_per_m = {425.25, 3.5, fit::Quality::kGood, ""};
  a.b = {1.0123456789012345, 0.01, fit::Quality::kDoubtful, ""};
  fit::CaseFeatures b = a;
  b.id = "flume, run \"1\"";  // written quoted (RFC 4180), read back as it was
  b.source = "flume";
  b.impact.L_m.reset();
  b.at_rest = false;
  const test_support::TempDir dir;
  const fs::path p = dir / "features.csv";
  WriteFeaturesCsv(p, {a, b});
  const auto r = ReadFeaturesCsv(p);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].id, "C23");
  EXPECT_EQ(r[0].source, "dem");
  EXPECT_EQ(*r[0].impact.L_m, 60);
  EXPECT_EQ(r[0].u_m_m_per_s, 158.5);
  EXPECT_TRUE(r[0].at_rest);
  EXPECT_EQ(r[0].weight, 0.5);
  EXPECT_EQ(r[0].f_res_kN_per_m.value, 425.25);
  EXPECT_EQ(r[0].f_res_kN_per_m.std_error, 3.5);
  EXPECT_EQ(r[0].f_res_kN_per_m.quality, fit::Quality::kGood);
  EXPECT_EQ(r[0].b.value, 1.0123456789012345);  // shortest round-trip formatting
  EXPECT_EQ(r[0].b.quality, fit::Quality::kDoubtful);
  EXPECT_EQ(r[0].c1.quality, fit::Quality::kMissing);
  EXPECT_TRUE(std::isnan(r[0].c1.value));
  EXPECT_EQ(r[1].id, "flume, run \"1\"");
  EXPECT_FALSE(r[1].impact.L_m.has_value());
  EXPECT_FALSE(r[1].at_rest);
  fs::remove(p);
}

TEST(FeaturesCsv, ErrorsNameLineAndColumn) {
  const test_support::TempDir dir;
  const fs::path p = dir / "bad.csv";
  std::ofstream(p) << "id,h0_m,alpha0_deg,u0_m_per_s,n0,b,b_quality\nX,3,60,8,0.45,,good\n";
  try {
    ReadFeaturesCsv(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: column b: empty but quality is good"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(p) << "id,h0_m,alpha0_deg,u0_m_per_s,n0,b\nX,3,95,8,0.45,\n";
  try {
    ReadFeaturesCsv(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: alpha0 = 95"), std::string::npos) << e.what();
  }
  std::ofstream(p) << "id,h0_m,alpha0_deg,n0\n";
  EXPECT_THROW(ReadFeaturesCsv(p), InputError);
  fs::remove(p);
}

}  // namespace
}  // namespace impactfit::data
