#include "impactfit/data/ingest.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include "impactfit/core/error.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

std::string MetaError(const std::string& json) {
  try {
    ParseMetadataJson(json, "meta.json").ToCaseInputs();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  return "no error";
}

TEST(MetadataTest, JsonWithEveryField) {
  const auto m = ParseMetadataJson(R"({"h0_m": 0.08, "u0": 2.1, "alpha0_deg": 60,
      "bulk_density_kg_per_m3": 1560, "rho_s_kg_per_m3": 2600, "L_m": 2.0, "width": 0.2,
      "slope_deg": 30, "material": "glass beads 2 mm", "citation": "Lab report 12",
      "sampling_rate_Hz": 5000, "source": "flume", "notes": null})",
                                   "meta.json");
  const CaseInputs c = m.ToCaseInputs();
  EXPECT_DOUBLE_EQ(c.h0_m, 0.08);
  EXPECT_DOUBLE_EQ(c.u0_m_per_s, 2.1);
  EXPECT_DOUBLE_EQ(c.alpha0_deg, 60);
  EXPECT_NEAR(c.n0, 0.4, 1e-12);  // 1 - 1560/2600
  EXPECT_EQ(c.width_m, 0.2);
  EXPECT_EQ(m.material, "glass beads 2 mm");
  const ConfigMap cfg = m.ToConfig();
  EXPECT_EQ(std::get<double>(cfg.at("meta.slope_deg")), 30.0);
  EXPECT_EQ(std::get<std::string>(cfg.at("meta.citation")), "Lab report 12");
  EXPECT_FALSE(cfg.contains("meta.rho_s_note"));
}

TEST(MetadataTest, TomlReadsTheSameKeys) {
  const auto m = ParseMetadataToml(
      "# flume 3\nh0_m = 0.08\nu0_m_per_s = 2.1 # PIV\n"
      "alpha0_deg = 90\nn0 = 0.42\nmaterial = \"sand \\\"A\\\"\"\n"
      "source = 'field'\nsampling_rate_Hz = 10_000\n",
      "meta.toml");
  EXPECT_EQ(m.h0_m, 0.08);
  EXPECT_EQ(m.n0, 0.42);
  EXPECT_EQ(m.alpha0_deg, 90.0);  // a TOML integer is a number
  EXPECT_EQ(m.material, "sand \"A\"");
  EXPECT_EQ(m.source, DatasetSource::kField);
  EXPECT_EQ(m.sampling_rate_Hz, 10000.0);
}

TEST(MetadataTest, TomlTablesGroupKeysAndMultiLineStringsAreText) {
  const auto m = ParseMetadataToml(
      "id = \"run 7\"\n"
      "[flow]\nh0_m = 0.08\nu0 = 2.1\nalpha0_deg = 60.0\n"
      "[material]\nn0 = 0.4\nrho_s_kg_per_m3 = 2650\n"
      "notes = \"\"\"\nfirst line\nsecond, \"quoted\" line\"\"\"\n"
      "[channel.geometry]\nwidth_m = 0.2\n",
      "meta.toml");
  const CaseInputs c = m.ToCaseInputs();
  EXPECT_EQ(c.h0_m, 0.08);
  EXPECT_EQ(c.u0_m_per_s, 2.1);
  EXPECT_EQ(c.n0, 0.4);
  EXPECT_EQ(c.rho_s_kg_per_m3, 2650.0);
  EXPECT_EQ(c.width_m, 0.2);
  EXPECT_EQ(m.id, "run 7");
  EXPECT_EQ(m.notes, "first line\nsecond, \"quoted\" line");
}

std::string TomlError(const std::string& text) {
  try {
    ParseMetadataToml(text, "meta.toml").ToCaseInputs();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  return "no error";
}

TEST(MetadataTest, TomlErrorsNameTheKeyAndTheLine) {
  EXPECT_THAT(TomlError("h0_m = 1\n[case]\nh0 = 2\n"), HasSubstr(": h0_m is given twice"));
  EXPECT_EQ(TomlError("h0_m = \"0.1 m\"\n"),
            "meta.toml:1: h0_m = \"0.1 m\"; must be a number (SI unit: h0_m)");
  EXPECT_EQ(TomlError("h0_m = 0.1\nu0 = [1, 2]\n"),
            "meta.toml:2: u0 is an array; must be a number or text (SI unit in the key name)");
  EXPECT_EQ(TomlError("h0_m = true\n"),
            "meta.toml:1: h0_m is a boolean; must be a number or text (SI unit in the key name)");
  EXPECT_EQ(TomlError("h0_m = inf\n"), "meta.toml:1: h0_m: must be finite");
  EXPECT_THAT(TomlError("[flow]\nhO_m = 0.1\n"),
              HasSubstr("meta.toml:2: unknown key \"hO_m\"; known keys: h0_m, u0_m_per_s"));
  EXPECT_EQ(TomlError("h0 = 0.1\nu0 = 2\nalpha0 = 120\nn0 = 0.4\n"),
            "meta.toml: alpha0 = 120; must be in (0, 90] (front inclination from the horizontal, "
            "degrees)");
  EXPECT_THAT(TomlError("h0_m = 0.1\nu0 = \n"), HasSubstr("meta.toml:2: not valid TOML ("));
}

TEST(MetadataTest, MissingRequiredFieldsAreEachNamed) {
  EXPECT_EQ(MetaError(R"({"L_m": 3})"),
            "meta.json: missing h0_m (flow height, m); missing u0_m_per_s (impact velocity, "
            "m/s); missing alpha0_deg (front inclination from the horizontal, deg); missing n0 "
            "(porosity; or bulk_density_kg_per_m3 with rho_s_kg_per_m3)");
  EXPECT_EQ(MetaError(R"({"h0": 0.1, "u0": 2, "alpha0": 45, "bulk_density": 1500})"),
            "meta.json: missing rho_s_kg_per_m3 (grain density, needed with "
            "bulk_density_kg_per_m3 to give n0)");
}

TEST(MetadataTest, OutOfRangeValuesNameFieldAndRange) {
  EXPECT_EQ(MetaError(R"({"h0": 0.1, "u0": 2, "alpha0": 120, "n0": 0.4})"),
            "meta.json: alpha0 = 120; must be in (0, 90] (front inclination from the horizontal, "
            "degrees)");
  EXPECT_EQ(MetaError(R"({"h0": -0.1, "u0": 2, "alpha0": 60, "n0": 1.4, "slope": 95})"),
            "meta.json: h0 = -0.1; must be a finite number > 0 (flow height, m); n0 = 1.4; must "
            "be in (0, 1) (porosity); slope_deg = 95; must be in [0, 90) (channel slope, deg)");
  EXPECT_EQ(MetaError(R"({"h0": 0.1, "u0": 2, "alpha0": 60, "bulk_density": 3000, "rho_s": 2600})"),
            "meta.json: bulk_density_kg_per_m3 = 3000; must be in (0, rho_s_kg_per_m3 = 2600)");
  EXPECT_EQ(MetaError(R"({"h0": 0.1, "u0": 2, "alpha0": 60, "n0": 0.4, "width_m": 0})"),
            "meta.json: width_m = 0; must be > 0 (channel width, m)");
}

TEST(MetadataTest, TyposAndWrongTypesAreErrors) {
  EXPECT_THAT(MetaError(R"({"hO_m": 0.1})"),
              HasSubstr("meta.json: unknown key \"hO_m\"; known keys: h0_m, u0_m_per_s"));
  EXPECT_EQ(MetaError(R"({"h0_m": "0.1 m"})"),
            "meta.json: h0_m = \"0.1 m\"; must be a number (SI unit: h0_m)");
  EXPECT_EQ(MetaError(R"({"h0_m": 0.1, "h0": 0.2})"), "meta.json: h0_m is given twice");
  EXPECT_EQ(MetaError(R"({"source": "dem"})"),
            "meta.json: source = \"dem\"; must be \"flume\" or \"field\"");
  EXPECT_EQ(MetaError("{\"h0_m\": 0.1,"), "meta.json: not valid JSON (byte 14)");  // end of input;
}

TEST(MetadataTest, FlagsWinOverTheFile) {
  auto file = ParseMetadataJson(R"({"h0": 0.1, "u0": 2, "alpha0": 60, "n0": 0.4})", "m.json");
  MeasurementMetadata flags;
  flags.u0_m_per_s = 3.0;
  const auto merged = MergeMetadata(file, flags);
  EXPECT_EQ(merged.u0_m_per_s, 3.0);
  EXPECT_EQ(merged.h0_m, 0.1);
}

// A load-cell record: 0.3 kN/m tare + noise until the impact at 0.25 s,
// then a 10 kN/m plateau with a 200 Hz ripple; 2 kHz sampling.
std::string LoadCellCsv() {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::ostringstream s;
  s.precision(12);
  s << "# DEM-free synthetic record for tests\nt_ms,force_N_per_m\n";
  for (int i = 0; i < 1000; ++i) {
    const double t = 0.5 * i * 1e-3;  // s
    double f = 0.3 + noise(rng);
    if (t >= 0.25) f += 10.0 + 0.5 * std::sin(2 * std::numbers::pi * 200 * t);
    s << 0.5 * i << "," << f * 1000.0 << "\n";
  }
  return s.str();
}

MeasurementMetadata FlumeMeta() {
  return ParseMetadataJson(R"({"h0": 0.08, "u0": 2.1, "alpha0": 60, "n0": 0.4, "width": 0.2,
                               "material": "glass beads"})",
                           "meta.json");
}

TEST(IngestTest, PipelineRecordsEveryStepAndKeepsTheRaw) {
  const MeasurementTable table = ParseMeasurementCsv(LoadCellCsv(), "cell.csv", {});
  PreprocessOptions pre;
  pre.baseline_end_s = 0.2;
  pre.detect_onset = true;
  pre.lowpass_cutoff_Hz = 50.0;
  pre.lowpass_order = 4;
  pre.resample_dt_s = 1e-3;
  const Dataset ds = BuildMeasurementDataset(table, FlumeMeta(), pre, "flume-1");
  EXPECT_EQ(ds.source, DatasetSource::kFlume);
  ASSERT_EQ(ds.provenance.size(), 5u);
  EXPECT_EQ(ds.provenance[0].step, "read_csv");
  EXPECT_EQ(ds.provenance[1].step, "baseline_removal");
  EXPECT_EQ(ds.provenance[2].step, "onset");
  EXPECT_EQ(ds.provenance[3].step, "lowpass");
  EXPECT_EQ(ds.provenance[4].step, "resample");
  EXPECT_NEAR(std::get<double>(ds.provenance[1].parameters.at("offset_kN_per_m")), 0.3, 0.005);
  EXPECT_NEAR(std::get<double>(ds.provenance[1].parameters.at("sigma_kN_per_m")), 0.02, 0.003);
  EXPECT_DOUBLE_EQ(std::get<double>(ds.provenance[2].parameters.at("onset_time_s")), 0.25);
  EXPECT_EQ(std::get<std::int64_t>(ds.provenance[2].parameters.at("trimmed_samples")), 500);
  EXPECT_DOUBLE_EQ(std::get<double>(ds.provenance[3].parameters.at("sample_rate_Hz")), 2000.0);
  // Processed: starts at the onset, 1 ms step, tare removed, ripple (200 Hz,
  // gain (tan(0.1 pi)/tan(0.025 pi))^-8 ~ 1e-5) gone.
  EXPECT_DOUBLE_EQ(ds.series.t_s.front(), 0.0);
  EXPECT_NEAR(ds.series.t_s[1], 1e-3, 1e-15);
  EXPECT_EQ(ds.series.t_s.size(), 250u);
  const auto& f = ds.series.Find(kForceChannel)->values;
  for (std::size_t i = 50; i < 200; ++i) EXPECT_NEAR(f[i], 10.0, 0.02) << i;
  // Raw: every sample as read, in kN/m, original times.
  ASSERT_TRUE(ds.raw_series.has_value());
  EXPECT_EQ(ds.raw_series->t_s.size(), 1000u);
  EXPECT_EQ(ds.raw_series->Find(kForceChannel)->source_unit, "N/m");
  EXPECT_NEAR(ds.raw_series->Find(kForceChannel)->values.front(), 0.3, 0.1);
  EXPECT_EQ(std::get<double>(ds.config.at("pre.lowpass_cutoff_Hz")), 50.0);
  EXPECT_EQ(std::get<std::string>(ds.config.at("csv.time_unit")), "ms");
  EXPECT_EQ(std::get<double>(ds.config.at("meta.h0_m")), 0.08);
}

TEST(IngestTest, NoProcessingStoresNoRawCopy) {
  MeasurementCsvOptions o;
  o.width_m = 0.5;
  const MeasurementTable table = ParseMeasurementCsv("t_s,force_kN\n0,1\n0.1,2\n", "c.csv", o);
  const Dataset ds = BuildMeasurementDataset(table, FlumeMeta(), {}, "");
  EXPECT_FALSE(ds.raw_series.has_value());
  EXPECT_EQ(ds.series.Find(kForceChannel)->values, (std::vector<double>{2.0, 4.0}));
  EXPECT_EQ(ds.id, "measurement");
}

TEST(IngestTest, PreprocessingErrors) {
  const MeasurementTable table = ParseMeasurementCsv(LoadCellCsv(), "cell.csv", {});
  PreprocessOptions pre;
  pre.detect_onset = true;
  EXPECT_THAT(
      [&] { BuildMeasurementDataset(table, FlumeMeta(), pre, "x"); },
      testing::ThrowsMessage<InputError>(HasSubstr("onset detection needs a baseline window")));
  pre.baseline_end_s = 0.2;
  pre.onset_k_sigma = 1000;  // threshold 20 kN/m: never reached
  EXPECT_THAT([&] { BuildMeasurementDataset(table, FlumeMeta(), pre, "x"); },
              testing::ThrowsMessage<InputError>(
                  HasSubstr("no impact onset: the force never stays above")));
  PreprocessOptions lp;
  lp.lowpass_cutoff_Hz = 1500;  // above Nyquist of 2 kHz sampling
  EXPECT_THAT([&] { BuildMeasurementDataset(table, FlumeMeta(), lp, "x"); },
              testing::ThrowsMessage<InputError>(
                  HasSubstr("lowpass cutoff = 1500 Hz; must be in (0, 1000)")));
}

TEST(IngestTest, SamplingRateMustMatchTheRecord) {
  const MeasurementTable table = ParseMeasurementCsv(LoadCellCsv(), "cell.csv", {});  // 2 kHz
  MeasurementMetadata meta = FlumeMeta();
  meta.sampling_rate_Hz = 2000;
  EXPECT_NO_THROW(BuildMeasurementDataset(table, meta, {}, "x"));
  meta.sampling_rate_Hz = 2;  // as if the ms column had been read as s
  EXPECT_THAT([&] { BuildMeasurementDataset(table, meta, {}, "x"); },
              testing::ThrowsMessage<InputError>(
                  "meta.json: sampling_rate_Hz = 2 but the record's mean step 0.0005 s gives "
                  "2000 Hz (within 1 % expected); check the time unit"));
}

class IngestFileTest : public test_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
  }
};

TEST_F(IngestFileTest, WritesADatasetThatReadsBack) {
  std::ofstream(dir_ / "cell.csv") << "t_s,force_N\n0,10\n0.001,30\n0.002,20\n";
  std::ofstream(dir_ / "cell.json") << R"({"h0": 0.08, "u0": 2.1, "alpha0": 60, "n0": 0.4,
                                          "width_m": 0.2, "source": "field"})";
  const auto meta = ReadMetadataFile(dir_ / "cell.json");
  const Dataset written = IngestMeasurement(dir_ / "cell.csv", {}, meta, {}, dir_ / "cell.h5");
  const Dataset back = ReadDataset(dir_ / "cell.h5");
  EXPECT_EQ(back.source, DatasetSource::kField);
  EXPECT_EQ(back.id, "cell");
  EXPECT_EQ(back.series, written.series);
  EXPECT_EQ(back.series.Find(kForceChannel)->values, (std::vector<double>{0.05, 0.15, 0.1}));
  EXPECT_EQ(back.provenance, written.provenance);
  EXPECT_EQ(back.config, written.config);
}

TEST_F(IngestFileTest, BadInputLeavesNoOutputFile) {
  std::ofstream(dir_ / "bad.csv") << "t_s,force_kN_per_m\n0,1\n0.001,x\n";
  const auto meta = ParseMetadataJson(R"({"h0": 0.08, "u0": 2.1, "alpha0": 60, "n0": 0.4})", "m");
  EXPECT_THROW(IngestMeasurement(dir_ / "bad.csv", {}, meta, {}, dir_ / "bad.h5"), InputError);
  auto bad_meta = meta;
  bad_meta.n0 = 1.5;
  std::ofstream(dir_ / "good.csv") << "t_s,force_kN_per_m\n0,1\n0.001,2\n";
  EXPECT_THAT([&] { IngestMeasurement(dir_ / "good.csv", {}, bad_meta, {}, dir_ / "g.h5"); },
              testing::ThrowsMessage<InputError>(HasSubstr("m: n0 = 1.5; must be in (0, 1)")));
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir_)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"bad.csv", "good.csv"}));
}

}  // namespace
}  // namespace impactfit::data
