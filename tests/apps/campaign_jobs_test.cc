// `campaign --jobs auto` (pipeline/campaign.h, kWideCaseParticles): which cases
// run alone on all cores, on how many threads, and that the schedule changes
// no result (the engine is bitwise the same for any thread count).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "impactfit/pipeline/campaign.h"
#include "impactfit/pipeline/campaign_run.h"
#include "impactfit/core/error.h"
#include "impactfit/data/dataset.h"
#include "support/temp_dir.h"

namespace impactfit::pipeline {
namespace {
namespace fs = std::filesystem;

int Cores() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

class CampaignJobs : public test_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    // Two tiny cases of different sizes (L 3 m and 6 m at D = 0.15 m).
    std::ofstream(dir_ / "c.csv") << "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n"
                                     "S1,A,1,60,3,0.45,4,\n"
                                     "S2,A,1,60,6,0.45,4,\n";
  }
  CampaignConfig Config(const std::string& jobs, const std::string& out) const {
    CampaignConfig c;
    c.file = (dir_ / "c.csv").string();
    c.output = (dir_ / out).string();
    c.jobs = jobs;
    c.run.D = "0.15";
    c.run.t_end = "0.02";
    c.run.output_interval = "0.001";
    c.run.um = "150";
    return c;
  }
};

TEST_F(CampaignJobs, AutoRunsTheLargeCasesAloneOnAllCoresAndTheOthersOnePerCore) {
  CampaignConfig cfg = Config("auto", "out");
  const CampaignSetup plain = PrepareCampaign(cfg);
  ASSERT_EQ(plain.cases.size(), 2u);
  const double small = plain.costs[0].particles, large = plain.costs[1].particles;
  ASSERT_LT(small, large);
  // The default threshold is far above these tiny cases: none is wide.
  EXPECT_EQ(plain.wide, (std::vector<bool>{false, false}));
  EXPECT_EQ(plain.jobs, Cores());
  EXPECT_EQ(plain.threads, 1);

  cfg.wide_particles = large;  // S2 (exactly at the threshold) is wide, S1 not
  const CampaignSetup s = PrepareCampaign(cfg);
  EXPECT_EQ(s.jobs, Cores());
  EXPECT_EQ(s.threads, 1);
  EXPECT_EQ(s.plans[0].settings.engine.threads, 1);
  if (Cores() > 1) {
    EXPECT_EQ(s.wide, (std::vector<bool>{false, true}));
    EXPECT_EQ(s.jobs, Cores());  // a wide case's threads: all the slots
    EXPECT_EQ(s.plans[1].settings.engine.threads, Cores());
    EXPECT_EQ(s.plans[1].request.threads, Cores());
    EXPECT_EQ(s.SlotsOf(1), Cores());  // task 1 = case S2 (no confined test: --um)
    EXPECT_EQ(s.SlotsOf(0), 1);
    EXPECT_NE(s.Runners().find("--jobs auto: 1 case(s) of >= "), std::string::npos) << s.Runners();
  } else {
    EXPECT_EQ(s.wide, (std::vector<bool>{false, false}));  // one core: nothing to widen
  }

  // --threads T: auto means cores / T jobs of T threads, none wide.
  cfg.run.threads = "1";
  const CampaignSetup t = PrepareCampaign(cfg);
  EXPECT_EQ(t.wide, (std::vector<bool>{false, false}));
  EXPECT_EQ(t.jobs, Cores());
  EXPECT_EQ(t.plans[1].settings.engine.threads, 1);

  // A number keeps its meaning: N at once, cores / N threads each, none wide.
  CampaignConfig one = Config("1", "out");
  one.wide_particles = large;
  const CampaignSetup n = PrepareCampaign(one);
  EXPECT_EQ(n.wide, (std::vector<bool>{false, false}));
  EXPECT_EQ(n.jobs, 1);
  EXPECT_EQ(n.threads, Cores());
  EXPECT_EQ(n.Runners(), "1 job(s) x " + std::to_string(Cores()) + " thread(s)");

  CampaignConfig bad = Config("two", "out");
  try {
    PrepareCampaign(bad);
    FAIL() << "--jobs two accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--jobs = 'two'; must be auto or an integer in [1, 1024]"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(CampaignJobs, AutoGivesTheSameDatasetsAsOneJobOnAllCores) {
  CampaignConfig a = Config("auto", "auto");
  a.wide_particles = PrepareCampaign(a).costs[1].particles;  // S2 wide, S1 narrow
  ASSERT_EQ(RunCampaign(a), 0);
  ASSERT_EQ(RunCampaign(Config("1", "one")), 0);
  for (const char* id : {"S1", "S2"}) {
    SCOPED_TRACE(id);
    const data::Dataset x = data::ReadDataset(dir_ / "auto" / (std::string(id) + ".h5"));
    const data::Dataset y = data::ReadDataset(dir_ / "one" / (std::string(id) + ".h5"));
    // The thread count each ran on, as recorded...
    const auto threads = std::get<std::int64_t>(x.config.at("threads"));
    const bool wide = std::string(id) == "S2" && Cores() > 1;
    EXPECT_EQ(threads, wide ? Cores() : 1);
    EXPECT_EQ(std::get<std::int64_t>(y.config.at("threads")), Cores());
    // ... and nothing else differs.
    EXPECT_GT(x.series.t_s.size(), 10u);
    EXPECT_EQ(x.series, y.series);
    EXPECT_EQ(x.h_res_m, y.h_res_m);
    EXPECT_EQ(x.deposit, y.deposit);
    EXPECT_EQ(x.packing, y.packing);
    EXPECT_EQ(x.stop_reason, y.stop_reason);
  }
}

}  // namespace
}  // namespace impactfit::pipeline
