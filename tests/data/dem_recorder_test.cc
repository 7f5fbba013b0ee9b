// data/dem_recorder.h: the record sink that turns the engine's samples
// (dem::RecordSink) into a dataset's channels: one time per sample at its
// interval's midpoint, the obstacle force per unit width in kN/m, the named
// probes, the energy audit relative to the work put in, the wall force
// vectors; readings of other walls and probes ignored. The series it
// collects is written as a dataset and read back unchanged.
#include "impactfit/data/dem_recorder.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "impactfit/data/dataset.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {

dem::ProbeReading Reading(const std::string& name, const std::string& quantity, std::array<double, 3> v,
                          int components = 1) {
  dem::ProbeReading r;
  r.name = name;
  r.quantity = quantity;
  r.components = components;
  r.value = v;
  return r;
}

dem::Sample SampleAt(std::int64_t i, double scale) {
  dem::Sample s;
  s.index = i;
  s.interval_s = 0.002;
  s.end_time_s = 0.002 * static_cast<double>(i + 1);
  s.steps_averaged = 40;
  s.readings = {Reading("base.force", "wall_force", {1.0 * scale, 2.0 * scale, -30.0 * scale}, 3),
                Reading("decoy.force", "wall_force", {9e9, 9e9, 9e9}, 3),
                Reading("obstacle.force", "wall_force", {-1500.0 * scale, 0.25, 4.0 * scale}, 3),
                Reading("height", "contact_height", {0.75 * scale, 0, 0}),
                Reading("other_height", "contact_height", {9e9, 0, 0}),
                Reading("coord", "coordination", {3.5 + scale, 0, 0}),
                Reading("kinetic_energy", "kinetic_energy", {1000.0 / scale, 0, 0})};
  s.energy.closure_error_J = 2.0 * scale;
  s.energy.gravity_work_J = 300.0 * scale;
  return s;
}

DemRecorder Recorder() { return DemRecorder(0.5, 100.0, "obstacle", "base", "height", "coord"); }

TEST(DemRecorder, ChannelsAreNamedWithUnitsAndComponents) {
  const DemRecorder r = Recorder();
  const auto& ch = r.series().channels;
  ASSERT_EQ(ch.size(), 7u);
  const std::vector<std::tuple<std::string, std::string, std::size_t>> expected = {
      {kForceChannel, "kN/m", 1},          {kContactHeightChannel, "m", 1},
      {kCoordinationChannel, "1", 1},      {kKineticEnergyChannel, "J", 1},
      {kEnergyAuditChannel, "1", 1},       {"obstacle_force_N", "N", 3},
      {"base_force_N", "N", 3}};
  for (std::size_t i = 0; i < ch.size(); ++i) {
    EXPECT_EQ(ch[i].name, std::get<0>(expected[i]));
    EXPECT_EQ(ch[i].unit, std::get<1>(expected[i]));
    EXPECT_EQ(ch[i].components, std::get<2>(expected[i]));
    EXPECT_TRUE(ch[i].values.empty());
  }
  EXPECT_EQ(r.samples(), 0u);
}

TEST(DemRecorder, EachSampleBecomesOneRowOfEveryChannel) {
  DemRecorder r = Recorder();
  r.OnSample(SampleAt(0, 1.0));
  r.OnSample(SampleAt(1, 2.0));
  ASSERT_EQ(r.samples(), 2u);
  const TimeSeries& s = r.series();
  // Stamped at the middle of each interval.
  EXPECT_DOUBLE_EQ(s.t_s[0], 0.001);
  EXPECT_DOUBLE_EQ(s.t_s[1], 0.003);
  // x force of the obstacle over the 0.5 m width, in kN/m.
  EXPECT_DOUBLE_EQ(s.Find(kForceChannel)->values[0], -1500.0 / 0.5 / 1000.0);
  EXPECT_DOUBLE_EQ(s.Find(kForceChannel)->values[1], -3000.0 / 0.5 / 1000.0);
  EXPECT_EQ(s.Find(kContactHeightChannel)->values, (std::vector<double>{0.75, 1.5}));
  EXPECT_EQ(s.Find(kCoordinationChannel)->values, (std::vector<double>{4.5, 5.5}));
  EXPECT_EQ(s.Find(kKineticEnergyChannel)->values, (std::vector<double>{1000.0, 500.0}));
  // Closure error over (gravity work + initial kinetic energy of 100 J).
  EXPECT_DOUBLE_EQ(s.Find(kEnergyAuditChannel)->values[0], 2.0 / 400.0);
  EXPECT_DOUBLE_EQ(s.Find(kEnergyAuditChannel)->values[1], 4.0 / 700.0);
  EXPECT_EQ(s.Find("obstacle_force_N")->values,
            (std::vector<double>{-1500.0, 0.25, 4.0, -3000.0, 0.25, 8.0}));
  EXPECT_EQ(s.Find("base_force_N")->values, (std::vector<double>{1.0, 2.0, -30.0, 2.0, 4.0, -60.0}));
  EXPECT_DOUBLE_EQ(r.last_force_kN_per_m(), -6.0);
  EXPECT_DOUBLE_EQ(r.last_energy_audit_error(), 4.0 / 700.0);
}

TEST(DemRecorder, MissingReadingsAreZeroAndNoWorkGivesNoAudit) {
  DemRecorder r(1.0, 0.0, "obstacle", "base", "height", "coord");
  dem::Sample s;
  s.interval_s = 0.01;
  s.end_time_s = 0.01;
  s.energy.closure_error_J = 5.0;  // nothing put in: no relative error to speak of
  r.OnSample(s);
  const TimeSeries& t = r.series();
  for (const auto& c : t.channels) {
    ASSERT_EQ(c.values.size(), c.components) << c.name;
    for (double v : c.values) EXPECT_EQ(v, 0.0) << c.name;
  }
  EXPECT_EQ(r.last_energy_audit_error(), 0.0);
}

TEST(DemRecorder, RecordedSeriesIsWrittenAndReadBackUnchanged) {
  DemRecorder r = Recorder();
  for (int i = 0; i < 5; ++i) r.OnSample(SampleAt(i, 1.0 + 0.1 * i));
  Dataset ds;
  ds.id = "R1";
  ds.source = DatasetSource::kDem;
  ds.inputs.h0_m = 3;
  ds.inputs.alpha0_deg = 60;
  ds.inputs.u0_m_per_s = 8;
  ds.inputs.n0 = 0.45;
  ds.inputs.L_m = 60;
  ds.stop_reason = "time limit";
  ds.series = r.series();
  const test_support::TempDir dir;
  WriteDataset(dir / "r.h5", ds);
  const Dataset back = ReadDataset(dir / "r.h5");
  EXPECT_EQ(back.series, r.series());
}

}  // namespace
}  // namespace impactfit::data
