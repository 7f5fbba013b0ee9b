#include "impactfit/fit/validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "impactfit/core/error.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"

namespace impactfit::fit {
namespace {

LoadingFunction T01() {
  ImpactCase c;
  c.h0_m = 3;
  c.alpha0_deg = 60;
  c.u0_m_per_s = 8;
  c.n0 = 0.45;
  return LoadingFunction(c, data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set);
}

TEST(Validation, PerfectRecordHasZeroErrors) {
  const LoadingFunction lf = T01();
  Curve curve;
  lf.Sample(3.0, 1e-3, &curve);
  const auto c = CompareWithRecord(lf, curve.t_s, curve.force_kN_per_m, lf.ResidualForce_kN_per_m());
  EXPECT_LT(c.nrmse, 1e-12);
  EXPECT_NEAR(c.peak_error, 0.0, 1e-12);
  EXPECT_NEAR(c.impulse_error, 0.0, 1e-12);
  ASSERT_TRUE(c.residual_error.has_value());
  EXPECT_NEAR(*c.residual_error, 0.0, 1e-12);
}

TEST(Validation, ScaledRecordGivesKnownRelativeErrors) {
  // A record 20 % above the prediction everywhere: predicted/measured - 1 =
  // 1/1.2 - 1 = -1/6 for peak and impulse, and nrmse = 0.2 rms(f)/peak, the
  // peak of the record averaged over w = 0.5 h0/u_m (validation.h).
  const LoadingFunction lf = T01();
  Curve curve;
  lf.Sample(3.0, 1e-3, &curve);
  std::vector<double> meas(curve.force_kN_per_m);
  double sq = 0;
  for (double& f : meas) {
    sq += (0.2 * f) * (0.2 * f);
    f *= 1.2;
  }
  const double w = 0.5 * 3.0 / 160.0;  // T01: h0 = 3 m, published u_m = 160 m/s
  double peak = 0, raw_peak = 0;
  for (std::size_t i = 0; i < meas.size(); ++i) {
    double s = 0;
    int n = 0;
    for (std::size_t j = 0; j < meas.size(); ++j)
      if (std::abs(curve.t_s[j] - curve.t_s[i]) <= 0.5 * w + 1e-12) s += meas[j], ++n;
    peak = std::max(peak, s / n);
    raw_peak = std::max(raw_peak, meas[i]);
  }
  EXPECT_LT(peak, raw_peak);  // the averaging is not a no-op on this curve
  const auto c = CompareWithRecord(lf, curve.t_s, meas, 1.2 * lf.ResidualForce_kN_per_m());
  EXPECT_NEAR(c.peak_error, -1.0 / 6.0, 1e-12);
  EXPECT_NEAR(c.impulse_error, -1.0 / 6.0, 1e-12);
  EXPECT_NEAR(*c.residual_error, -1.0 / 6.0, 1e-12);
  EXPECT_NEAR(c.nrmse, std::sqrt(sq / static_cast<double>(meas.size())) / peak, 1e-12);
}

TEST(Validation, BadRecordsAreClearErrors) {
  const LoadingFunction lf = T01();
  const std::vector<double> t{0, 0.1, 0.1}, f{1, 2, 3};
  try {
    CompareWithRecord(lf, t, f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not strictly increasing at sample 2"), std::string::npos);
  }
  EXPECT_THROW(CompareWithRecord(lf, std::vector<double>{0, 1}, std::vector<double>{0, std::nan("")}),
               InputError);
  EXPECT_THROW(CompareWithRecord(lf, std::vector<double>{0}, std::vector<double>{1}), InputError);
  EXPECT_THROW(CompareWithRecord(lf, std::vector<double>{0, 1}, std::vector<double>{0, -1}),
               InputError);
}

}  // namespace
}  // namespace impactfit::fit
