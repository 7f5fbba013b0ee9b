// Issue #4, "Done when" (second bullet): the trends of the paper's Fig. 6 hold
// on the campaign, checked on a small quick-preset subset of
// data/campaigns/paper80.csv run through the CLI exactly as a user would:
//
//   impactfit campaign paper80.csv --preset quick --cases <below> --jobs 2 --threads 1 -o DIR
//   impactfit extract DIR/<id>.h5 ... -o features.csv
//
// Quantities: f_max = the largest recorded sample of f(t) (5 ms averages at
// quick); t_p = the first-peak time of `impactfit extract` (fit/
// features_extract.h: first maximum above half the global one followed by a
// 20 % drop, vertex of a parabola through its top); f_res and h_res = the
// means over the at-rest window (extract).
//
// Subset (reference T01 = C23: h0 3, alpha0 60, n0 0.45, L 60, u0 8):
//   u0 series     C21, C22, C23, C24   u0 = 2, 4, 8, 12 m/s
//   alpha0 series C19, C23, C27, C31   alpha0 = 40, 60, 80, 90 deg
//   h0 series     C23, C39, C55        h0 = 3, 4, 5 m (h0 = 2 m left out: its
//                                      quick rows cost 3-9x a reference run)
//   L series      C66, C67, C23, C68   L = 15, 30, 60, 120 m
// Measured values and the command: docs/campaign.md, "Fig. 6 trends".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "cli_fixture.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/data/paths.h"

namespace impactfit::testing_cli {
namespace {

struct Row {
  double f_max = NAN, t_p = NAN, f_res = NAN, h_res = NAN;
};

class Fig6Trends : public CliFixture {
 protected:
  std::map<std::string, Row> RunCases(const std::vector<std::string>& ids) {
    std::string list;
    for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
    const fs::path out = dir_ / "runs";
    const Result r = Run("campaign " + data::DefaultCampaignPath().string() +
                         " --preset quick --jobs 2 --threads 1 --seed 1 --cases " + list +
                         " -o " + out.string());
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    std::string files;
    for (const auto& id : ids) files += " " + (out / (id + ".h5")).string();
    const fs::path features = out / "features.csv";
    const Result e = Run("extract" + files + " -o " + features.string());
    EXPECT_EQ(e.code, 0) << e.out << e.err;
    std::map<std::string, Row> rows;
    for (const auto& f : data::ReadFeaturesCsv(features)) {
      Row& row = rows[f.id];
      row.t_p = f.t_p_s.value;
      row.f_res = f.f_res_kN_per_m.value;
      row.h_res = f.h_res_m.value;
    }
    for (const auto& id : ids) {
      const data::Dataset ds = data::ReadDataset(out / (id + ".h5"));
      const data::Channel* force = ds.series.Find(data::kForceChannel);
      EXPECT_NE(force, nullptr) << id;
      if (force != nullptr)
        rows[id].f_max = *std::max_element(force->values.begin(), force->values.end());
      EXPECT_NE(ds.stop_reason, "blow-up") << id;
    }
    return rows;
  }
};

// Seed scatter of the reference case C23 at quick, measured with
//   impactfit campaign data/campaigns/paper80.csv --preset quick --cases C23
//     --threads 1 --seed S -o seedS          (S = 1..5), then `impactfit extract`:
//   f_res = 460.1, 560.1, 417.7, 430.6, 446.9 kN/m: mean 463, sd 56.6 (12.2 %)
//   f_max = 2596, 2348, 1440, 1806, 1944 kN/m (sd ~22 %)
//   t_p   = 0.067, 0.102, 0.061, 0.042, 0.055 s: sd 0.022 s
//   h_res = 3.69, 4.12, 4.22, 3.54, 4.38 m: sd 0.36 m (9 %)
// and of C19 (alpha0 40, seeds 1..3): t_p = 0.070, 0.111, 0.086 s (sd 0.021 s).
// The L check compares two single runs, so the scatter of their ratio is
// sqrt(2) x 12.2 % = 17.3 %; the tolerance is two of those (a 95 % band).
constexpr double kFresSeedSigmaRel = 0.122;
constexpr double kFresRatioTolerance = 2.0 * 1.4142 * kFresSeedSigmaRel;  // 0.345

TEST_F(Fig6Trends, HoldOnAQuickSubsetOfTheCampaign) {
  const std::vector<std::string> ids = {"C21", "C22", "C23", "C24", "C19", "C27", "C31",
                                        "C39", "C55", "C66", "C67", "C68"};
  // One seed (1) per case: every trend below holds on it, but not every step
  // is resolved beyond the seed scatter above (docs/campaign.md, "Fig. 6
  // trends", lists each margin): t_p between alpha0 40, 60 and 80 deg (3 and
  // 16 ms apart, sd 21-22 ms) and between u0 8 and 12 (15 ms), and f_res
  // between h0 4 and 5 m (125 kN/m, ~1 sd of a difference), are regression
  // checks of this seed, not resolved trends. Resolving them needs several
  // seeds per case (about 3x this test's cost) or a finer preset.
  const auto r = RunCases(ids);
  auto print = [&r](const std::string& id) {
    const Row& x = r.at(id);
    return id + ": f_max " + std::to_string(x.f_max) + " t_p " + std::to_string(x.t_p) +
           " f_res " + std::to_string(x.f_res) + " h_res " + std::to_string(x.h_res);
  };
  std::string all;
  for (const auto& id : ids) all += print(id) + "\n";
  std::cout << all;  // the measured values, for docs/campaign.md

  // Larger u0: f_max rises and t_p falls (each step of the series).
  const std::vector<std::string> u0 = {"C21", "C22", "C23", "C24"};
  for (std::size_t i = 1; i < u0.size(); ++i) {
    EXPECT_GT(r.at(u0[i]).f_max, r.at(u0[i - 1]).f_max) << all;
    EXPECT_LT(r.at(u0[i]).t_p, r.at(u0[i - 1]).t_p) << all;
  }
  // Larger alpha0: f_max rises and t_p falls.
  const std::vector<std::string> alpha0 = {"C19", "C23", "C27", "C31"};
  for (std::size_t i = 1; i < alpha0.size(); ++i) {
    EXPECT_GT(r.at(alpha0[i]).f_max, r.at(alpha0[i - 1]).f_max) << all;
    EXPECT_LT(r.at(alpha0[i]).t_p, r.at(alpha0[i - 1]).t_p) << all;
  }
  // f_res and h_res rise with h0.
  const std::vector<std::string> h0 = {"C23", "C39", "C55"};
  for (std::size_t i = 1; i < h0.size(); ++i) {
    EXPECT_GT(r.at(h0[i]).f_res, r.at(h0[i - 1]).f_res) << all;
    EXPECT_GT(r.at(h0[i]).h_res, r.at(h0[i - 1]).h_res) << all;
  }
  // Beyond L = 30 m the residual force no longer depends on L: L = 30 and
  // 120 m within the seed-scatter band of L = 60 m; below it, it does (L = 15 m well
  // under L = 30 m), so the check can tell the two regimes apart.
  const double ref = r.at("C23").f_res;
  const double tol = kFresRatioTolerance;
  EXPECT_NEAR(r.at("C67").f_res / ref, 1.0, tol) << all;
  EXPECT_NEAR(r.at("C68").f_res / ref, 1.0, tol) << all;
  EXPECT_LT(r.at("C66").f_res / ref, 1.0 - tol) << all;
}

}  // namespace
}  // namespace impactfit::testing_cli
