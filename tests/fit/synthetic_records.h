// Synthetic force-time records from the loading function itself (published
// coefficients, data/coefficients/published.json), sampled at 1 ms like the
// DEM output, with seeded white Gaussian noise; and the checks of extracted
// features against the function's own truth. Shared by
// features_extract_test.cc and features_extract_sweep_test.cc.
//
// Noise: sigma_f = 20 kN/m on the force (6 % of f_res, 0.4-2 % of f_p for
// the reference case T01) and sigma_h = 0.05 m on the contact height (a
// quarter grain, D = 0.2 m). Every tolerance is 4 reported standard errors
// (a correct error fails with probability 6e-5) plus the method's own bias,
// which FeatureExtraction.NoiselessBias bounds on the same cases without
// noise.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/features_extract.h"

namespace impactfit::fit::test_support {

using ::testing::HasSubstr;

constexpr double kSigmaF_kN_per_m = 20.0;
constexpr double kSigmaH_m = 0.05;
constexpr double kDt_s = 1e-3;
// Method bias bounds, established by NoiselessBias below.
constexpr double kPeriodBiasRel = 1e-4;
constexpr double kTimeBias_s = 1e-4;
constexpr double kValueBiasRel = 1e-4;
// f_p from a parabola over the top 5 % of the peak: the quartic term of
// cos^2 x = 1 - x^2 + x^4/3 reaches 8e-4 at the window edges (x^2 = 0.05)
// and about 1e-4 at the vertex (noiseless: 1.1e-4 at u0 = 2).
constexpr double kPeakValueBiasRel = 3e-4;

inline const CoefficientSet& Published() {
  static const CoefficientSet set =
      data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  return set;
}

inline ImpactCase Case(double h0, double alpha0, double u0, double n0) {
  ImpactCase c;
  c.h0_m = h0;
  c.alpha0_deg = alpha0;
  c.u0_m_per_s = u0;
  c.n0 = n0;
  return c;
}

struct Synthetic {
  LoadingFunction lf;
  ImpactRecord record;
  std::vector<double> f_clean_kN_per_m;
};

// The time from which the function is at rest to 1e-5: xi < 1e-5 and h
// within 1e-5 of its growth to h_res (the library's SettleTime_s uses 1e-3,
// which leaves 0.2 % of undecayed cos^2 in a window mean: cos^2 averages 1/2,
// not 0).
inline double RestTime_s(const LoadingFunction& lf) {
  const LoadingTerms<double>& p = lf.terms();
  const double l = std::log(1e5);
  double t_star = std::pow(l / p.c2, 1.0 / p.c1);
  if (p.h_res_star > 1.0) t_star = std::max(t_star, p.t_bar_star + l / p.b);
  return t_star * p.period_s;
}

// Samples to 1.5x the rest time; t_rest reported as the producer would.
inline Synthetic MakeRecord(const ImpactCase& c, double sigma_f, double sigma_h, unsigned seed,
                            double t_end_factor = 1.5) {
  Synthetic s{LoadingFunction(c, Published()), {}, {}};
  const double t_rest = RestTime_s(s.lf);
  Curve curve;
  s.lf.Sample(t_end_factor * t_rest, kDt_s, &curve);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nf(0.0, 1.0);
  ImpactRecord& r = s.record;
  r.id = "synthetic";
  r.source = "synthetic";
  r.impact = c;
  r.u_m_m_per_s = Published().material.u_m_m_per_s;
  r.t_s = curve.t_s;
  s.f_clean_kN_per_m = curve.force_kN_per_m;
  r.f_kN_per_m.resize(r.t_s.size());
  r.h_m.resize(r.t_s.size());
  for (std::size_t i = 0; i < r.t_s.size(); ++i) {
    r.f_kN_per_m[i] = s.f_clean_kN_per_m[i] + sigma_f * nf(rng);
    r.h_m[i] = s.lf.ContactHeightAt_m(r.t_s[i]) + sigma_h * nf(rng);
  }
  if (t_end_factor > 1.0) {
    r.came_to_rest = true;
    r.t_rest_s = t_rest;
  }
  return s;
}

// First local maximum of the noiseless function above half its maximum, on a
// 10 us grid: the reference for the first peak.
struct FunctionPeak {
  double t_s = 0, f_kN_per_m = 0;
};
inline FunctionPeak FirstMaxOfFunction(const LoadingFunction& lf, double t_end_s) {
  const double step = 1e-5;
  double gmax = 0;
  for (double t = 0; t <= t_end_s; t += 1e-4) gmax = std::max(gmax, lf.ForceAt_kN_per_m(t));
  double prev = lf.ForceAt_kN_per_m(0.0);
  if (lf.ForceAt_kN_per_m(step) < prev) return {0.0, prev};
  for (double t = step; t <= t_end_s; t += step) {
    const double cur = lf.ForceAt_kN_per_m(t);
    if (cur >= 0.5 * gmax && cur >= prev && cur > lf.ForceAt_kN_per_m(t + step)) return {t, cur};
    prev = cur;
  }
  return {};
}

inline double Smoothing_s(const ImpactCase& c) {
  return FeatureExtractionOptions{}.smoothing_transit_fraction * c.h0_m /
         Published().material.u_m_m_per_s;
}

// Checks every feature against the truth of the function; `bias_*` are
// added to the 4-SE noise tolerance.
// `max_rel_se_T`: the precision of T the data afford, which scales with the
// oscillation amplitude over the noise.
inline void ExpectRecovered(const Synthetic& s, const CaseFeatures& f, double sigma_f,
                            double sigma_h, double max_rel_se_T) {
  const ImpactCase& c = s.record.impact;
  const LoadingTerms<double>& p = s.lf.terms();
  const std::size_t n_rest = static_cast<std::size_t>(
      s.record.t_s.end() -
      std::lower_bound(s.record.t_s.begin(), s.record.t_s.end(), *s.record.t_rest_s));

  EXPECT_EQ(f.period_s.quality, Quality::kGood) << f.period_s.note;
  EXPECT_NEAR(f.period_s.value, p.period_s, 4 * f.period_s.std_error + kPeriodBiasRel * p.period_s);
  EXPECT_LT(f.period_s.std_error, max_rel_se_T * p.period_s);
  EXPECT_NEAR(f.u_r_m_per_s.value, p.u_r_m_per_s,
              4 * f.u_r_m_per_s.std_error + kPeriodBiasRel * p.u_r_m_per_s);

  // f_res: white noise, so the error must be sigma/sqrt(n) (tau_int ~ 1).
  EXPECT_EQ(f.f_res_kN_per_m.quality, Quality::kGood) << f.f_res_kN_per_m.note;
  EXPECT_TRUE(f.at_rest);
  const double fres = s.lf.ResidualForce_kN_per_m();
  EXPECT_NEAR(f.f_res_kN_per_m.value, fres, 4 * f.f_res_kN_per_m.std_error + kValueBiasRel * fres);
  if (sigma_f > 0) {
    const double se_white = sigma_f / std::sqrt(static_cast<double>(n_rest));
    EXPECT_GT(f.f_res_kN_per_m.std_error, 0.8 * se_white);
    EXPECT_LT(f.f_res_kN_per_m.std_error, 1.25 * se_white);
  }
  const double hres = p.h_res_star * c.h0_m;
  EXPECT_EQ(f.h_res_m.quality, Quality::kGood) << f.h_res_m.note;
  EXPECT_NEAR(f.h_res_m.value, hres, 4 * f.h_res_m.std_error + kValueBiasRel * hres);
  if (sigma_h > 0) {
    const double se_white = sigma_h / std::sqrt(static_cast<double>(n_rest));
    EXPECT_GT(f.h_res_m.std_error, 0.8 * se_white);
    EXPECT_LT(f.h_res_m.std_error, 1.25 * se_white);
  }
  EXPECT_NEAR(f.h_res_star.value, p.h_res_star,
              4 * f.h_res_star.std_error + kValueBiasRel * p.h_res_star);
  EXPECT_NEAR(f.k_res_star.value, p.k_res_star,
              4 * f.k_res_star.std_error + 3 * kValueBiasRel * p.k_res_star);

  double impulse_clean = 0;
  const auto& t = s.record.t_s;
  for (std::size_t i = 1; i < t.size(); ++i)
    impulse_clean += 0.5 * (s.f_clean_kN_per_m[i] + s.f_clean_kN_per_m[i - 1]) * (t[i] - t[i - 1]);
  // Sum of n independent noises times dt: sigma dt sqrt(n).
  EXPECT_NEAR(
      f.impulse_kNs_per_m.value, impulse_clean,
      4 * sigma_f * kDt_s * std::sqrt(static_cast<double>(t.size())) + 1e-9 * impulse_clean);
  EXPECT_EQ(f.c1.quality, Quality::kMissing);
  EXPECT_THAT(f.c1.note, HasSubstr("Eq. 7 fit"));
}

inline void ExpectFirstPeak(const Synthetic& s, const CaseFeatures& f) {
  const FunctionPeak fp = FirstMaxOfFunction(s.lf, s.record.t_s.back());
  EXPECT_EQ(f.t_p_s.quality, Quality::kGood) << f.t_p_s.note;
  EXPECT_NEAR(f.t_p_s.value, fp.t_s, 4 * f.t_p_s.std_error + kTimeBias_s);
  EXPECT_NEAR(f.f_p_kN_per_m.value, fp.f_kN_per_m,
              4 * f.f_p_kN_per_m.std_error + kPeakValueBiasRel * fp.f_kN_per_m);
}

inline void ExpectArrivalAndGrowth(const Synthetic& s, const CaseFeatures& f) {
  const LoadingTerms<double>& p = s.lf.terms();
  EXPECT_EQ(f.t_bar_s.quality, Quality::kGood) << f.t_bar_s.note;
  EXPECT_NEAR(f.t_bar_s.value, s.record.impact.TBar_s(), 4 * f.t_bar_s.std_error + kTimeBias_s);
  EXPECT_EQ(f.b.quality, Quality::kGood) << f.b.note;
  EXPECT_NEAR(f.b.value, p.b, 4 * f.b.std_error + kPeriodBiasRel * p.b);
}

}  // namespace impactfit::fit::test_support
