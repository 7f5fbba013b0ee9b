// Coverage of the case-bootstrap percentile intervals (slow: 50 seeds x 100
// resamples x 3 laws). Percentile intervals from 80 cases are known to run a
// little narrow (typically 92-94 % for a nominal 95 %), so the bound here is
// 88-99 % in aggregate.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>

#include "impactfit/fit/law_fits.h"
#include "impactfit/fit/synthetic_features.h"
#include "paper80_support.h"

namespace impactfit::fit {
namespace {

TEST(LawFitsBootstrapTest, PercentileIntervalsCoverNearNinetyFivePercent) {
  const std::vector<ImpactCase> cases = testing::Paper80Cases();
  LawFitOptions o;
  o.include_outside = true;
  o.laws = {"b", "ur", "c2"};
  o.bootstrap_resamples = 100;
  int covered = 0, total = 0;
  for (int seed = 1; seed <= 50; ++seed) {
    SyntheticFeatureOptions so;
    so.seed = 5000 + static_cast<std::uint64_t>(seed);
    o.seed = static_cast<std::uint64_t>(seed);
    const FitChainResult r = FitLaws(SyntheticFeatures(cases, testing::Published(), so), testing::Published(), o);
    for (const CoefficientEstimate& e : r.coefficients) {
      if (e.status != EstimateStatus::kFitted) continue;
      ASSERT_TRUE(e.bootstrap_ci95) << e.name;
      ++total;
      if (e.bootstrap_ci95->first <= e.published && e.published <= e.bootstrap_ci95->second) ++covered;
    }
  }
  EXPECT_EQ(total, 50 * 9);  // b: 4, ur: 2, c2: 3 coefficients
  const double rate = static_cast<double>(covered) / total;
  std::printf("bootstrap percentile coverage %.4f over %d intervals\n", rate, total);
  EXPECT_GE(rate, 0.88);
  EXPECT_LE(rate, 0.99);
}

}  // namespace
}  // namespace impactfit::fit
