// Replays the fuzz seed corpus and every crash input the fuzzer found
// (tests/fuzz/corpus, tests/fuzz/regressions) through the CSV reader with the
// fuzz target's option sets: each must parse into a valid series or raise
// InputError.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "impactfit/core/error.h"
#include "impactfit/data/measurement_csv.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;

std::vector<MeasurementCsvOptions> OptionSets() {  // as in measurement_csv_fuzz.cc
  std::vector<MeasurementCsvOptions> sets(3);
  sets[1].width_m = 0.2;
  sets[1].time_unit = "ms";
  sets[1].force_unit = "N";
  sets[2].width_m = 1e-3;
  sets[2].force_columns = {"a", "b"};
  sets[2].keep_load_cells = true;
  sets[2].height_column = "h";
  return sets;
}

std::vector<fs::path> Inputs() {
  std::vector<fs::path> files;
  for (const char* sub : {"corpus", "regressions"})
    for (const auto& e : fs::directory_iterator(fs::path(IMPACTFIT_FUZZ_DIR) / sub))
      if (e.is_regular_file() && e.path().extension() != ".md") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(MeasurementCsvReplay, EveryInputParsesOrIsRejectedWithInputError) {
  const auto files = Inputs();
  ASSERT_GE(files.size(), 10u);  // the seed corpus at least
  int parsed = 0, rejected = 0;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream buf;
    buf << in.rdbuf();
    const std::string text = buf.str();
    for (const auto& o : OptionSets()) {
      try {
        const MeasurementTable m = ParseMeasurementCsv(text, f.filename().string(), o);
        ++parsed;
        const auto& t = m.series.t_s;
        ASSERT_FALSE(t.empty()) << f;
        for (std::size_t i = 1; i < t.size(); ++i) ASSERT_GT(t[i], t[i - 1]) << f;
        for (const auto& c : m.series.channels) {
          ASSERT_EQ(c.values.size(), t.size() * c.components) << f;
          for (const double v : c.values) ASSERT_TRUE(std::isfinite(v)) << f;
        }
      } catch (const InputError& e) {
        ++rejected;
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << f << ": " << e.what();
      }
    }
  }
  // The seed corpus holds both good and bad files.
  EXPECT_GT(parsed, 0);
  EXPECT_GT(rejected, 0);
}

}  // namespace
}  // namespace impactfit::data
