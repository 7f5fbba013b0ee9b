// The confined-test result file of `campaign` (data/wave_speed_file.h):
// round trip, errors naming the file and key, no file left by a failed write.
#include "impactfit/data/wave_speed_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "impactfit/core/error.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;

class WaveSpeedFile : public test_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
  }
  std::string Error(const std::string& text) {
    std::ofstream(dir_ / "w.json") << text;
    try {
      ReadWaveSpeedResult(dir_ / "w.json");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

WaveSpeedResult Sample() {
  WaveSpeedResult r;
  r.n0 = 0.45;
  r.preset = "quick";
  r.um_impulse_m_per_s = 173.25;
  r.um_impulse_std_error_m_per_s = 4.4;
  r.um_front_m_per_s = 181.6;
  r.um_front_std_error_m_per_s = 1.6;
  r.measures["particles"] = std::int64_t{4790};
  r.measures["wall_s"] = 1.5;
  r.config["material.stiffness_rule"] = std::string("series");
  r.config["seed"] = std::int64_t{1};
  r.config["D_m"] = 0.3;
  return r;
}

TEST_F(WaveSpeedFile, RoundTripsEveryField) {
  EXPECT_EQ(WaveSpeedFileName(0.45), "n0_0.45.json");
  EXPECT_EQ(WaveSpeedFileName(0.4), "n0_0.4.json");
  const WaveSpeedResult w = Sample();
  WriteWaveSpeedResult(dir_ / "w.json", w);
  const WaveSpeedResult r = ReadWaveSpeedResult(dir_ / "w.json");
  EXPECT_EQ(r.n0, w.n0);
  EXPECT_EQ(r.preset, w.preset);
  EXPECT_EQ(r.um_impulse_m_per_s, w.um_impulse_m_per_s);
  EXPECT_EQ(r.um_impulse_std_error_m_per_s, w.um_impulse_std_error_m_per_s);
  EXPECT_EQ(r.um_front_m_per_s, w.um_front_m_per_s);
  EXPECT_EQ(r.um_front_std_error_m_per_s, w.um_front_std_error_m_per_s);
  EXPECT_EQ(r.measures, w.measures);  // integers stay integers
  EXPECT_EQ(r.config, w.config);
  // Only the destination is left (the temporary name was renamed).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}), 1);
}

TEST_F(WaveSpeedFile, ErrorsNameTheFileAndTheKey) {
  EXPECT_NE(Error("{").find("w.json: not valid JSON"), std::string::npos);
  EXPECT_NE(Error(R"({"schema": "other"})").find("$.schema: expected \"impactfit.wave_speed\""),
            std::string::npos);
  WriteWaveSpeedResult(dir_ / "w.json", Sample());
  std::stringstream good;
  good << std::ifstream(dir_ / "w.json").rdbuf();
  std::string text = good.str();
  const auto at = text.find("\"um_impulse_m_per_s\": 173.25");
  ASSERT_NE(at, std::string::npos);
  std::string negative = text;
  negative.replace(at, 28, "\"um_impulse_m_per_s\": -1");
  EXPECT_NE(Error(negative).find("$.um_impulse_m_per_s = -1; must be > 0"), std::string::npos)
      << Error(negative);
  std::string missing = text;
  missing.replace(at, 29, "");
  EXPECT_NE(Error(missing).find("$.um_impulse_m_per_s: missing"), std::string::npos) << Error(missing);
}

TEST_F(WaveSpeedFile, IndexColumns) {
  WaveSpeedIndexRow row;
  row.n0 = 0.5;
  row.preset = "quick";
  row.status = "done";
  row.um_impulse_m_per_s = 60.5;
  row.wall_s = 2.0;
  row.file = "n0_0.5.json";
  WriteWaveSpeedIndex(dir_ / "index.csv", {row});
  std::stringstream ss;
  ss << std::ifstream(dir_ / "index.csv").rdbuf();
  EXPECT_EQ(ss.str(), std::string(kWaveSpeedIndexHeader) + "\n0.5,quick,done,60.5,,,,2,n0_0.5.json\n");
}

}  // namespace
}  // namespace impactfit::data
