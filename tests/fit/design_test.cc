// The sequential design (fit/design.h) on synthetic features: the published
// laws are the truth, a small space-filling seed design is "run" (synthetic
// features with seeded noise) and fitted, and the cases the design proposes
// are compared with as many random cases from the same pool by REFITTING
// the laws with each: the proposed cases must shrink the coefficients'
// 95 % intervals more, averaged over seeds.
#include "impactfit/fit/design.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "impactfit/core/error.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/fit/synthetic_features.h"
#include "paper80_support.h"

namespace impactfit::fit {
namespace {

using testing::Published;

DesignDomain PaperDomain() {
  DesignDomain d;
  d.h0_m = {2.0, 3.0};
  d.alpha0_deg = {40.0, 90.0};
  d.u0_m_per_s = {2.0, 12.0};
  d.n0 = {0.40, 0.55};
  d.L_m = {60.0, 120.0};
  return d;
}

ValidityDomain PaperValidity() { return Published().domain; }

std::vector<CaseFeatures> Features(const std::vector<ImpactCase>& cases, std::uint64_t seed) {
  SyntheticFeatureOptions so;
  so.seed = seed;
  std::vector<CaseFeatures> f = SyntheticFeatures(cases, Published(), so);
  for (std::size_t i = 0; i < f.size(); ++i) f[i].id = "S" + std::to_string(seed) + "_" + std::to_string(i);
  return f;
}

FitChainResult Fit(const std::vector<CaseFeatures>& f) {
  LawFitOptions o;
  o.decay_laws_from_curves = false;
  return FitLaws(f, Published(), o);
}

// Width of each coefficient's 95 % interval; NaN where not fitted.
std::array<double, kNumCoefficients> Widths(const FitChainResult& r) {
  std::array<double, kNumCoefficients> w{};
  for (std::size_t j = 0; j < kNumCoefficients; ++j) {
    const CoefficientEstimate& e = r.coefficients[j];
    w[j] = e.status == EstimateStatus::kFitted && e.ci95 ? e.ci95->second - e.ci95->first
                                                          : std::nan("");
  }
  return w;
}

struct Seeded {
  std::vector<ImpactCase> seed_cases;
  std::vector<CaseFeatures> seed_features;
  CoefficientSet current;
  std::vector<DesignCandidate> pool;
};

Seeded MakeSeed(std::uint64_t s, int seed_cases, int pool) {
  Seeded out;
  out.seed_cases = SpaceFillingCases(PaperDomain(), seed_cases, s, PaperValidity());
  out.seed_features = Features(out.seed_cases, 100 + s);
  const FitChainResult r = Fit(out.seed_features);
  out.current = FittedCoefficientSet(r, Published(), out.seed_features, "seed");
  out.current.domain = Published().domain;
  int i = 0;
  for (const ImpactCase& c : SpaceFillingCases(PaperDomain(), pool, 1000 + s, PaperValidity()))
    out.pool.push_back({"P" + std::to_string(i++), c, 1.0});
  return out;
}

TEST(Design, SpaceFillingCasesAreInsideTheDomainRoundedAndDistinct) {
  const std::vector<ImpactCase> c = SpaceFillingCases(PaperDomain(), 200, 7, PaperValidity());
  ASSERT_EQ(c.size(), 200u);
  std::map<std::vector<long long>, int> seen;
  for (const ImpactCase& k : c) {
    EXPECT_GE(k.h0_m, 2.0);
    EXPECT_LE(k.h0_m, 3.0);
    EXPECT_GE(k.alpha0_deg, 40.0);
    EXPECT_LE(k.alpha0_deg, 90.0);
    EXPECT_NEAR(k.alpha0_deg, std::round(k.alpha0_deg), 1e-9);
    EXPECT_NEAR(k.h0_m * 20, std::round(k.h0_m * 20), 1e-9);
    EXPECT_LT(k.Froude(), PaperValidity().fr0_max);
    EXPECT_GE(*k.L_m / k.h0_m, PaperValidity().l_over_h0_min);
    ++seen[{std::llround(k.h0_m * 1e3), std::llround(k.alpha0_deg), std::llround(k.u0_m_per_s * 10),
            std::llround(k.n0 * 1e3), std::llround(*k.L_m)}];
  }
  EXPECT_EQ(seen.size(), c.size());
  // Space-filling: every fifth of each range holds cases.
  std::array<int, 5> alpha_bins{};
  for (const ImpactCase& k : c) ++alpha_bins[std::min<std::size_t>(4, static_cast<std::size_t>((k.alpha0_deg - 40) / 10))];
  for (int b : alpha_bins) EXPECT_GT(b, 20);
}

TEST(Design, ProposedCasesShrinkTheIntervalsMoreThanRandomOnes) {
  constexpr int kSeeds = 6, kSeedCases = 10, kAdd = 8;
  double sum_design = 0, sum_random = 0;
  int compared = 0, identified_design = 0, identified_random = 0;
  for (std::uint64_t s = 1; s <= kSeeds; ++s) {
    const Seeded sd = MakeSeed(s, kSeedCases, 300);
    DesignOptions o;
    o.count = kAdd;
    const DesignResult d = ProposeDesign(sd.current, sd.seed_features, sd.pool, o);
    ASSERT_EQ(d.picks.size(), static_cast<std::size_t>(kAdd));
    std::vector<ImpactCase> with_design = sd.seed_cases, with_random = sd.seed_cases;
    for (const DesignPick& p : d.picks) with_design.push_back(sd.pool[p.candidate].impact);
    std::mt19937_64 rng(500 + s);
    std::vector<std::size_t> idx(sd.pool.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::shuffle(idx.begin(), idx.end(), rng);
    for (int k = 0; k < kAdd; ++k) with_random.push_back(sd.pool[idx[static_cast<std::size_t>(k)]].impact);
    // The same noise stream for both: only the added cases differ.
    const auto wd = Widths(Fit(Features(with_design, 200 + s)));
    const auto wr = Widths(Fit(Features(with_random, 200 + s)));
    for (std::size_t j = 0; j < kNumCoefficients; ++j) {
      identified_design += std::isfinite(wd[j]);
      identified_random += std::isfinite(wr[j]);
      if (!std::isfinite(wd[j]) || !std::isfinite(wr[j])) continue;
      sum_design += std::log(wd[j]);
      sum_random += std::log(wr[j]);
      ++compared;
    }
  }
  ASSERT_GT(compared, kSeeds * 12);
  const double mean_ratio = std::exp((sum_design - sum_random) / compared);
  std::printf("design/random geometric-mean width ratio %.3f over %d widths; identified %d vs %d\n",
              mean_ratio, compared, identified_design, identified_random);
  EXPECT_LT(mean_ratio, 0.9);
  EXPECT_GE(identified_design, identified_random);
}

TEST(Design, NoiseCalibrationRecoversTheNoiseOfTheData) {
  // Synthetic features with 2 % relative noise (h_res*, k_res*, u_r), 3 % (b)
  // and 0.02 absolute (c_n, c1, c2), fitted over 60 space-filling cases: the
  // noise the model calibrates against the fit's covariance is the data's.
  // One fit's sigma has a relative sd of about 1/sqrt(2 x 58) = 9 %; the
  // mean over 8 seeds about 3 %, so 10 % is three of its sd.
  constexpr int kSeeds = 8;
  const std::vector<ImpactCase> cases = SpaceFillingCases(PaperDomain(), 60, 9, PaperValidity());
  const std::array<double, 7> truth = {0.02, 0.02, 0.02, 0.03, 0.02, 0.02, 0.02};
  std::array<double, 7> mean{};
  for (std::uint64_t s = 1; s <= kSeeds; ++s) {
    const std::vector<CaseFeatures> f = Features(cases, 40 + s);
    CoefficientSet set = FittedCoefficientSet(Fit(f), Published(), f, "synthetic");
    set.domain = Published().domain;
    DesignOptions o;
    o.count = 1;
    const DesignResult d = ProposeDesign(set, f, {{"X", cases.front(), 1.0}}, o);
    for (std::size_t l = 0; l < 7; ++l) mean[l] += d.law_noise[l] / truth[l] / kSeeds;
  }
  for (std::size_t l = 0; l < 7; ++l) EXPECT_NEAR(mean[l], 1.0, 0.1) << LawNames()[l];
}

TEST(Design, PredictedWidthsFollowTheRefit) {
  // The information model's predicted widths after adding the proposed
  // cases against the widths a refit with those cases gives.
  constexpr int kSeeds = 6;
  double sum_log = 0;
  int n = 0;
  for (std::uint64_t s = 1; s <= kSeeds; ++s) {
    const Seeded sd = MakeSeed(s, 12, 200);
    DesignOptions o;
    o.count = 10;
    const DesignResult d = ProposeDesign(sd.current, sd.seed_features, sd.pool, o);
    std::vector<ImpactCase> all = sd.seed_cases;
    for (const DesignPick& p : d.picks) all.push_back(sd.pool[p.candidate].impact);
    const auto refit = Widths(Fit(Features(all, 300 + s)));
    for (std::size_t j = 0; j < kNumCoefficients; ++j) {
      if (d.widths[j].from_prior || !std::isfinite(refit[j])) continue;
      sum_log += std::log(d.widths[j].after / refit[j]);
      ++n;
    }
  }
  ASSERT_GT(n, kSeeds * 12);
  const double ratio = std::exp(sum_log / n);
  std::printf("predicted/refit geometric-mean width ratio %.3f over %d widths\n", ratio, n);
  EXPECT_GT(ratio, 0.75);
  EXPECT_LT(ratio, 1.33);
}

TEST(Design, PerCpuSecondPrefersTheCheaperOfEqualCases) {
  Seeded sd = MakeSeed(3, 10, 60);
  std::vector<DesignCandidate> pool = sd.pool;
  for (const DesignCandidate& c : sd.pool) pool.push_back({c.id + "x", c.impact, 10.0});
  DesignOptions o;
  o.count = 6;
  const DesignResult cheap = ProposeDesign(sd.current, sd.seed_features, pool, o);
  for (const DesignPick& p : cheap.picks) EXPECT_LT(p.candidate, sd.pool.size());
  // A budget stops the selection.
  o.count = 100;
  o.budget_cpu_s = 4.5;
  const DesignResult budget = ProposeDesign(sd.current, sd.seed_features, pool, o);
  EXPECT_EQ(budget.picks.size(), 4u);
  EXPECT_LE(budget.cpu_s, 4.5);
  // Gains diminish as the design fills (each pick is judged given the earlier ones).
  for (std::size_t i = 1; i < cheap.picks.size(); ++i)
    EXPECT_LE(cheap.picks[i].gain, cheap.picks[i - 1].gain * (1 + 1e-9));
}

TEST(Design, BandCriterionShrinksTheTargetsBandsMore) {
  Seeded sd = MakeSeed(2, 12, 150);
  DesignOptions o;
  o.count = 6;
  ImpactCase t;
  t.h0_m = 2.5;
  t.alpha0_deg = 60;
  t.u0_m_per_s = 9.0;
  t.n0 = 0.45;
  t.L_m = 90;
  o.targets = {t};
  const DesignResult d = ProposeDesign(sd.current, sd.seed_features, sd.pool, o);
  o.criterion = DesignCriterion::kPredictionBand;
  const DesignResult b = ProposeDesign(sd.current, sd.seed_features, sd.pool, o);
  EXPECT_GT(b.band_width_before, 0);
  EXPECT_DOUBLE_EQ(b.band_width_before, d.band_width_before);
  EXPECT_LT(b.band_width_after, b.band_width_before);
  EXPECT_LE(b.band_width_after, d.band_width_after);
}

TEST(Design, UnknownCoefficientsDrawCasesThatIdentifyThem) {
  // A coefficient without a variance (not identifiable, or held by the fit:
  // here the k_res* breakpoint, its row and column of the covariance
  // cleared) enters with the vague prior, and the design proposes cases
  // below the breakpoint, the only ones that inform it.
  Seeded sd = MakeSeed(4, 10, 300);
  ASSERT_FALSE(sd.current.covariance.empty());
  const std::size_t kb = Index(Coef::kKresBreak);
  for (std::size_t j = 0; j < kNumCoefficients; ++j) {
    sd.current.covariance[kb * kNumCoefficients + j] = 0;
    sd.current.covariance[j * kNumCoefficients + kb] = 0;
  }
  const double brk = sd.current[Coef::kKresBreak];
  int pool_below = 0;
  for (const DesignCandidate& c : sd.pool) pool_below += c.impact.Froude() < brk;
  ASSERT_GT(pool_below, 0);
  DesignOptions o;
  o.count = 4;
  const DesignResult d = ProposeDesign(sd.current, sd.seed_features, sd.pool, o);
  EXPECT_TRUE(d.widths[kb].from_prior);
  EXPECT_NEAR(d.widths[kb].before, 2 * 1.959963984540054 * std::abs(brk), 1e-6 * std::abs(brk));
  ASSERT_FALSE(d.picks.empty());
  EXPECT_LT(sd.pool[d.picks.front().candidate].impact.Froude(), brk);
  EXPECT_LT(d.widths[kb].after, 0.5 * d.widths[kb].before);
  // With the variance, the same design does not chase the breakpoint first.
  Seeded known = MakeSeed(4, 10, 300);
  const DesignResult k = ProposeDesign(known.current, known.seed_features, known.pool, o);
  EXPECT_FALSE(k.widths[kb].from_prior);
}

TEST(Design, SeedIsSpreadOverWhatTheLawsSeeAndCheap) {
  // Candidates on a 3 x 3 x 2 grid of (Fr0 via u0, alpha0, n0), each at two
  // costs: the seed takes the cheap copy of each point it picks, and its 6
  // points span the grid's corners in alpha0 and u0.
  std::vector<DesignCandidate> c;
  for (double u0 : {2.0, 7.0, 12.0})
    for (double a : {40.0, 65.0, 90.0})
      for (double n0 : {0.40, 0.55})
        for (double cost : {1.0, 9.0}) {
          ImpactCase k;
          k.h0_m = 3;
          k.alpha0_deg = a;
          k.u0_m_per_s = u0;
          k.n0 = n0;
          k.L_m = 60;
          c.push_back({"", k, cost});
        }
  const std::vector<std::size_t> seed = CheapSpaceFillingSeed(c, 6);
  ASSERT_EQ(seed.size(), 6u);
  std::set<std::size_t> distinct(seed.begin(), seed.end());
  EXPECT_EQ(distinct.size(), 6u);
  double lo_a = 90, hi_a = 40, lo_u = 12, hi_u = 2;
  for (std::size_t i : seed) {
    EXPECT_EQ(c[i].cpu_s, 1.0);
    lo_a = std::min(lo_a, c[i].impact.alpha0_deg);
    hi_a = std::max(hi_a, c[i].impact.alpha0_deg);
    lo_u = std::min(lo_u, c[i].impact.u0_m_per_s);
    hi_u = std::max(hi_u, c[i].impact.u0_m_per_s);
  }
  EXPECT_EQ(lo_a, 40.0);
  EXPECT_EQ(hi_a, 90.0);
  EXPECT_EQ(lo_u, 2.0);
  EXPECT_EQ(hi_u, 12.0);
  EXPECT_EQ(CheapSpaceFillingSeed(c, 1000).size(), c.size());
}

TEST(Design, TheGrowthLawLearnsOnlyFromCasesWhoseDepositRisesAboveTheFlow) {
  // Only the b law left without a variance: the first pick must be a case
  // whose h_res* (a1 law) is above 1.25, where b can be measured; a pool of
  // low-h_res* cases alone gives that law nothing.
  Seeded sd = MakeSeed(5, 12, 300);
  ASSERT_FALSE(sd.current.covariance.empty());
  for (Coef id : {Coef::kBDecay, Coef::kA2Quad, Coef::kA2Lin, Coef::kA2Const})
    for (std::size_t j = 0; j < kNumCoefficients; ++j) {
      sd.current.covariance[Index(id) * kNumCoefficients + j] = 0;
      sd.current.covariance[j * kNumCoefficients + Index(id)] = 0;
    }
  const auto h_res_star = [&sd](const ImpactCase& c) {
    return std::sqrt(c.Froude() * c.Froude() + sd.current[Coef::kA1Slope] * c.alpha0_deg +
                     sd.current[Coef::kA1Intercept]);
  };
  DesignOptions o;
  o.count = 1;
  o.per_cpu_second = false;
  const DesignResult d = ProposeDesign(sd.current, sd.seed_features, sd.pool, o);
  ASSERT_EQ(d.picks.size(), 1u);
  EXPECT_GT(h_res_star(sd.pool[d.picks[0].candidate].impact), 1.25);
  std::vector<DesignCandidate> low;
  for (const DesignCandidate& c : sd.pool)
    if (h_res_star(c.impact) < 1.0) low.push_back(c);
  ASSERT_FALSE(low.empty());
  o.count = 3;
  const DesignResult l = ProposeDesign(sd.current, sd.seed_features, low, o);
  const std::size_t b = Index(Coef::kBDecay);
  EXPECT_DOUBLE_EQ(l.widths[b].after, l.widths[b].before);
}

TEST(Design, BadOptionsAreRefused) {
  Seeded sd = MakeSeed(1, 10, 20);
  DesignOptions o;
  o.count = 0;
  EXPECT_THROW(ProposeDesign(sd.current, sd.seed_features, sd.pool, o), InputError);
  o.count = 2;
  o.criterion = DesignCriterion::kPredictionBand;
  EXPECT_THROW(ProposeDesign(sd.current, sd.seed_features, sd.pool, o), InputError);
  o.criterion = DesignCriterion::kDOptimal;
  EXPECT_THROW(ProposeDesign(sd.current, sd.seed_features, {}, o), InputError);
  std::vector<DesignCandidate> bad = sd.pool;
  bad[0].cpu_s = 0;
  EXPECT_THROW(ProposeDesign(sd.current, sd.seed_features, bad, o), InputError);
  DesignDomain dom = PaperDomain();
  dom.alpha0_deg = {40, 95};
  EXPECT_THROW(SpaceFillingCases(dom, 10, 1, PaperValidity()), InputError);
}

}  // namespace
}  // namespace impactfit::fit
