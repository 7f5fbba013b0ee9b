// Honesty of the reported uncertainty: over 200 seeds of synthetic features
// (published laws over the 80-case design + seeded noise), the Student t
// 95 % intervals must cover the true (published) values 90-99 % of the time,
// in aggregate over the 18 coefficients and for each one (binomial(200, 0.95)
// has sd 1.5 %, so a coefficient below 88 % or at 200/200 is a real defect).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

#include "impactfit/fit/law_fits.h"
#include "impactfit/fit/synthetic_features.h"
#include "paper80_support.h"

namespace impactfit::fit {
namespace {

using testing::Paper80Cases;
using testing::Published;

constexpr int kSeeds = 200;

struct Coverage {
  std::array<int, kNumCoefficients> covered{};
  std::array<int, kNumCoefficients> fitted{};
};

Coverage Measure(bool std_errors, const std::vector<std::string>& laws) {
  const std::vector<ImpactCase> cases = Paper80Cases();
  LawFitOptions o;
  o.include_outside = true;
  o.laws = laws;
  Coverage c;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    SyntheticFeatureOptions so;
    so.seed = 1000 + static_cast<std::uint64_t>(seed);
    so.report_std_errors = std_errors;
    const FitChainResult r = FitLaws(SyntheticFeatures(cases, Published(), so), Published(), o);
    for (const CoefficientEstimate& e : r.coefficients) {
      if (e.status != EstimateStatus::kFitted) continue;
      const std::size_t i = Index(e.id);
      ++c.fitted[i];
      if (e.ci95->first <= e.published && e.published <= e.ci95->second) ++c.covered[i];
    }
  }
  return c;
}

void ExpectHonest(const Coverage& c, std::size_t expected_coefficients) {
  int covered = 0, fitted = 0;
  std::size_t coefficients = 0;
  for (std::size_t i = 0; i < kNumCoefficients; ++i) {
    if (c.fitted[i] == 0) continue;
    ++coefficients;
    EXPECT_EQ(c.fitted[i], kSeeds) << CoefficientTable()[i].name;
    const double rate = static_cast<double>(c.covered[i]) / c.fitted[i];
    EXPECT_GE(rate, 0.88) << CoefficientTable()[i].name;
    EXPECT_LE(rate, 0.995) << CoefficientTable()[i].name;
    std::printf("%-14s %.3f\n", std::string(CoefficientTable()[i].name).c_str(), rate);
    covered += c.covered[i];
    fitted += c.fitted[i];
  }
  EXPECT_EQ(coefficients, expected_coefficients);
  const double rate = static_cast<double>(covered) / fitted;
  EXPECT_GE(rate, 0.90);
  EXPECT_LE(rate, 0.99);
  std::printf("aggregate coverage %.4f over %d intervals\n", rate, fitted);
}

TEST(LawFitsCoverageTest, WhitenedIntervalsCoverNinetyFivePercent) {
  ExpectHonest(Measure(/*std_errors=*/true, {}), kNumCoefficients);
}

TEST(LawFitsCoverageTest, UnitWeightIntervalsCoverWhereNoiseIsHomoscedastic) {
  // cn, c1, c2 carry absolute noise (0.02): ordinary least squares with the
  // noise estimated from the scatter is then exact (and, the noise being
  // constant, gives the same intervals as whitening: the rates equal the
  // whitened test's for these laws).
  ExpectHonest(Measure(/*std_errors=*/false, {"cn", "c1", "c2"}), 8);
}

}  // namespace
}  // namespace impactfit::fit
