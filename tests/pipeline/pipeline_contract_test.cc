// The pipeline's small contracts: the run record (stop reason text, t_rest,
// u_m) written and read back, the dataset -> record conversion, the plan
// figures table, the one integer option parser and the one number formatter.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "impactfit/core/format.h"
#include "impactfit/impact/presets.h"
#include "impactfit/pipeline/campaign_plan.h"
#include "impactfit/pipeline/option_values.h"
#include "impactfit/pipeline/plan_figures.h"
#include "impactfit/pipeline/run_record.h"

namespace impactfit::pipeline {
namespace {

TEST(RunRecord, StopReasonTextIsTheFileFormat) {
  // The strings in the datasets are a public format: exactly these.
  EXPECT_EQ(StopReasonFromString("time limit"), dem::StopReason::kTimeLimit);
  EXPECT_EQ(StopReasonFromString("at rest"), dem::StopReason::kAtRest);
  EXPECT_EQ(StopReasonFromString("blow-up"), dem::StopReason::kBlowUp);
  EXPECT_FALSE(StopReasonFromString(""));
  EXPECT_FALSE(StopReasonFromString("At rest"));
  for (const dem::StopReason r :
       {dem::StopReason::kTimeLimit, dem::StopReason::kAtRest, dem::StopReason::kBlowUp})
    EXPECT_EQ(StopReasonFromString(dem::ToString(r)), r);
}

TEST(RunRecord, WrittenAndReadBack) {
  data::Dataset ds;
  RunRecord r;
  r.stop_reason = dem::StopReason::kAtRest;
  r.t_rest_s = 2.5;
  r.u_m_m_per_s = 173.25;
  r.u_m_source = "--um";
  WriteRunRecord(r, &ds);
  EXPECT_EQ(ds.stop_reason, "at rest");
  EXPECT_EQ(std::get<double>(ds.config.at("t_rest_s")), 2.5);
  EXPECT_EQ(std::get<double>(ds.config.at("u_m_m_per_s")), 173.25);
  EXPECT_EQ(std::get<std::string>(ds.config.at("u_m_source")), "--um");
  const RunRecord back = ReadRunRecord(ds);
  EXPECT_EQ(back.stop_reason, dem::StopReason::kAtRest);
  EXPECT_EQ(back.t_rest_s, 2.5);
  EXPECT_EQ(back.u_m_m_per_s, 173.25);
  EXPECT_EQ(back.u_m_source, "--um");
  EXPECT_FALSE(back.BlewUp());

  // No u_m: no source either; a blow-up has no t_rest.
  data::Dataset blown;
  RunRecord b;
  b.stop_reason = dem::StopReason::kBlowUp;
  b.u_m_source = "ignored without u_m";
  WriteRunRecord(b, &blown);
  EXPECT_EQ(blown.stop_reason, "blow-up");
  EXPECT_TRUE(blown.config.empty());
  EXPECT_TRUE(ReadRunRecord(blown).BlewUp());
}

TEST(RunRecord, ImpactRecordOfADataset) {
  data::Dataset ds;
  ds.id = "C01";
  ds.source = data::DatasetSource::kDem;
  ds.inputs.h0_m = 2;
  ds.inputs.alpha0_deg = 60;
  ds.inputs.u0_m_per_s = 8;
  ds.inputs.n0 = 0.45;
  ds.inputs.L_m = 40;
  ds.series.t_s = {0.0, 0.1, 0.2};
  data::Channel force;
  force.name = data::kForceChannel;
  force.unit = "kN/m";
  force.values = {1.0, 3.0, 2.0};
  ds.series.channels.push_back(force);
  RunRecord r;
  r.stop_reason = dem::StopReason::kTimeLimit;
  WriteRunRecord(r, &ds);
  const fit::ImpactRecord rec = ImpactRecordOf(ds, "runs/C01.h5", 160.0);
  EXPECT_EQ(rec.id, "C01");
  EXPECT_EQ(rec.impact.h0_m, 2.0);
  EXPECT_EQ(rec.f_kN_per_m, (std::vector<double>{1.0, 3.0, 2.0}));
  EXPECT_TRUE(rec.h_m.empty());
  ASSERT_TRUE(rec.came_to_rest);
  EXPECT_FALSE(*rec.came_to_rest);
  EXPECT_FALSE(rec.t_rest_s);
  EXPECT_EQ(rec.u_m_m_per_s, 160.0);  // the default: the run recorded none

  ds.series.channels.clear();
  EXPECT_THROW(ImpactRecordOf(ds, "runs/C01.h5", 160.0), InputError);
}

TEST(PlanFigures, OneRowPerPresetInTheirOrder) {
  const auto& presets = impact::Presets();
  ASSERT_EQ(std::size(kPlanFigures), presets.size());
  for (std::size_t i = 0; i < presets.size(); ++i) {
    EXPECT_EQ(kPlanFigures[i].preset, presets[i].name);
    EXPECT_GT(kPlanFigures[i].ns_per_particle_step, 0.0);
    EXPECT_GT(kPlanFigures[i].steps_ratio, 0.0);
    EXPECT_LE(kPlanFigures[i].steps_ratio, 1.0);
    const CampaignPlanOptions o = DefaultPlanOptions(presets[i].name);
    EXPECT_EQ(o.ns_per_particle_step, kPlanFigures[i].ns_per_particle_step);
    EXPECT_EQ(o.steps_ratio, kPlanFigures[i].steps_ratio);
  }
  // The struct's defaults and an unknown name: the first row's.
  const CampaignPlanOptions unknown = DefaultPlanOptions("no such preset"), plain;
  EXPECT_EQ(unknown.ns_per_particle_step, kPlanFigures[0].ns_per_particle_step);
  EXPECT_EQ(plain.ns_per_particle_step, kPlanFigures[0].ns_per_particle_step);
  EXPECT_EQ(plain.steps_ratio, kPlanFigures[0].steps_ratio);
}

TEST(OptionValues, OneIntegerParserOneMessageShape) {
  Violations v;
  EXPECT_EQ(ParseIntegerOption("--threads", "12", 0, 1024, &v), 12);
  EXPECT_EQ(ParseIntegerOption("--threads", "", 0, 1024, &v), std::nullopt);  // absent
  EXPECT_TRUE(v.empty());
  for (const char* bad : {"two", "1.5", "1e3", "-1", "1025", " 3", "3 "})
    EXPECT_EQ(ParseIntegerOption("--threads", bad, 0, 1024, &v), std::nullopt) << bad;
  ASSERT_EQ(v.messages().size(), 7u);
  EXPECT_EQ(v.messages()[0], "--threads = 'two'; must be an integer in [0, 1024]");
  EXPECT_EQ(v.messages()[4], "--threads = '1025'; must be an integer in [0, 1024]");
  Violations j;
  ParseIntegerOption("--jobs", "0", 1, 1024, &j, "auto or ");
  ASSERT_EQ(j.messages().size(), 1u);
  EXPECT_EQ(j.messages()[0], "--jobs = '0'; must be auto or an integer in [1, 1024]");
  Violations r;
  EXPECT_EQ(RequireIntegerOption("--verify", "", 0, 80, &r), std::nullopt);
  ASSERT_EQ(r.messages().size(), 1u);
  EXPECT_EQ(r.messages()[0], "--verify = ''; must be an integer in [0, 80]");
}

TEST(FormatNumber, ShortestOrSignificantDigits) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(1e-5), "1e-05");
  EXPECT_EQ(FormatNumber(1234.5), "1234.5");
  EXPECT_EQ(FormatNumber(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(FormatNumber(1.0 / 3.0, 6), "0.333333");
  EXPECT_EQ(FormatNumber(1e6, 6), "1e+06");
  EXPECT_EQ(FormatNumber(123456.0, 4), "1.235e+05");
  EXPECT_EQ(FormatNumber(0.1, 17), "0.10000000000000001");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity(), 6), "inf");
}

}  // namespace
}  // namespace impactfit::pipeline
