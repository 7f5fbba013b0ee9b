// The global fit against whole curves generated from a "true" coefficient set.
#include "impactfit/fit/global_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "impactfit/core/error.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"

namespace impactfit::fit {
namespace {

std::vector<GlobalFitCase> Cases(const CoefficientSet& truth, bool with_height, double noise) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<GlobalFitCase> out;
  for (double h0 : {2.0, 3.0, 4.0})
    for (double alpha0 : {40.0, 60.0, 90.0})
      for (double u0 : {4.0, 8.0, 12.0})
        for (double n0 : {0.40, 0.45, 0.50}) {
          if (n0 != 0.45 && (h0 != 3.0 || u0 != 8.0)) continue;  // n0 varies at the reference
          GlobalFitCase c;
          c.impact.h0_m = h0;
          c.impact.alpha0_deg = alpha0;
          c.impact.u0_m_per_s = u0;
          c.impact.n0 = n0;
          c.u_m_m_per_s = truth.material.u_m_m_per_s;
          c.id = std::to_string(out.size());
          const LoadingFunction lf(c.impact, truth);
          Curve curve;
          lf.Sample(std::min(lf.SettleTime_s(), 4.0), 4e-3, &curve);
          const double fp = lf.Summarize(curve).f_p_kN_per_m;
          c.t_s = curve.t_s;
          for (double f : curve.force_kN_per_m) c.f_kN_per_m.push_back(f + noise * fp * gauss(rng));
          if (with_height)
            for (double t : curve.t_s) c.h_m.push_back(lf.ContactHeightAt_m(t) + noise * h0 * gauss(rng));
          out.push_back(std::move(c));
        }
  return out;
}

TEST(GlobalFit, LowersTheErrorAndRecoversShiftedCoefficients) {
  const CoefficientSet published = data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  CoefficientSet truth = published;
  truth[Coef::kUrCoeff] *= 1.10;
  truth[Coef::kC2Slope] *= 1.15;
  truth[Coef::kCnSlope] *= 0.8;
  const auto cases = Cases(truth, /*with_height=*/true, /*noise=*/0.01);
  const GlobalFitResult r = FitGlobal(cases, published);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LT(r.rms_nrmse_final, 0.3 * r.rms_nrmse_start) << FormatGlobalFit(r, published);
  // Well-informed coefficients land close to the truth (1 % noise on every sample).
  EXPECT_NEAR(r.values[Index(Coef::kUrCoeff)], truth[Coef::kUrCoeff], 0.02 * truth[Coef::kUrCoeff]);
  EXPECT_NEAR(r.values[Index(Coef::kC2Slope)], truth[Coef::kC2Slope], 0.05 * truth[Coef::kC2Slope]);
  EXPECT_NEAR(r.values[Index(Coef::kA1Slope)], truth[Coef::kA1Slope], 0.05 * truth[Coef::kA1Slope]);
}

TEST(GlobalFit, BadCasesAreErrors) {
  const CoefficientSet published = data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  EXPECT_THROW(FitGlobal({}, published), InputError);
  GlobalFitCase c;
  c.impact.h0_m = 3;
  c.impact.alpha0_deg = 60;
  c.impact.u0_m_per_s = 8;
  c.impact.n0 = 0.45;
  c.u_m_m_per_s = 160;
  c.t_s = {0, 1, 2};
  c.f_kN_per_m = {0, 1};
  EXPECT_THROW(FitGlobal({c}, published), InputError);
}

}  // namespace
}  // namespace impactfit::fit
