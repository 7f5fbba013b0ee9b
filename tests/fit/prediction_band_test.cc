// Prediction intervals (prediction_band.h): the discrepancy part exactly as
// documented, the coefficient part by the delta method (checked against the
// spread of the prediction under sampled coefficients), and refusal without
// either part.
#include "impactfit/fit/prediction_band.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "impactfit/core/error.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/student_t.h"

namespace impactfit::fit {
namespace {

CoefficientSet Published() { return data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set; }

ImpactCase T01() {
  ImpactCase c;
  c.h0_m = 3;
  c.alpha0_deg = 60;
  c.u0_m_per_s = 8;
  c.n0 = 0.45;
  return c;
}

TEST(PredictionBand, TheScatterAloneGivesLogSymmetricIntervalsOfTheStatedWidth) {
  CoefficientSet set = Published();
  set.scatter = {0.2, 0.1, 0.05, 0.12, 40};
  const LoadingFunction lf(T01(), set);
  Curve curve;
  lf.Sample(lf.SettleTime_s(), 1e-3, &curve);
  const PredictionSummary s = lf.Summarize(curve);
  const PredictionBand b = ComputePredictionBand(T01(), set, ContactHeightShape::kExponential, curve, 0.95);
  const double t = StudentTQuantile(0.975, 39);
  EXPECT_FALSE(b.with_coefficients);
  EXPECT_TRUE(b.with_scatter);
  EXPECT_NEAR(b.f_p_lo, s.f_p_kN_per_m * std::exp(-t * 0.2), 1e-9 * s.f_p_kN_per_m);
  EXPECT_NEAR(b.f_p_hi, s.f_p_kN_per_m * std::exp(t * 0.2), 1e-9 * s.f_p_kN_per_m);
  EXPECT_NEAR(b.impulse_hi / s.impulse_kNs_per_m, std::exp(t * 0.1), 1e-12);
  EXPECT_NEAR(b.f_res_lo / s.f_res_kN_per_m, std::exp(-t * 0.05), 1e-12);
  // Pointwise: +- t s_nrmse f_p around the curve, floored at 0.
  const std::size_t i = curve.t_s.size() / 2;
  EXPECT_NEAR(b.f_hi_kN_per_m[i] - curve.force_kN_per_m[i], t * 0.12 * s.f_p_kN_per_m, 1e-9);
  for (double lo : b.f_lo_kN_per_m) EXPECT_GE(lo, 0.0);
}

TEST(PredictionBand, TheCoefficientPartIsTheSpreadUnderSampledCoefficients) {
  // A covariance on the a1 and kres laws only: f_res = k_res* h_res*^2 scale
  // moves; its delta-method interval must match the 2.5/97.5 % quantiles of
  // f_res over coefficients drawn from that covariance (small errors, so the
  // function is near-linear over them).
  CoefficientSet set = Published();
  constexpr std::size_t N = kNumCoefficients;
  set.covariance.assign(N * N, 0.0);
  const double sa = 2e-4, sb = 0.01, se = 0.02;
  set.covariance[Index(Coef::kA1Slope) * N + Index(Coef::kA1Slope)] = sa * sa;
  set.covariance[Index(Coef::kA1Intercept) * N + Index(Coef::kA1Intercept)] = sb * sb;
  set.covariance[Index(Coef::kKresExponent) * N + Index(Coef::kKresExponent)] = se * se;
  const LoadingFunction lf(T01(), set);
  Curve curve;
  lf.Sample(lf.SettleTime_s(), 1e-3, &curve);
  const PredictionBand b = ComputePredictionBand(T01(), set, ContactHeightShape::kExponential, curve, 0.95);
  EXPECT_TRUE(b.with_coefficients);
  EXPECT_FALSE(b.with_scatter);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> z(0, 1);
  std::vector<double> f;
  for (int k = 0; k < 4000; ++k) {
    CoefficientSet d = set;
    d[Coef::kA1Slope] += sa * z(rng);
    d[Coef::kA1Intercept] += sb * z(rng);
    d[Coef::kKresExponent] += se * z(rng);
    f.push_back(LoadingFunction(T01(), d).ResidualForce_kN_per_m());
  }
  std::sort(f.begin(), f.end());
  const double lo = f[100], hi = f[3899];
  EXPECT_NEAR(b.f_res_lo, lo, 0.05 * (hi - lo));
  EXPECT_NEAR(b.f_res_hi, hi, 0.05 * (hi - lo));
  // No covariance on the u_r, c_n, b, c1, c2 laws: the residual force band
  // does not depend on them, the interval shrinks to the point without the
  // three entries.
  CoefficientSet none = Published();
  none.covariance.assign(N * N, 0.0);
  none.covariance[Index(Coef::kUrCoeff) * N + Index(Coef::kUrCoeff)] = 1e-6;
  const PredictionBand z0 = ComputePredictionBand(T01(), none, ContactHeightShape::kExponential, curve, 0.95);
  EXPECT_NEAR(z0.f_res_hi, lf.ResidualForce_kN_per_m(), 1e-9 * lf.ResidualForce_kN_per_m());
}

TEST(PredictionBand, ASetWithoutCovarianceOrScatterHasNoBand) {
  const CoefficientSet set = Published();
  const LoadingFunction lf(T01(), set);
  Curve curve;
  lf.Sample(1.0, 1e-3, &curve);
  EXPECT_THROW(ComputePredictionBand(T01(), set, ContactHeightShape::kExponential, curve, 0.95),
               InputError);
  CoefficientSet s = set;
  s.scatter = {0.2, 0.1, 0.05, 0.12, 40};
  EXPECT_THROW(ComputePredictionBand(T01(), s, ContactHeightShape::kExponential, curve, 1.5),
               InputError);
}

}  // namespace
}  // namespace impactfit::fit
