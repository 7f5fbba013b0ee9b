// Law fits on synthetic features generated from the published laws over the
// 80-case design (data/campaigns/paper80.csv) with seeded noise
// (synthetic_features.h defaults: 2-3 % relative or 0.02 absolute).
#include "impactfit/fit/law_fits.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "impactfit/core/error.h"
#include "impactfit/fit/synthetic_features.h"
#include "paper80_support.h"

namespace impactfit::fit {
namespace {

using ::testing::HasSubstr;
using testing::Paper80Cases;
using testing::Published;

std::vector<CaseFeatures> Synthetic(std::uint64_t seed, bool std_errors = true) {
  SyntheticFeatureOptions o;
  o.seed = seed;
  o.report_std_errors = std_errors;
  return SyntheticFeatures(Paper80Cases(), Published(), o);
}

const CoefficientEstimate& Find(const FitChainResult& r, Coef id) { return r.coefficients[Index(id)]; }

TEST(LawFitsTest, ValidityPartitionLeavesOutTheShortMasses) {
  // paper80 has L/h0 < 20 (the paper's L/h0 > 20, inclusive) in group A at
  // h0 = 4 and 5 m (L = 60: 15 and 12; 32 cases) and in groups B and D at
  // L = 7.5, 15, 30 m with h0 = 3 m (3 + 6 cases); every other condition
  // holds and D is not given (unknown, does not exclude).
  const ValidityPartition p = PartitionByValidity(Synthetic(1), Published().domain);
  EXPECT_EQ(p.inside.size(), 39u);
  ASSERT_EQ(p.outside.size(), 41u);
  EXPECT_EQ(p.outside[0].reason, "outside the validity domain: L/h0 = 15 (must be >= 20)");
  EXPECT_EQ(p.outside[0].id, "S033");
  const FitChainResult r = FitLaws(Synthetic(1), Published());
  EXPECT_EQ(r.outside_domain.size(), 41u);
  EXPECT_EQ(r.laws[0].cases_used.size(), 39u);
  LawFitOptions keep;
  keep.include_outside = true;
  keep.laws = {"a1"};
  EXPECT_EQ(FitLaws(Synthetic(1), Published(), keep).laws[0].cases_used.size(), 80u);
}

TEST(LawFitsTest, EveryCoefficientRecoveredWithinThreeStandardErrors) {
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    LawFitOptions all80;
    all80.include_outside = true;
    const FitChainResult r = FitLaws(Synthetic(seed), Published(), all80);
    ASSERT_EQ(r.laws.size(), 7u);
    for (const LawFitResult& law : r.laws) {
      EXPECT_TRUE(law.converged) << law.law << ": " << law.message;
      EXPECT_TRUE(law.whitened) << law.law;
      // Whitened by the true noise level: sigma near 1 (chi-square spread).
      EXPECT_GT(law.sigma, 0.6) << law.law;
      EXPECT_LT(law.sigma, 1.4) << law.law;
    }
    for (const CoefficientEstimate& e : r.coefficients) {
      ASSERT_EQ(e.status, EstimateStatus::kFitted) << e.name << ": " << e.reason;
      ASSERT_TRUE(e.value && e.std_error && e.ci95);
      EXPECT_GT(*e.std_error, 0) << e.name;
      EXPECT_LT(std::fabs(*e.value - e.published), 3 * *e.std_error)
          << e.name << " seed " << seed << ": " << *e.value << " +- " << *e.std_error;
      EXPECT_LT(e.ci95->first, *e.value);
      EXPECT_GT(e.ci95->second, *e.value);
    }
  }
}

TEST(LawFitsTest, CnExcludesVerticalFrontsAndSaysSo) {
  const FitChainResult r = FitLaws(Synthetic(3), Published());
  const LawFitResult& cn = r.laws[2];
  ASSERT_EQ(cn.law, "cn");
  // 39 cases inside the domain, 8 of them at alpha0 = 90 (group A, h0 2, 3 m).
  EXPECT_EQ(cn.cases_used.size(), 31u);
  int vertical = 0;
  for (const auto& x : cn.excluded)
    if (x.reason.find("alpha0 = 90 deg: t_bar = 0") != std::string::npos) ++vertical;
  EXPECT_EQ(vertical, 8);
}

TEST(LawFitsTest, UnitWeightsEstimateTheNoise) {
  // c2 noise is 0.02 absolute: with unit weights sigma must estimate 0.02.
  LawFitOptions o;
  o.laws = {"c2", "c1"};
  const FitChainResult r = FitLaws(Synthetic(5, /*std_errors=*/false), Published(), o);
  ASSERT_EQ(r.laws.size(), 2u);
  for (const LawFitResult& law : r.laws) {
    EXPECT_FALSE(law.whitened);
    EXPECT_NEAR(law.sigma, 0.02, 0.006) << law.law;
  }
  for (Coef id : {Coef::kC2Slope, Coef::kA4Slope, Coef::kA4Intercept, Coef::kC1Amp}) {
    const CoefficientEstimate& e = Find(r, id);
    ASSERT_EQ(e.status, EstimateStatus::kFitted);
    EXPECT_LT(std::fabs(*e.value - e.published), 3 * *e.std_error) << e.name;
  }
  EXPECT_EQ(Find(r, Coef::kA1Slope).status, EstimateStatus::kNotRequested);
}

TEST(LawFitsTest, SingleAlphaDesignReportsA2NotIdentifiable) {
  std::vector<ImpactCase> cases;
  for (const ImpactCase& c : Paper80Cases())
    if (c.alpha0_deg == 60.0) cases.push_back(c);
  ASSERT_GE(cases.size(), 16u);
  const auto features = SyntheticFeatures(cases, Published());
  LawFitOptions o;
  o.laws = {"b", "a1", "c1"};
  o.include_outside = true;
  const FitChainResult r = FitLaws(features, Published(), o);
  for (Coef id : {Coef::kA2Quad, Coef::kA2Lin, Coef::kA2Const}) {
    const CoefficientEstimate& e = Find(r, id);
    EXPECT_EQ(e.status, EstimateStatus::kNotIdentifiable) << e.name;
    EXPECT_FALSE(e.value.has_value()) << e.name;
    EXPECT_THAT(e.reason, HasSubstr("only 1 distinct alpha0 value (the quadratic a2(alpha0) needs 3)"));
  }
  // b_decay stays identifiable (a2 is one constant at one alpha0) and recovered.
  const CoefficientEstimate& bd = Find(r, Coef::kBDecay);
  ASSERT_EQ(bd.status, EstimateStatus::kFitted) << bd.reason;
  EXPECT_LT(std::fabs(*bd.value - bd.published), 3 * *bd.std_error);
  // a1 and c1 need two distinct alpha0.
  EXPECT_THAT(Find(r, Coef::kA1Slope).reason, HasSubstr("only 1 distinct alpha0 value"));
  EXPECT_THAT(Find(r, Coef::kA3Slope).reason, HasSubstr("only 1 distinct alpha0 value"));
  const std::string table = FormatFitTable(r);
  EXPECT_THAT(table, HasSubstr("a2_quad"));
  EXPECT_THAT(table, HasSubstr("not identifiable: only 1 distinct alpha0 value"));
}

TEST(LawFitsTest, CollinearDesignIsRankDeficient) {
  // alpha0 a linear function of Fr0 in every case: c2 = c2_slope Fr0 +
  // a4_slope alpha0 + a4_intercept cannot separate the two slopes. The
  // distinct-value checks pass; the Jacobian is rank-deficient.
  std::vector<ImpactCase> cases;
  for (int i = 0; i < 12; ++i) {
    ImpactCase c;
    c.h0_m = 3;
    c.u0_m_per_s = 2.0 + 0.8 * i;
    c.alpha0_deg = 40.0 + 30.0 * c.Froude();
    c.n0 = 0.45;
    cases.push_back(c);
  }
  LawFitOptions o;
  o.laws = {"c2"};
  o.include_outside = true;
  const FitChainResult r = FitLaws(SyntheticFeatures(cases, Published()), Published(), o);
  for (Coef id : {Coef::kC2Slope, Coef::kA4Slope, Coef::kA4Intercept}) {
    EXPECT_EQ(Find(r, id).status, EstimateStatus::kNotIdentifiable);
    EXPECT_THAT(Find(r, id).reason, HasSubstr("rank-deficient Jacobian"));
    EXPECT_FALSE(Find(r, id).value.has_value());
  }
}

TEST(LawFitsTest, MissingFeatureAndTooFewCasesAreNotIdentifiable) {
  auto features = Synthetic(2);
  for (auto& f : features) f.b = Measured{};  // no h(t) channel
  features.resize(4);
  LawFitOptions o;
  o.laws = {"b", "c1"};
  o.include_outside = true;
  const FitChainResult r = FitLaws(features, Published(), o);
  EXPECT_THAT(Find(r, Coef::kBDecay).reason, HasSubstr("no case has a usable b"));
  // 4 cases (all h0 = 2, alpha0 = 40) for 3 coefficients: one alpha0 only.
  EXPECT_EQ(Find(r, Coef::kC1Amp).status, EstimateStatus::kNotIdentifiable);
  features.resize(3);
  for (std::size_t i = 0; i < 3; ++i) features[i].impact.alpha0_deg = 40.0 + 20.0 * static_cast<double>(i);
  const FitChainResult r3 = FitLaws(features, Published(), o);
  EXPECT_THAT(Find(r3, Coef::kC1Amp).reason, HasSubstr("3 usable cases for 3 coefficients"));
}

TEST(LawFitsTest, RobustLossDownWeightsAnOutlier) {
  auto features = Synthetic(21);
  // One case's c2 far off (30 noise standard deviations).
  features[5].c2.value += 0.6;
  LawFitOptions plain;
  plain.laws = {"c2"};
  LawFitOptions robust = plain;
  robust.loss = RobustLoss::kHuber;
  robust.loss_scale = 2.0;
  LawFitOptions cauchy = plain;
  cauchy.loss = RobustLoss::kCauchy;
  cauchy.loss_scale = 2.0;
  const FitChainResult a = FitLaws(features, Published(), plain);
  const FitChainResult b = FitLaws(features, Published(), robust);
  const FitChainResult c = FitLaws(features, Published(), cauchy);
  for (Coef id : {Coef::kC2Slope, Coef::kA4Slope, Coef::kA4Intercept}) {
    const double truth = Published()[id];
    const double err_plain = std::fabs(*Find(a, id).value - truth);
    EXPECT_LT(std::fabs(*Find(b, id).value - truth), err_plain) << Find(a, id).name;
    EXPECT_LT(std::fabs(*Find(c, id).value - truth), err_plain) << Find(a, id).name;
  }
  EXPECT_GT(a.laws[0].sigma, 2.0);  // the outlier inflates the plain fit's noise estimate
  EXPECT_LT(c.laws[0].sigma, a.laws[0].sigma);
}

TEST(LawFitsTest, NonConvergenceIsAResult) {
  CoefficientSet far = Published();
  far[Coef::kUrCoeff] = 5.0;
  far[Coef::kUrExponent] = 2.0;
  LawFitOptions o;
  o.laws = {"ur"};
  o.max_num_iterations = 1;
  const FitChainResult r = FitLaws(Synthetic(4), far, o);
  const LawFitResult& ur = r.laws[0];
  EXPECT_FALSE(ur.converged);
  EXPECT_EQ(ur.termination, "NO_CONVERGENCE");
  for (Coef id : {Coef::kUrCoeff, Coef::kUrExponent}) {
    EXPECT_EQ(Find(r, id).status, EstimateStatus::kNotConverged);
    EXPECT_FALSE(Find(r, id).value.has_value());
    EXPECT_THAT(Find(r, id).reason, HasSubstr("fit did not converge (NO_CONVERGENCE)"));
  }
  EXPECT_THAT(FormatFitTable(r), HasSubstr("not converged (NO_CONVERGENCE)"));
  // Given iterations, the same far start converges to the truth.
  o.max_num_iterations = 200;
  const FitChainResult ok = FitLaws(Synthetic(4), far, o);
  ASSERT_TRUE(ok.laws[0].converged) << ok.laws[0].message;
  EXPECT_LT(std::fabs(*Find(ok, Coef::kUrExponent).value - Published()[Coef::kUrExponent]),
            3 * *Find(ok, Coef::kUrExponent).std_error);
}

TEST(LawFitsTest, BootstrapIntervalsAreSeededAndBracketTheEstimate) {
  LawFitOptions o;
  o.laws = {"b", "kres"};
  o.bootstrap_resamples = 100;
  o.seed = 7;
  const auto features = Synthetic(8);
  const FitChainResult r1 = FitLaws(features, Published(), o);
  const FitChainResult r2 = FitLaws(features, Published(), o);
  for (Coef id : {Coef::kBDecay, Coef::kA2Quad, Coef::kA2Lin, Coef::kA2Const, Coef::kKresBreak,
                  Coef::kKresExponent}) {
    const CoefficientEstimate& e = Find(r1, id);
    ASSERT_TRUE(e.bootstrap_ci95) << e.name;
    EXPECT_EQ(e.bootstrap_ci95, Find(r2, id).bootstrap_ci95) << e.name;
    EXPECT_LT(e.bootstrap_ci95->first, *e.value) << e.name;
    EXPECT_GT(e.bootstrap_ci95->second, *e.value) << e.name;
    // Percentile and Student t intervals agree in width within a factor 2
    // for these nearly linear laws.
    const double w_boot = e.bootstrap_ci95->second - e.bootstrap_ci95->first;
    const double w_t = e.ci95->second - e.ci95->first;
    EXPECT_GT(w_boot, 0.5 * w_t) << e.name;
    EXPECT_LT(w_boot, 2.0 * w_t) << e.name;
  }
  // The b law's correlation matrix: unit diagonal, symmetric, and the
  // published a2 monomials strongly correlated (the reason for centring).
  const LawFitResult& b = r1.laws[1];
  ASSERT_EQ(b.law, "b");
  ASSERT_EQ(b.correlation.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(b.correlation[i][i], 1.0, 1e-12);
    for (std::size_t j = 0; j < 4; ++j) EXPECT_NEAR(b.correlation[i][j], b.correlation[j][i], 1e-12);
  }
  EXPECT_LT(b.correlation[1][2], -0.95);  // a2_quad vs a2_lin
}

TEST(LawFitsTest, OptionsAndInputsAreValidated) {
  LawFitOptions o;
  o.laws = {"a1", "bogus"};
  o.loss_scale = -1;
  o.bootstrap_resamples = -3;
  const auto v = o.Validate();
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], "laws = bogus; must be one of a1, kres, cn, b, ur, c1, c2");
  EXPECT_EQ(v[1], "loss_scale = -1; must be finite and > 0");
  EXPECT_THAT([&] { FitLaws(Synthetic(1), Published(), o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("bootstrap_resamples = -3")));
  auto features = Synthetic(1);
  features[2].weight = -1;
  EXPECT_THAT([&] { FitLaws(features, Published()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("case S003: weight = -1; must be finite and >= 0")));
  CoefficientSet no_domain = Published();
  no_domain.domain = ValidityDomain{};
  EXPECT_THAT([&] { FitLaws(Synthetic(1), no_domain); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("start.domain.fr0_max = nan; must be finite")));
  LawFitOptions keep;
  keep.include_outside = true;
  keep.laws = {"c2"};
  EXPECT_EQ(FitLaws(Synthetic(1), no_domain, keep).laws[0].cases_used.size(), 80u);
  // FitLaw takes cases already partitioned: no domain needed.
  const LawFitResult cn = FitLaw("cn", Synthetic(1), no_domain);
  EXPECT_EQ(cn.law, "cn");
  EXPECT_EQ(cn.cases_used.size(), 64u);  // 80 minus 16 at alpha0 = 90
  EXPECT_THAT([&] { FitLaw("kres2", Synthetic(1), Published()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("law = kres2; must be one of a1, kres, cn, b, ur, c1, c2")));
}

TEST(LawFitsTest, FittedSetCarriesValuesAndEnvelope) {
  const auto features = Synthetic(9);
  const FitChainResult r = FitLaws(features, Published());
  const CoefficientSet set = FittedCoefficientSet(r, Published(), features, "test");
  EXPECT_EQ(set[Coef::kC2Slope], *Find(r, Coef::kC2Slope).value);
  EXPECT_EQ(set.domain.L_m.lo, 60.0);  // the short masses were left out
  EXPECT_EQ(set.domain.L_m.hi, 120.0);
  EXPECT_EQ(set.domain.alpha0_deg.lo, 40.0);
  EXPECT_EQ(set.source, "test");
}

TEST(LawFitsTest, A1StartsFromLinearFitWhereTheStartIsUndefined) {
  // a1_intercept = -3 leaves Fr0^2 + a1 <= 0 for the slow cases at the start.
  CoefficientSet bad = Published();
  bad[Coef::kA1Intercept] = -3.0;
  LawFitOptions o;
  o.laws = {"a1"};
  o.include_outside = true;
  const FitChainResult r = FitLaws(Synthetic(6), bad, o);
  ASSERT_TRUE(r.laws[0].converged) << r.laws[0].message;
  EXPECT_THAT(r.laws[0].note, HasSubstr("start from linear least squares"));
  const CoefficientEstimate& e = Find(r, Coef::kA1Intercept);
  ASSERT_EQ(e.status, EstimateStatus::kFitted);
  EXPECT_LT(std::fabs(*e.value - Published()[Coef::kA1Intercept]), 3 * *e.std_error);
}

TEST(LawFitsTest, UrNeedsUmPerCaseOrAFallback) {
  auto features = Synthetic(7);
  for (auto& f : features) f.u_m_m_per_s = std::numeric_limits<double>::quiet_NaN();
  LawFitOptions o;
  o.laws = {"ur"};
  const FitChainResult none = FitLaws(features, Published(), o);
  EXPECT_THAT(Find(none, Coef::kUrCoeff).reason, HasSubstr("no case has a usable u_r"));
  EXPECT_THAT(none.laws[0].excluded[0].reason, HasSubstr("no u_m for this case"));
  o.u_m_m_per_s = Published().material.u_m_m_per_s;  // the value the synthetic data used
  const FitChainResult given = FitLaws(features, Published(), o);
  ASSERT_EQ(Find(given, Coef::kUrCoeff).status, EstimateStatus::kFitted);
  EXPECT_LT(std::fabs(*Find(given, Coef::kUrCoeff).value - Published()[Coef::kUrCoeff]),
            3 * *Find(given, Coef::kUrCoeff).std_error);
}

TEST(LawFitsTest, CaseWeightsActRelativeToEachOther) {
  auto features = Synthetic(10);
  LawFitOptions o;
  o.laws = {"c1"};
  const FitChainResult base = FitLaws(features, Published(), o);
  // A common factor changes nothing (sigma^2 = SSR/(n - p) absorbs it).
  for (auto& f : features) f.weight = 4.0;
  const FitChainResult scaled = FitLaws(features, Published(), o);
  for (Coef id : {Coef::kC1Amp, Coef::kA3Slope, Coef::kA3Intercept}) {
    EXPECT_NEAR(*Find(scaled, id).value, *Find(base, id).value, 1e-9 * (1 + std::fabs(*Find(base, id).value)));
    EXPECT_NEAR(*Find(scaled, id).std_error, *Find(base, id).std_error, 1e-6 * *Find(base, id).std_error);
  }
  // Weight 0 drops a case; a corrupted case (+1, 50 noise sd) with a tiny
  // weight gives nearly the fit without it.
  features[0].c1.value += 1.0;
  features[0].weight = 0;
  const FitChainResult zero = FitLaws(features, Published(), o);
  EXPECT_EQ(zero.laws[0].cases_used.size(), base.laws[0].cases_used.size() - 1);
  features[0].weight = 1e-8;
  const FitChainResult tiny = FitLaws(features, Published(), o);
  EXPECT_NEAR(*Find(tiny, Coef::kC1Amp).value, *Find(zero, Coef::kC1Amp).value,
              0.01 * *Find(zero, Coef::kC1Amp).std_error);
  features[0].weight = 1;
  const FitChainResult full = FitLaws(features, Published(), o);
  EXPECT_GT(std::fabs(*Find(full, Coef::kC1Amp).value - *Find(zero, Coef::kC1Amp).value),
            *Find(zero, Coef::kC1Amp).std_error);
  EXPECT_EQ(zero.laws[0].excluded.back().reason, "weight = 0");
}

TEST(LawFitsTest, KresBreakpointFoundByProfileFromAFarStart) {
  // Data made with the breakpoint at 0.6 (between the design's Fr0 = 4/sqrt(g 5) =
  // 0.5711 and 4/sqrt(g 4) = 0.6386); the fit starts from the published 0.41.
  CoefficientSet truth = Published();
  truth[Coef::kKresBreak] = 0.6;
  SyntheticFeatureOptions so;
  so.seed = 31;
  const auto features = SyntheticFeatures(Paper80Cases(), truth, so);
  LawFitOptions o;
  o.laws = {"kres"};
  o.include_outside = true;
  o.bootstrap_resamples = 50;
  const FitChainResult r = FitLaws(features, Published(), o);
  EXPECT_THAT(r.laws[0].note, HasSubstr("best interval (0.5711, 0.6386]"));
  const CoefficientEstimate& e = Find(r, Coef::kKresBreak);
  ASSERT_EQ(e.status, EstimateStatus::kFitted) << e.reason;
  EXPECT_LT(std::fabs(*e.value - 0.6), 3 * *e.std_error) << *e.value << " +- " << *e.std_error;
  EXPECT_EQ(r.laws[0].bootstrap_failures, 0);
  // Only the plateau and power branches observed: the breakpoint is flat.
  std::vector<CaseFeatures> fast;
  for (const auto& f : features)
    if (f.impact.Froude() > 0.62) fast.push_back(f);
  const FitChainResult flat = FitLaws(fast, Published(), o);
  EXPECT_THAT(Find(flat, Coef::kKresBreak).reason, HasSubstr("no case lies below the best breakpoint"));
  EXPECT_EQ(Find(flat, Coef::kKresExponent).status, EstimateStatus::kFitted);
}

}  // namespace
}  // namespace impactfit::fit
