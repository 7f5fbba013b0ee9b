#include "impactfit/data/fit_result_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/synthetic_features.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {

TEST(FitResultFileTest, RoundTripsFittedNotIdentifiableAndNotRequested) {
  const fit::CoefficientSet published = ReadCoefficientFile(PublishedCoefficientsPath()).set;
  // One alpha0 (60), 12 cases: a2 not identifiable, b_decay fitted.
  std::vector<fit::ImpactCase> cases;
  for (double h0 : {2.0, 3.0, 4.0})
    for (double u0 : {2.0, 4.0, 8.0, 12.0}) {
      fit::ImpactCase c;
      c.h0_m = h0;
      c.alpha0_deg = 60;
      c.u0_m_per_s = u0;
      c.n0 = 0.45;
      cases.push_back(c);
    }
  const auto features = fit::SyntheticFeatures(cases, published);
  fit::LawFitOptions o;
  o.laws = {"b"};
  const fit::FitChainResult r = fit::FitLaws(features, published, o);
  const fit::CoefficientSet set = fit::FittedCoefficientSet(r, published, features, "test fit");
  const test_support::TempDir dir;
  const auto path = dir / "fit_result.json";
  WriteFitResultFile(path, r, set);
  const CoefficientFile back = ReadCoefficientFile(path, /*allow_missing_values=*/true);
  std::filesystem::remove(path);

  const CoefficientRecord& bd = back.records[fit::Index(fit::Coef::kBDecay)];
  EXPECT_TRUE(bd.fitted);
  ASSERT_TRUE(bd.value && bd.std_error && bd.ci95);
  EXPECT_DOUBLE_EQ(*bd.value, *r.coefficients[fit::Index(fit::Coef::kBDecay)].value);
  EXPECT_EQ(bd.cases, 12);
  EXPECT_EQ(bd.termination, "CONVERGENCE");
  const CoefficientRecord& quad = back.records[fit::Index(fit::Coef::kA2Quad)];
  EXPECT_FALSE(quad.value.has_value());
  EXPECT_FALSE(quad.identifiable);
  EXPECT_EQ(quad.reason, "only 1 distinct alpha0 value (the quadratic a2(alpha0) needs 3)");
  EXPECT_TRUE(std::isnan(back.set[fit::Coef::kA2Quad]));
  const CoefficientRecord& a1 = back.records[fit::Index(fit::Coef::kA1Slope)];
  EXPECT_FALSE(a1.fitted);
  ASSERT_TRUE(a1.value);
  EXPECT_DOUBLE_EQ(*a1.value, published[fit::Coef::kA1Slope]);
  EXPECT_EQ(back.set.source, "test fit");
  EXPECT_DOUBLE_EQ(back.set.domain.alpha0_deg.lo, 60.0);
  EXPECT_DOUBLE_EQ(back.set.domain.h0_m.hi, 4.0);

  // The law's summary and correlation matrix come back as written: b_decay
  // has an estimate (diagonal 1), the a2 rows are null (NaN).
  ASSERT_EQ(back.laws.size(), r.laws.size());
  const LawRecord& law = back.laws.front();
  EXPECT_EQ(law.law, "b");
  EXPECT_EQ(law.cases, 12);
  EXPECT_EQ(law.termination, "CONVERGENCE");
  EXPECT_DOUBLE_EQ(law.sigma, r.laws.front().sigma);
  ASSERT_EQ(law.coefficients.size(), 4u);
  EXPECT_EQ(law.coefficients[0], "b_decay");
  ASSERT_EQ(law.correlation.size(), 4u);
  EXPECT_DOUBLE_EQ(law.correlation[0][0], 1.0);
  EXPECT_TRUE(std::isnan(law.correlation[1][1]));
  // The published file carries no law summaries.
  EXPECT_TRUE(ReadCoefficientFile(PublishedCoefficientsPath()).laws.empty());
}

// The full 18 x 18 covariance comes back entry for entry, including the
// covariances between laws fitted jointly (c1 with c2), which the per-law
// summaries cannot hold.
TEST(FitResultFileTest, RoundTripsTheFullCovarianceWithCrossLawEntries) {
  const fit::CoefficientSet published = ReadCoefficientFile(PublishedCoefficientsPath()).set;
  std::vector<fit::ImpactCase> cases;
  for (double alpha0 : {40.0, 60.0, 80.0, 90.0})
    for (double u0 : {2.0, 4.0, 8.0, 12.0}) {
      fit::ImpactCase c;
      c.h0_m = 3;
      c.alpha0_deg = alpha0;
      c.u0_m_per_s = u0;
      c.n0 = 0.45;
      cases.push_back(c);
    }
  const auto features = fit::SyntheticFeatures(cases, published);
  fit::LawFitOptions o;
  o.laws = {"c1", "c2"};
  fit::FitChainResult r = fit::FitLaws(features, published, o);
  r.cross_covariance.push_back({fit::Coef::kC1Amp, fit::Coef::kA4Intercept, -1.25e-4});
  const fit::CoefficientSet set = fit::FittedCoefficientSet(r, published, features, "test fit");
  constexpr std::size_t N = fit::kNumCoefficients;
  ASSERT_EQ(set.covariance.size(), N * N);
  const std::size_t i = fit::Index(fit::Coef::kC1Amp), j = fit::Index(fit::Coef::kA4Intercept);
  EXPECT_DOUBLE_EQ(set.covariance[i * N + j], -1.25e-4);
  EXPECT_DOUBLE_EQ(set.covariance[j * N + i], -1.25e-4);
  const test_support::TempDir dir;
  const auto path = dir / "fit_result_cov.json";
  WriteFitResultFile(path, r, set);
  const CoefficientFile back = ReadCoefficientFile(path, /*allow_missing_values=*/true);
  std::filesystem::remove(path);
  ASSERT_EQ(back.set.covariance.size(), N * N);
  for (std::size_t k = 0; k < N * N; ++k) EXPECT_DOUBLE_EQ(back.set.covariance[k], set.covariance[k]) << k;
}

}  // namespace
}  // namespace impactfit::data
