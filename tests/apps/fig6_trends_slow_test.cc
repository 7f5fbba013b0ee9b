// The trends of the paper's Fig. 6 hold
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
//   L series      C66, C67, C23, C68   L = 15, 30, 60, 120 m, seeds 1-5 (the
//                                      f_res plateau is a statement about
//                                      means: one quick run of C23 scatters 14 %)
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
  std::map<std::string, Row> RunCases(const std::vector<std::string>& ids, int seed) {
    std::string list;
    for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
    const fs::path out = dir_ / ("runs_seed" + std::to_string(seed));
    const Result r = Run("campaign " + data::DefaultCampaignPath().string() +
                         " --preset quick --jobs 2 --threads 1 --seed " + std::to_string(seed) +
                         " --cases " + list + " -o " + out.string());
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

// Seed scatter of f_res at quick, measured on the reference case C23 with
//   impactfit simulate --case C23 --preset quick --threads 1 --seed S   (S = 1..5)
// (f_res = 470.5, 534.5, 383.8, 385.5, 440.6 kN/m: mean 443.0, sd 63.1, i.e.
// 14.3 %, at the quick preset's earlier time-step safety 0.25; at
// its current 0.3 the same seeds give 487.7, 508.0, 345.2, 385.1,
// 415.2: sd 16.0 %, and the tighter 14.3 % band is kept; docs/campaign.md
// "Fig. 6 trends"). The L checks compare means over
// seeds 1-5 of two cases, so the scatter of their ratio is
// sqrt(2) x sigma / sqrt(5); the tolerance is two of those (a 95 % band):
// 1.265 sigma.
constexpr double kFresSeedSigmaRel = 0.143;
constexpr int kLSeeds = 5;
const double kFresMeanRatioTolerance = 2.0 * std::sqrt(2.0 / kLSeeds) * kFresSeedSigmaRel;  // 0.181

TEST_F(Fig6Trends, HoldOnAQuickSubsetOfTheCampaign) {
  const std::vector<std::string> ids = {"C21", "C22", "C23", "C24", "C19", "C27", "C31",
                                        "C39", "C55", "C66", "C67", "C68"};
  // One seed (1) per case for the u0, alpha0 and h0 series: every trend there
  // holds on it, but not every step is resolved beyond the seed scatter
  // (docs/campaign.md, "Fig. 6 trends", lists each margin): t_p between
  // alpha0 40, 60 and 80 deg (3 and 16 ms apart, sd 21-22 ms) and between u0
  // 8 and 12 (15 ms), and f_res between h0 4 and 5 m (119 kN/m, ~1 sd of a
  // difference), are regression checks of this seed, not resolved trends.
  // Resolving them needs several seeds per case (about 3x this test's cost)
  // or a finer preset. The L series runs seeds 2-5 as well (below).
  const auto r = RunCases(ids, 1);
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
  // The paper (Sect. 3.2, Fig. 6e): the residual force increases with L,
  // "although this dependency vanishes for L sufficiently large (L > 30 m)".
  // On means over seeds 1-5 of the L series: L = 120 m within the band of
  // L = 60 m (the plateau); L = 15 m well under L = 30 m and under L = 60 m
  // (the dependence below it); L = 30 m not above the plateau. (Whether
  // L = 30 m itself is on the plateau is not claimed: at quick it sits about
  // 12 % under L = 60 m, docs/campaign.md.)
  const std::vector<std::string> l_series = {"C66", "C67", "C23", "C68"};
  std::map<std::string, std::vector<double>> f_res;
  for (const auto& id : l_series) f_res[id].push_back(r.at(id).f_res);
  for (int seed = 2; seed <= kLSeeds; ++seed) {
    const auto rs = RunCases(l_series, seed);
    for (const auto& id : l_series) {
      f_res[id].push_back(rs.at(id).f_res);
      all += "seed " + std::to_string(seed) + " " + id + ": f_res " +
             std::to_string(rs.at(id).f_res) + "\n";
    }
  }
  std::map<std::string, double> mean;
  for (const auto& [id, v] : f_res) {
    double sum = 0;
    for (const double x : v) sum += x;
    mean[id] = sum / static_cast<double>(v.size());
    all += id + ": mean f_res over seeds 1-5 " + std::to_string(mean[id]) + "\n";
  }
  std::cout << all;
  const double tol = kFresMeanRatioTolerance;
  const double ref = mean.at("C23");
  EXPECT_NEAR(mean.at("C68") / ref, 1.0, tol) << all;
  EXPECT_LT(mean.at("C66") / ref, 1.0 - tol) << all;
  EXPECT_LT(mean.at("C66") / mean.at("C67"), 1.0 - tol) << all;
  EXPECT_LT(mean.at("C67") / ref, 1.0 + tol) << all;
}

}  // namespace
}  // namespace impactfit::testing_cli
