#include "impactfit/data/dataset.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <regex>

#include "impactfit/core/error.h"
#include "impactfit/core/version.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

class DatasetTest : public test_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
  }
  // Files in the folder other than `keep`.
  std::vector<std::string> Listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    return names;
  }
};

// A dataset that uses every part of the schema.
Dataset FullDataset() {
  Dataset ds;
  ds.id = "T01";
  ds.source = DatasetSource::kDem;
  ds.stop_reason = "at_rest";
  ds.config = {{"seed", std::int64_t{42}},
               {"preset", std::string("quick")},
               {"dt_s", 2.5e-6},
               {"stiffness_rule", std::string("series")},
               {"kn_over_D_Pa", 3e8}};
  ds.inputs = {3.0, 60.0, 8.0, 0.45, 60.0, 1.6, 0.2, 2600.0};
  const std::size_t n = 50;
  TimeSeries& s = ds.series;
  Channel force{kForceChannel, "kN/m", 1, {}, ""};
  Channel height{kContactHeightChannel, "m", 1, {}, ""};
  Channel wall{"wall_force_N", "N", 3, {}, ""};
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 1e-3 * static_cast<double>(i);
    s.t_s.push_back(t);
    force.values.push_back(400.0 + 100.0 * std::sin(50.0 * t));
    height.values.push_back(std::min(3.0, 10.0 * t));
    wall.values.insert(wall.values.end(), {1.0 * static_cast<double>(i), -2.0, 0.5});
  }
  s.channels = {force, height, wall,
                Channel{kEnergyAuditChannel, "1", 1, std::vector<double>(n, 1e-4), ""}};
  TimeSeries raw = s;
  raw.channels = {Channel{kForceChannel, "kN/m", 1, force.values, "kN"}};
  ds.raw_series = raw;
  ds.deposit = DepositProfile{{-10.0, -5.0, 0.0}, {0.5, 2.0, 4.9}};
  ds.h_res_m = 4.95;
  ds.packing = InitialPacking{
      {{-1.0, 0.1, 0.2}, {-2.0, 0.3, 0.4}}, {0.1, 0.12}, {{8.0, 0.0, 0.0}, {8.0, 0.0, 0.0}}};
  ds.final_state = ParticleState{{{-0.1, 0.1, 0.1}, {-0.3, 0.3, 0.12}},
                                 {0.1, 0.12},
                                 {{0.0, 0.0, -1e-3}, {0.0, 0.0, 0.0}},
                                 1.875};
  ds.provenance = {{"generate_packing", {{"seed", std::int64_t{42}}, {"porosity", 0.4501}}},
                   {"lowpass", {{"cutoff_Hz", 100.0}, {"order", std::int64_t{4}}}}};
  return ds;
}

TEST_F(DatasetTest, RoundTripKeepsEveryAttributeAndArray) {
  const Dataset ds = FullDataset();
  const fs::path path = dir_ / "run.h5";
  WriteDataset(path, ds);
  const Dataset back = ReadDataset(path);

  EXPECT_EQ(back.tool_version, kVersion);
  EXPECT_EQ(back.git_revision, kGitRevision);
  EXPECT_TRUE(
      std::regex_match(back.created_utc, std::regex(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}Z)")))
      << back.created_utc;
  EXPECT_EQ(back.id, "T01");
  EXPECT_EQ(back.source, DatasetSource::kDem);
  EXPECT_EQ(back.stop_reason, "at_rest");
  EXPECT_EQ(back.config, ds.config);
  EXPECT_EQ(std::get<std::int64_t>(back.config.at("seed")), 42);
  EXPECT_EQ(back.inputs, ds.inputs);
  EXPECT_EQ(back.series, ds.series);  // t_s, order, names, units, components, values
  ASSERT_EQ(back.series.channels.size(), 4u);
  EXPECT_EQ(back.series.channels[2].components, 3u);
  EXPECT_DOUBLE_EQ(back.series.channels[2].values[3 * 7], 7.0);
  ASSERT_TRUE(back.raw_series.has_value());
  EXPECT_EQ(back.raw_series->channels.at(0).source_unit, "kN");
  EXPECT_EQ(back.raw_series, ds.raw_series);
  EXPECT_EQ(back.deposit, ds.deposit);
  EXPECT_EQ(back.h_res_m, ds.h_res_m);
  EXPECT_EQ(back.packing, ds.packing);
  EXPECT_EQ(back.packing->time_s, 0.0);
  EXPECT_EQ(back.final_state, ds.final_state);
  EXPECT_EQ(back.final_state->time_s, 1.875);
  EXPECT_EQ(back.provenance, ds.provenance);

  // Everything else equal once the stamped fields are copied over.
  Dataset expected = ds;
  expected.tool_version = back.tool_version;
  expected.git_revision = back.git_revision;
  expected.created_utc = back.created_utc;
  EXPECT_EQ(back, expected);
  EXPECT_EQ(Listing(), std::vector<std::string>{"run.h5"});  // no temporary left behind
}

TEST_F(DatasetTest, MinimalDatasetRoundTripsWithoutOptionalParts) {
  Dataset ds;
  ds.id = "flume-1";
  ds.source = DatasetSource::kFlume;
  ds.inputs = {0.08, 90.0, 2.1, 0.42, std::nullopt, std::nullopt, std::nullopt, 2650.0};
  ds.series.t_s = {0.0, 0.001, 0.002};
  ds.series.channels = {{kForceChannel, "kN/m", 1, {0.0, 1.5, 0.7}, "N"}};
  const fs::path path = dir_ / "min.h5";
  WriteDataset(path, ds);
  const Dataset back = ReadDataset(path);
  EXPECT_EQ(back.source, DatasetSource::kFlume);
  EXPECT_FALSE(back.inputs.L_m.has_value());
  EXPECT_FALSE(back.raw_series || back.deposit || back.packing || back.final_state ||
               back.h_res_m);
  EXPECT_EQ(back.series, ds.series);
  EXPECT_TRUE(back.provenance.empty());
}

TEST_F(DatasetTest, WriterDestroyedBeforeCommitLeavesNoFile) {
  const fs::path path = dir_ / "run.h5";
  {
    DatasetWriter w(path);
    w.Write(FullDataset());
    EXPECT_TRUE(fs::exists(w.temp_path()));
    EXPECT_EQ(w.temp_path().parent_path(), dir_);  // same folder: rename is atomic
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(Listing().empty());
}

TEST_F(DatasetTest, FileWithoutCompletenessMarkIsRejected) {
  const fs::path path = dir_ / "run.h5";
  const fs::path copy = dir_ / "crashed.h5";
  {
    DatasetWriter w(path);
    w.Write(FullDataset());
    // What a crash before Commit leaves: everything but the mark.
    fs::copy_file(w.temp_path(), copy);
  }
  try {
    ReadDataset(copy);
    FAIL() << "an incomplete file was read";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(copy.string() + ": incomplete dataset"));
    EXPECT_THAT(e.what(), HasSubstr("no attribute complete = 1"));
    EXPECT_THAT(e.what(), Not(HasSubstr("\n")));
  }
}

TEST_F(DatasetTest, CompletenessProbeForResume) {
  const fs::path path = dir_ / "run.h5";
  const fs::path copy = dir_ / "crashed.h5";
  {
    DatasetWriter w(path);
    w.Write(FullDataset());
    fs::copy_file(w.temp_path(), copy);
    w.Commit();
  }
  std::string why;
  EXPECT_TRUE(IsCompleteDataset(path, &why));
  EXPECT_FALSE(IsCompleteDataset(copy, &why));
  EXPECT_THAT(why, HasSubstr("crashed.h5: incomplete dataset"));
  EXPECT_FALSE(IsCompleteDataset(dir_ / "absent.h5", &why));
  EXPECT_THAT(why, HasSubstr("absent.h5: cannot open dataset: no such file"));
}

TEST_F(DatasetTest, ExistingDestinationSurvivesAnAbandonedRewrite) {
  const fs::path path = dir_ / "run.h5";
  WriteDataset(path, FullDataset());
  {
    DatasetWriter w(path);
    Dataset other = FullDataset();
    other.id = "other";
    w.Write(other);
  }
  EXPECT_EQ(ReadDataset(path).id, "T01");
}

std::string ErrorOf(const fs::path& p) {
  try {
    ReadDataset(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST_F(DatasetTest, TruncatedFileGivesOneLineError) {
  const fs::path path = dir_ / "run.h5";
  WriteDataset(path, FullDataset());
  const auto size = fs::file_size(path);
  fs::resize_file(path, size / 2);
  const std::string msg = ErrorOf(path);
  EXPECT_THAT(msg, HasSubstr(path.string() + ": "));
  EXPECT_THAT(msg, HasSubstr("corrupt or truncated HDF5 file"));
  EXPECT_THAT(msg, Not(HasSubstr("\n")));
}

TEST_F(DatasetTest, RandomBytesAndTextFilesAreNotHdf5) {
  const fs::path bin = dir_ / "random.h5";
  {
    std::mt19937 rng(7);
    std::ofstream out(bin, std::ios::binary);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>(rng() & 0xFF));
  }
  EXPECT_EQ(ErrorOf(bin), bin.string() +
                              ": not an HDF5 file (no HDF5 signature); expected an ImpactFit "
                              "dataset (.h5)");
  const fs::path text = dir_ / "data.csv";
  std::ofstream(text) << "t_s,force_kN_per_m\n0,1\n";
  EXPECT_THAT(ErrorOf(text), HasSubstr(text.string() + ": not an HDF5 file"));
  EXPECT_EQ(ErrorOf(dir_ / "missing.h5"),
            (dir_ / "missing.h5").string() + ": cannot open dataset: no such file");
}

TEST_F(DatasetTest, CorruptedBytesInsideTheFileGiveOneLineError) {
  const fs::path path = dir_ / "run.h5";
  WriteDataset(path, FullDataset());
  // Overwrite everything after the superblock with garbage.
  std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
  io.seekp(200);
  for (int i = 0; i < 2000; ++i) io.put(static_cast<char>(0xA5));
  io.close();
  const std::string msg = ErrorOf(path);
  EXPECT_THAT(msg, HasSubstr(path.string() + ": "));
  EXPECT_THAT(msg, Not(HasSubstr("\n")));
  EXPECT_NE(msg, "no error");
}

TEST_F(DatasetTest, InvalidContentIsRefusedOnWriteWithEveryViolation) {
  Dataset ds = FullDataset();
  ds.series.t_s[3] = ds.series.t_s[2];
  ds.series.channels.erase(ds.series.channels.begin());  // drop the force
  ds.inputs.n0 = 1.2;
  const fs::path path = dir_ / "bad.h5";
  try {
    WriteDataset(path, ds);
    FAIL() << "invalid dataset written";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, HasSubstr("time_series/t_s[3] = 0.002; must be > time_series/t_s[2] = 0.002"));
    EXPECT_THAT(msg, HasSubstr("time_series/force_kN_per_m: missing"));
    EXPECT_THAT(msg, HasSubstr("case n0 = 1.2; must be in (0, 1)"));
  }
  EXPECT_TRUE(Listing().empty());
}

// The bundled records were written before the NeXus attributes, the
// dimension scales and the final state: they read as they did.
TEST(DatasetCompatibilityTest, BundledRecordsStillRead) {
  const fs::path dir = fs::path(IMPACTFIT_SOURCE_DATA_DIR) / "records" / "paper80";
  std::size_t read = 0;
  for (const char* id : {"C01", "C40", "C80"}) {
    const Dataset ds = ReadDataset(dir / (std::string(id) + ".h5"));
    EXPECT_EQ(ds.id, id);
    EXPECT_GT(ds.series.t_s.size(), 100u);
    ASSERT_NE(ds.series.Find(kForceChannel), nullptr);
    EXPECT_FALSE(ds.final_state.has_value());
    ++read;
  }
  EXPECT_EQ(read, 3u);
}

TEST(DatasetSourceTest, ParsesEveryName) {
  for (const auto s : {DatasetSource::kDem, DatasetSource::kFlume, DatasetSource::kField,
                       DatasetSource::kSynthetic})
    EXPECT_EQ(ParseDatasetSource(ToString(s)), s);
  EXPECT_FALSE(ParseDatasetSource("lab").has_value());
}

}  // namespace
}  // namespace impactfit::data
