// Feature extraction on synthetic records from the loading function itself;
// noise levels and the rule for tolerances in synthetic_records.h. Where the
// method cannot reach the truth (the cusp at alpha0 = 90) the test says so.
#include "impactfit/fit/features_extract.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "impactfit/core/error.h"
#include "synthetic_records.h"

namespace impactfit::fit {
namespace {

using ::testing::HasSubstr;
using namespace test_support;  // NOLINT(build/namespaces): test helpers

TEST(FeatureExtraction, ReferenceCaseT01) {
  const Synthetic s = MakeRecord(Case(3, 60, 8, 0.45), kSigmaF_kN_per_m, kSigmaH_m, 1);
  const CaseFeatures f = ExtractFeatures(s.record);
  ExpectRecovered(s, f, kSigmaF_kN_per_m, kSigmaH_m, 2e-3);
  ExpectFirstPeak(s, f);
  ExpectArrivalAndGrowth(s, f);
  // For T01 the function's first maximum lies after the cos^2 phase t_p* T
  // (h* still rises linearly there): 0.1043 s against 0.0907 s.
  EXPECT_GT(f.t_p_s.value, s.lf.terms().t_p_star * s.lf.terms().period_s + 0.01);
  ASSERT_EQ(f.tp_over_tbar.quality, Quality::kGood) << f.tp_over_tbar.note;
  EXPECT_NEAR(f.tp_over_tbar.value, f.t_p_s.value / f.t_bar_s.value, 1e-12);
  EXPECT_GT(f.tp_over_tbar.std_error, 0.0);
}

TEST(FeatureExtraction, DeepFlowH0Is5) {
  const Synthetic s = MakeRecord(Case(5, 60, 8, 0.45), kSigmaF_kN_per_m, kSigmaH_m, 2);
  const CaseFeatures f = ExtractFeatures(s.record);
  ExpectRecovered(s, f, kSigmaF_kN_per_m, kSigmaH_m, 2e-3);
  ExpectFirstPeak(s, f);
  ExpectArrivalAndGrowth(s, f);
}

TEST(FeatureExtraction, VerticalFrontAlpha90) {
  const ImpactCase c = Case(3, 90, 8, 0.45);
  const Synthetic s = MakeRecord(c, kSigmaF_kN_per_m, kSigmaH_m, 3);
  const CaseFeatures f = ExtractFeatures(s.record);
  ExpectRecovered(s, f, kSigmaF_kN_per_m, kSigmaH_m, 2e-3);
  // The peak is the first sample; the force falls from it with the cusp of
  // xi = exp(-c2 t*^c1), c1 = 0.61 < 1, which no parabola follows: the
  // estimate lies between the function's values at the ends of the fit
  // window [0, w] (noiseless: 1.1 % below f(0)).
  EXPECT_EQ(f.t_p_s.value, 0.0);
  EXPECT_EQ(f.t_p_s.quality, Quality::kGood);
  EXPECT_THAT(f.t_p_s.note, HasSubstr("record start"));
  const double w = Smoothing_s(c);
  EXPECT_LT(f.f_p_kN_per_m.value, s.lf.ForceAt_kN_per_m(0.0) + 4 * f.f_p_kN_per_m.std_error);
  EXPECT_GT(f.f_p_kN_per_m.value, s.lf.ForceAt_kN_per_m(w) - 4 * f.f_p_kN_per_m.std_error);
  // t_bar = 0: the whole front arrives at once; c_n sample undefined.
  EXPECT_EQ(f.tp_over_tbar.quality, Quality::kMissing);
  EXPECT_THAT(f.tp_over_tbar.note, HasSubstr("alpha0 = 90"));
  // h starts at h0 and grows at (h_res* - 1) b h0/T = 0.72 m/s; the smoothed
  // h at t = 0 averages [0, w/2] (4.7 samples): noise sigma_h/sqrt(4.7) can
  // hold it below h0 until the rise makes up 4 such sigmas.
  const LoadingTerms<double>& p = s.lf.terms();
  const double slope = (p.h_res_star - 1.0) * p.b * c.h0_m / p.period_s;
  EXPECT_GE(f.t_bar_s.value, 0.0);
  EXPECT_LT(f.t_bar_s.value, 4 * kSigmaH_m / std::sqrt(0.5 * w / kDt_s) / slope);
  EXPECT_EQ(f.b.quality, Quality::kGood) << f.b.note;
  EXPECT_NEAR(f.b.value, p.b, 4 * f.b.std_error + kPeriodBiasRel * p.b);
}

TEST(FeatureExtraction, LowVelocityU0Is2) {
  const ImpactCase c = Case(3, 60, 2, 0.45);
  const Synthetic s = MakeRecord(c, kSigmaF_kN_per_m, kSigmaH_m, 4);
  const CaseFeatures f = ExtractFeatures(s.record);
  // Oscillation amplitude <= 100 kN/m (25 times less than T01's): T is
  // resolved to about 2 %, not 0.2 %.
  ExpectRecovered(s, f, kSigmaF_kN_per_m, kSigmaH_m, 2e-2);
  ExpectFirstPeak(s, f);
  // Here the function's first maximum is not at the cos^2 phase t_p* T =
  // 0.363 s but about two periods earlier (0.138 s): h* rises linearly for
  // t_bar* = 7.4 periods while xi decays, so the first maximum above half the
  // global one is an early cos^2 crest. A c_n fit must not read t_p* from it.
  const LoadingTerms<double>& p = s.lf.terms();
  EXPECT_GT(p.t_p_star * p.period_s - f.t_p_s.value, 1.5 * p.period_s);
  // h_res* = 0.77 < 1: the mass stops before its front reaches h0.
  EXPECT_LT(p.h_res_star, 1.0);
  EXPECT_EQ(f.t_bar_s.quality, Quality::kMissing);
  EXPECT_THAT(f.t_bar_s.note, HasSubstr("never reaches h0"));
  EXPECT_EQ(f.b.quality, Quality::kMissing);
  EXPECT_EQ(f.tp_over_tbar.quality, Quality::kMissing);
}

// The method's own bias, without noise, over seven cases spanning the
// design (alpha0 40-90, u0 2-12, h0 2-5, n0 0.45-0.55). These bound the bias
// terms of the tolerances above.
TEST(FeatureExtraction, NoiselessBias) {
  for (const ImpactCase& c :
       {Case(3, 60, 8, 0.45), Case(3, 90, 8, 0.45), Case(3, 60, 2, 0.45), Case(5, 60, 8, 0.45),
        Case(2, 40, 12, 0.45), Case(4, 80, 4, 0.45), Case(3, 60, 8, 0.55)}) {
    SCOPED_TRACE("h0 " + std::to_string(c.h0_m) + " alpha0 " + std::to_string(c.alpha0_deg) +
                 " u0 " + std::to_string(c.u0_m_per_s) + " n0 " + std::to_string(c.n0));
    const Synthetic s = MakeRecord(c, 0.0, 0.0, 0);
    const CaseFeatures f = ExtractFeatures(s.record);
    const LoadingTerms<double>& p = s.lf.terms();
    EXPECT_NEAR(f.period_s.value / p.period_s, 1.0, kPeriodBiasRel);
    EXPECT_NEAR(f.f_res_kN_per_m.value / s.lf.ResidualForce_kN_per_m(), 1.0, kValueBiasRel);
    EXPECT_NEAR(f.h_res_m.value / (p.h_res_star * c.h0_m), 1.0, kValueBiasRel);
    const FunctionPeak fp = FirstMaxOfFunction(s.lf, s.record.t_s.back());
    EXPECT_NEAR(f.t_p_s.value, fp.t_s, kTimeBias_s);
    if (c.alpha0_deg < 90) {
      EXPECT_NEAR(f.f_p_kN_per_m.value / fp.f_kN_per_m, 1.0, kPeakValueBiasRel);
    }
    if (p.h_res_star > 1.0) {
      EXPECT_NEAR(f.t_bar_s.value, c.TBar_s(), kTimeBias_s);
      EXPECT_NEAR(f.b.value / p.b, 1.0, kPeriodBiasRel);
    }
  }
}

// The reported standard error of T is honest: over 30 seeds the true period
// lies within 1.96 SE in 83-100 % of them (binomial, p = 0.95, n = 30: 3 SD
// below is 83 %).
TEST(FeatureExtraction, PeriodErrorCoverage) {
  int covered = 0;
  const int seeds = 30;
  Synthetic s = MakeRecord(Case(3, 60, 8, 0.45), kSigmaF_kN_per_m, 0.0, 0);
  s.record.h_m.clear();  // T alone (the kink from Eq. 2); keeps the test fast
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nf(0.0, kSigmaF_kN_per_m);
  for (int k = 0; k < seeds; ++k) {
    for (std::size_t i = 0; i < s.record.t_s.size(); ++i)
      s.record.f_kN_per_m[i] = s.f_clean_kN_per_m[i] + nf(rng);
    const CaseFeatures f = ExtractFeatures(s.record);
    if (std::abs(f.period_s.value - s.lf.terms().period_s) <= 1.96 * f.period_s.std_error)
      ++covered;
  }
  RecordProperty("covered_of_30", covered);
  EXPECT_GE(covered, 25);
}

TEST(FeatureExtraction, NonUniformSampling) {
  const ImpactCase c = Case(3, 60, 8, 0.45);
  Synthetic s = MakeRecord(c, 0.0, 0.0, 0);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.3 * kDt_s, 0.3 * kDt_s);
  std::normal_distribution<double> nf(0.0, 1.0);
  ImpactRecord& r = s.record;
  for (std::size_t i = 1; i < r.t_s.size(); ++i) {
    r.t_s[i] += jitter(rng);
    s.f_clean_kN_per_m[i] = s.lf.ForceAt_kN_per_m(r.t_s[i]);
    r.f_kN_per_m[i] = s.f_clean_kN_per_m[i] + kSigmaF_kN_per_m * nf(rng);
    r.h_m[i] = s.lf.ContactHeightAt_m(r.t_s[i]) + kSigmaH_m * nf(rng);
  }
  r.f_kN_per_m[0] += kSigmaF_kN_per_m * nf(rng);
  const CaseFeatures f = ExtractFeatures(r);
  const LoadingTerms<double>& p = s.lf.terms();
  EXPECT_NEAR(f.period_s.value, p.period_s, 4 * f.period_s.std_error + kPeriodBiasRel * p.period_s);
  EXPECT_NEAR(f.f_res_kN_per_m.value, s.lf.ResidualForce_kN_per_m(),
              4 * f.f_res_kN_per_m.std_error);
  ExpectFirstPeak(s, f);
  ExpectArrivalAndGrowth(s, f);
}

// DEM-like serially correlated noise: AR(1), x_i = phi x_{i-1} + e_i with
// phi = 0.7 and stationary sigma = 20 kN/m (sigma_h = 0.05 m likewise), so
// tau_int = (1 + phi)/(1 - phi) = 5.67. The reported f_res error must carry
// that factor (sqrt(5.67) = 2.4 times the white-noise error, here within
// 0.75-1.33 of sigma sqrt(tau_int/n)); estimates within 4 SE as before.
TEST(FeatureExtraction, CorrelatedNoise) {
  const ImpactCase c = Case(3, 60, 8, 0.45);
  Synthetic s = MakeRecord(c, 0.0, 0.0, 0);
  const double phi = 0.7;
  std::mt19937_64 rng(21);
  std::normal_distribution<double> e(0.0, std::sqrt(1 - phi * phi));
  double xf = 0, xh = 0;
  ImpactRecord& r = s.record;
  for (std::size_t i = 0; i < r.t_s.size(); ++i) {
    xf = phi * xf + e(rng);
    xh = phi * xh + e(rng);
    r.f_kN_per_m[i] += kSigmaF_kN_per_m * xf;
    r.h_m[i] += kSigmaH_m * xh;
  }
  const CaseFeatures f = ExtractFeatures(r);
  const LoadingTerms<double>& p = s.lf.terms();
  const double n_rest =
      static_cast<double>(r.t_s.end() - std::lower_bound(r.t_s.begin(), r.t_s.end(), *r.t_rest_s));
  const double tau = (1 + phi) / (1 - phi);
  const double se_ar1 = kSigmaF_kN_per_m * std::sqrt(tau / n_rest);
  EXPECT_EQ(f.f_res_kN_per_m.quality, Quality::kGood) << f.f_res_kN_per_m.note;
  EXPECT_GT(f.f_res_kN_per_m.std_error, 0.75 * se_ar1);
  EXPECT_LT(f.f_res_kN_per_m.std_error, 1.33 * se_ar1);
  EXPECT_NEAR(f.f_res_kN_per_m.value, s.lf.ResidualForce_kN_per_m(),
              4 * f.f_res_kN_per_m.std_error + kValueBiasRel * s.lf.ResidualForce_kN_per_m());
  EXPECT_NEAR(f.h_res_m.value, p.h_res_star * c.h0_m, 4 * f.h_res_m.std_error);
  EXPECT_EQ(f.period_s.quality, Quality::kGood) << f.period_s.note;
  EXPECT_NEAR(f.period_s.value, p.period_s, 4 * f.period_s.std_error + kPeriodBiasRel * p.period_s);
  ExpectFirstPeak(s, f);
  ExpectArrivalAndGrowth(s, f);
}

TEST(FeatureExtraction, NoHeightChannel) {
  Synthetic s = MakeRecord(Case(3, 60, 8, 0.45), kSigmaF_kN_per_m, kSigmaH_m, 6);
  s.record.h_m.clear();
  const CaseFeatures f = ExtractFeatures(s.record);
  for (const Measured* m :
       {&f.h_res_m, &f.h_res_star, &f.k_res_star, &f.t_bar_s, &f.b, &f.tp_over_tbar}) {
    EXPECT_EQ(m->quality, Quality::kMissing);
    EXPECT_THAT(m->note, HasSubstr("no h(t) channel"));
    EXPECT_TRUE(std::isnan(m->value));
  }
  // The force features do not need h(t); T falls back on Eq. 2 for the kink.
  EXPECT_EQ(f.f_res_kN_per_m.quality, Quality::kGood);
  EXPECT_NEAR(f.period_s.value, s.lf.terms().period_s,
              4 * f.period_s.std_error + kPeriodBiasRel * s.lf.terms().period_s);
}

TEST(FeatureExtraction, RunThatNeverCameToRestIsDoubtful) {
  // The producer says so (its stop rule ended the run at t_end).
  Synthetic s = MakeRecord(Case(3, 60, 8, 0.45), kSigmaF_kN_per_m, kSigmaH_m, 7);
  s.record.came_to_rest = false;
  s.record.t_rest_s.reset();
  CaseFeatures f = ExtractFeatures(s.record);
  EXPECT_EQ(f.f_res_kN_per_m.quality, Quality::kDoubtful);
  EXPECT_THAT(f.f_res_kN_per_m.note, HasSubstr("never came to rest"));
  EXPECT_FALSE(f.at_rest);
  EXPECT_EQ(f.k_res_star.quality, Quality::kDoubtful);

  // Unknown stop reason, record cut at 0.5 s while the mass still oscillates:
  // the steadiness test over the last 20 % catches it.
  const ImpactCase c = Case(3, 60, 8, 0.45);
  Synthetic cut = MakeRecord(c, kSigmaF_kN_per_m, kSigmaH_m, 8);
  const std::size_t n = static_cast<std::size_t>(0.5 / kDt_s) + 1;
  cut.record.t_s.resize(n);
  cut.record.f_kN_per_m.resize(n);
  cut.record.h_m.resize(n);
  cut.record.came_to_rest.reset();
  cut.record.t_rest_s.reset();
  f = ExtractFeatures(cut.record);
  EXPECT_EQ(f.f_res_kN_per_m.quality, Quality::kDoubtful);
  EXPECT_THAT(f.f_res_kN_per_m.note, HasSubstr("not steady"));
  EXPECT_THAT(f.f_res_kN_per_m.note, HasSubstr("last 20 % of the record"));
  EXPECT_FALSE(f.at_rest);

  // The same record run to rest, stop reason unknown: steady, good.
  Synthetic whole = MakeRecord(c, kSigmaF_kN_per_m, kSigmaH_m, 9);
  whole.record.came_to_rest.reset();
  whole.record.t_rest_s.reset();
  f = ExtractFeatures(whole.record);
  EXPECT_EQ(f.f_res_kN_per_m.quality, Quality::kGood) << f.f_res_kN_per_m.note;
  EXPECT_TRUE(f.at_rest);
}

TEST(FeatureExtraction, AShortWindowIsGoodWhereTheProducerCertifiedRest) {
  // Correlated noise at rest (AR(1), tau_int ~ 40) over a 0.2 s window: too
  // few independent samples to prove rest by itself, but the producer's stop
  // rule certified it (came_to_rest with t_rest), so f_res is good; without
  // the certificate the same window is doubtful.
  const ImpactCase c = Case(3, 60, 8, 0.45);
  Synthetic s = MakeRecord(c, 0.0, 0.0, 11);
  const double t_rest = *s.record.t_rest_s;
  std::size_t n = 0;
  while (n < s.record.t_s.size() && s.record.t_s[n] < t_rest + 0.2) ++n;
  s.record.t_s.resize(n);
  s.record.f_kN_per_m.resize(n);
  s.record.h_m.resize(n);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd(0.0, 1.0);
  double e = 0;
  for (std::size_t i = 0; i < n; ++i) {
    e = 0.95 * e + 5.0 * nd(rng);
    s.record.f_kN_per_m[i] += e;
  }
  const CaseFeatures certified = ExtractFeatures(s.record);
  EXPECT_EQ(certified.f_res_kN_per_m.quality, Quality::kGood) << certified.f_res_kN_per_m.note;
  s.record.came_to_rest.reset();
  const CaseFeatures unknown = ExtractFeatures(s.record);
  EXPECT_EQ(unknown.f_res_kN_per_m.quality, Quality::kDoubtful);
  EXPECT_THAT(unknown.f_res_kN_per_m.note, HasSubstr("independent samples"));
}

TEST(FeatureExtraction, ImpulseNoteNamesTheWindow) {
  const Synthetic s = MakeRecord(Case(3, 60, 8, 0.45), 0.0, 0.0, 0);
  const CaseFeatures f = ExtractFeatures(s.record);
  EXPECT_THAT(f.impulse_kNs_per_m.note, HasSubstr("whole record [0, "));
  EXPECT_TRUE(std::isnan(f.impulse_kNs_per_m.std_error));
}

ImpactRecord SmallValidRecord() {
  ImpactRecord r;
  r.impact = Case(3, 60, 8, 0.45);
  r.u_m_m_per_s = 160;
  for (int i = 0; i < 50; ++i) {
    r.t_s.push_back(1e-3 * i);
    r.f_kN_per_m.push_back(100.0);
  }
  return r;
}

std::string ErrorOf(const ImpactRecord& r, const FeatureExtractionOptions& o = {}) {
  try {
    ExtractFeatures(r, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(FeatureExtraction, BadInputNamesTheField) {
  ImpactRecord r = SmallValidRecord();
  EXPECT_NO_THROW(ExtractFeatures(r));

  ImpactRecord empty = r;
  empty.t_s.clear();
  empty.f_kN_per_m.clear();
  EXPECT_THAT(ErrorOf(empty), HasSubstr("t_s: the record is empty; must hold at least 8 samples"));

  ImpactRecord flat = r;
  flat.t_s[3] = flat.t_s[2];
  EXPECT_THAT(ErrorOf(flat),
              HasSubstr("t_s[3] = 0.002; must be > t_s[2] = 0.002 (time strictly increasing)"));

  ImpactRecord nan = r;
  nan.f_kN_per_m[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ErrorOf(nan), HasSubstr("f_kN_per_m[5] = nan; must be finite"));

  ImpactRecord h = r;
  h.h_m = {1.0, 2.0, 3.0};
  EXPECT_THAT(
      ErrorOf(h),
      HasSubstr(
          "h_m holds 3 samples; must be empty (no h(t) channel) or hold as many as t_s (50)"));

  ImpactRecord hnan = r;
  hnan.h_m.assign(50, 1.0);
  hnan.h_m[7] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ErrorOf(hnan), HasSubstr("h_m[7] = inf; must be finite"));

  ImpactRecord sizes = r;
  sizes.f_kN_per_m.pop_back();
  EXPECT_THAT(ErrorOf(sizes),
              HasSubstr("f_kN_per_m holds 49 samples; must hold as many as t_s (50)"));

  // Every violation at once, case and u_m included.
  ImpactRecord several = r;
  several.u_m_m_per_s = std::numeric_limits<double>::quiet_NaN();
  several.impact.h0_m = -1;
  several.t_rest_s = 7.0;
  const std::string msg = ErrorOf(several);
  EXPECT_THAT(msg, HasSubstr("u_m = nan; must be a finite number > 0"));
  EXPECT_THAT(msg, HasSubstr("impact.h0 = -1"));
  EXPECT_THAT(msg, HasSubstr("t_rest = 7 s; must lie within the record [0, 0.049] s"));

  FeatureExtractionOptions o;
  o.peak_drop_fraction = 1.5;
  o.min_rest_window_samples = 2;
  const std::string opt = ErrorOf(r, o);
  EXPECT_THAT(opt, HasSubstr("peak_drop_fraction = 1.5; must be in (0, 1)"));
  EXPECT_THAT(opt, HasSubstr("min_rest_window_samples = 2; must be >= 5"));
}

// tau_int and the correlated standard error on AR(1) noise x_i = phi x_{i-1}
// + e_i, phi = 0.8: tau_int = (1 + phi)/(1 - phi) = 9 (textbook). Over 400
// seeds the mean's 95 % interval must cover 0 in 91-99 % of them (binomial
// p = 0.95, n = 400: SD 1.1 %), and tau_int average within 10 % of 9.
TEST(CorrelatedMeanTest, Ar1CoverageAndTau) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> e(0.0, 1.0);
  const double phi = 0.8;
  int covered = 0;
  double tau_sum = 0;
  const int seeds = 400;
  std::vector<double> x(4000);
  for (int k = 0; k < seeds; ++k) {
    double v = e(rng) / std::sqrt(1 - phi * phi);
    for (double& xi : x) {
      v = phi * v + e(rng);
      xi = v;
    }
    const CorrelatedMean m = MeanWithCorrelatedError(x);
    EXPECT_FALSE(m.tau_capped);
    tau_sum += m.tau_int;
    if (std::abs(m.mean) <= 1.96 * m.std_error) ++covered;
  }
  EXPECT_GE(covered, static_cast<int>(0.91 * seeds));
  EXPECT_LE(covered, static_cast<int>(0.99 * seeds));
  EXPECT_NEAR(tau_sum / seeds, 9.0, 0.9);
}

TEST(CorrelatedMeanTest, WhiteNoiseAndEdges) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> e(0.0, 2.0);
  std::vector<double> x(10000);
  for (double& v : x) v = e(rng);
  const CorrelatedMean m = MeanWithCorrelatedError(x);
  EXPECT_NEAR(m.tau_int, 1.0, 0.1);
  EXPECT_NEAR(m.std_error, 2.0 / 100.0, 0.003);
  // A constant series: tau 1, error 0; a linear ramp: the lag sum hits its cap.
  const std::vector<double> flat(100, 3.0);
  EXPECT_EQ(MeanWithCorrelatedError(flat).std_error, 0.0);
  std::vector<double> ramp(100);
  for (std::size_t i = 0; i < ramp.size(); ++i) ramp[i] = static_cast<double>(i);
  bool capped = false;
  IntegratedAutocorrelationTime(ramp, &capped);
  EXPECT_TRUE(capped);
}

}  // namespace
}  // namespace impactfit::fit
