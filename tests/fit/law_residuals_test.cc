// Every cost functor of the law fits and of the Eq. 7 fit against
// ceres::GradientChecker (central differences), at points chosen on each
// branch of the piecewise laws and at the hard cases (t* = 0 with c1 < 1).
#include "impactfit/fit/law_residuals.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "impactfit/fit/decay_fit.h"

namespace impactfit::fit {
namespace {

constexpr double kRelativePrecision = 1e-7;

// GradientChecker differentiates by Ridders' extrapolation; its default
// initial step (1e-2 relative) is coarse for these curved laws, so start at
// 1e-4 (the extrapolation then converges to ~1e-10).
ceres::NumericDiffOptions CheckerOptions() {
  ceres::NumericDiffOptions o;
  o.ridders_relative_initial_step_size = 1e-4;
  return o;
}

template <typename Functor, int P>
void ExpectGradientsMatch(const Functor& functor, std::vector<double> p, const char* what) {
  ASSERT_EQ(p.size(), static_cast<std::size_t>(P));
  ceres::AutoDiffCostFunction<Functor, 1, P> cost(new Functor(functor));
  const ceres::NumericDiffOptions numeric = CheckerOptions();
  const ceres::GradientChecker checker(&cost, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr),
                                       numeric);
  ceres::GradientChecker::ProbeResults results;
  const double* blocks[] = {p.data()};
  EXPECT_TRUE(checker.Probe(blocks, kRelativePrecision, &results)) << what << ": " << results.error_log;
  EXPECT_TRUE(results.return_value) << what;
  // The derivative must not be identically zero for a coefficient the case
  // depends on (a checker comparing zero with zero proves nothing).
  double norm = 0;
  for (int i = 0; i < P; ++i) norm += std::fabs(results.jacobians[0](0, i));
  EXPECT_GT(norm, 0.0) << what;
}

LawObservation Obs(double fr0, double alpha0, double y) {
  LawObservation o;
  o.fr0 = fr0;
  o.alpha0_deg = alpha0;
  o.psi0 = 0.034;
  o.u_m_m_per_s = 160;
  o.y = y;
  o.factor = 1.7;
  return o;
}

TEST(LawResidualsTest, A1PassesGradientChecker) {
  for (double alpha0 : {40.0, 60.0, 90.0})
    ExpectGradientsMatch<LawResidual<A1Model>, 2>({Obs(0.9, alpha0, 1.2), {}}, {0.015, -0.44}, "a1");
}

TEST(LawResidualsTest, KresPassesGradientCheckerOnEveryBranch) {
  const KresModel model{3.85};
  // Linear branch (Fr0 < break), plateau (break <= Fr0 <= 1), power branch (Fr0 > 1).
  ExpectGradientsMatch<LawResidual<KresModel>, 2>({Obs(0.30, 60, 2.9), model}, {0.41, -2.5}, "kres linear");
  ExpectGradientsMatch<LawResidual<KresModel>, 2>({Obs(1.8, 60, 1.5), model}, {0.41, -2.5}, "kres power");
  // On the plateau the residual does not depend on either coefficient: check
  // the derivative is exactly zero there.
  ceres::AutoDiffCostFunction<LawResidual<KresModel>, 1, 2> plateau(
      new LawResidual<KresModel>{Obs(0.7, 60, 3.5), model});
  double p[2] = {0.41, -2.5}, r = 0, j[2] = {1, 1};
  const double* blocks[] = {p};
  double* jacs[] = {j};
  ASSERT_TRUE(plateau.Evaluate(blocks, &r, jacs));
  EXPECT_DOUBLE_EQ(j[0], 0.0);
  EXPECT_DOUBLE_EQ(j[1], 0.0);
  EXPECT_NEAR(r, 1.7 * (3.5 - 3.85), 1e-12);
}

TEST(LawResidualsTest, CnPassesGradientChecker) {
  ExpectGradientsMatch<LawResidual<CnModel>, 2>({Obs(1.4, 60, 0.4), {}}, {3.5, 0.3}, "cn");
}

TEST(LawResidualsTest, GrowthPassesGradientCheckerCentredAndScaled) {
  const GrowthModel model{65.0, 25.0};
  for (double alpha0 : {40.0, 65.0, 90.0})
    ExpectGradientsMatch<LawResidual<GrowthModel>, 4>({Obs(1.1, alpha0, 1.0), model},
                                                      {-1.2, 2.6, -4.3, 2.0}, "b");
}

TEST(LawResidualsTest, UrPassesGradientChecker) {
  ExpectGradientsMatch<LawResidual<UrModel>, 2>({Obs(0.5, 60, 40), {}}, {0.194, -0.5}, "ur");
  ExpectGradientsMatch<LawResidual<UrModel>, 2>({Obs(2.7, 60, 20), {}}, {0.194, -0.5}, "ur high Fr0");
}

TEST(LawResidualsTest, C1AndC2PassGradientChecker) {
  ExpectGradientsMatch<LawResidual<C1Model>, 3>({Obs(1.2, 80, 0.7), {}}, {1.3, -0.0026, 0.55}, "c1");
  ExpectGradientsMatch<LawResidual<C2Model>, 3>({Obs(1.2, 80, 1.2), {}}, {0.72, 0.009, -0.257}, "c2");
}

// Measured terms of a reference-like case (h0 3 m, alpha0 60, u0 8 m/s).
LoadingTerms<double> ReferenceTerms(double alpha0_deg) {
  ImpactCase c;
  c.h0_m = 3;
  c.alpha0_deg = alpha0_deg;
  c.u0_m_per_s = 8;
  c.n0 = 0.45;
  MeasuredCaseTerms m;
  m.period_s = 0.09;
  m.t_p_s = alpha0_deg >= 90 ? 0.0 : 0.05;
  m.h_res_star = 1.6;
  m.b = 1.3;
  m.f_res_kN_per_m = 425;
  m.u_m_m_per_s = 160;
  return BuildMeasuredTerms(c, m);
}

TEST(LawResidualsTest, DecayCurvePassesGradientChecker) {
  const LoadingTerms<double> terms = ReferenceTerms(60);
  for (double t_star : {0.3, 1.0, 2.5, 7.0})
    ExpectGradientsMatch<DecayCurveResidual, 2>({t_star, 3.0, 1.0, &terms}, {0.9, 0.6}, "Eq. 7");
}

TEST(LawResidualsTest, DecayCurveAtTimeZeroWithC1BelowOneIsFinite) {
  // t* = 0 with c1 < 1: t*^c1 has an infinite derivative; the functor must
  // return finite values (xi = 1, derivative 0) and pass the checker's
  // comparison (numeric differences at t* = 0 are exactly 0 too).
  for (double alpha0 : {60.0, 90.0}) {
    const LoadingTerms<double> terms = ReferenceTerms(alpha0);
    ceres::AutoDiffCostFunction<DecayCurveResidual, 1, 2> cost(
        new DecayCurveResidual{0.0, 2.0, 1.0, &terms});
    const ceres::NumericDiffOptions numeric = CheckerOptions();
    const ceres::GradientChecker checker(&cost, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr),
                                         numeric);
    ceres::GradientChecker::ProbeResults results;
    std::vector<double> p = {0.5, 0.6};
    const double* blocks[] = {p.data()};
    EXPECT_TRUE(checker.Probe(blocks, kRelativePrecision, &results)) << results.error_log;
    ASSERT_TRUE(results.return_value);
    EXPECT_TRUE(std::isfinite(results.residuals(0)));
    EXPECT_DOUBLE_EQ(results.jacobians[0](0, 0), 0.0);
    EXPECT_DOUBLE_EQ(results.jacobians[0](0, 1), 0.0);
    // And just after t* = 0 the derivative is large but finite.
    ExpectGradientsMatch<DecayCurveResidual, 2>({1e-3, 2.0, 1.0, &terms}, {0.5, 0.6}, "Eq. 7 t* = 1e-3");
  }
}

TEST(LawResidualsTest, WholeCurveCostPassesGradientCheckerFromTimeZero) {
  // The curve cost the fit uses, over samples from t* = 0 (c1 < 1) past the
  // peak and into the decay, at alpha0 = 60 and 90.
  for (double alpha0 : {60.0, 90.0}) {
    const LoadingTerms<double> terms = ReferenceTerms(alpha0);
    const std::vector<double> t_star = {0.0, 1e-3, 0.2, 0.55, 1.0, 2.0, 4.0, 9.0};
    const std::vector<double> f_star(t_star.size(), 2.5);
    ceres::AutoDiffCostFunction<DecayCurveCost, ceres::DYNAMIC, 2> cost(
        new DecayCurveCost{&t_star, &f_star, 1.0, &terms}, static_cast<int>(t_star.size()));
    const ceres::NumericDiffOptions numeric = CheckerOptions();
    const ceres::GradientChecker checker(&cost, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr),
                                         numeric);
    ceres::GradientChecker::ProbeResults results;
    std::vector<double> p = {0.5, 0.6};
    const double* blocks[] = {p.data()};
    EXPECT_TRUE(checker.Probe(blocks, kRelativePrecision, &results)) << results.error_log;
    ASSERT_TRUE(results.return_value);
    EXPECT_TRUE(results.jacobians[0].allFinite());
    EXPECT_GT(results.jacobians[0].cwiseAbs().sum(), 0.0);
    // Same residuals as the per-sample functor.
    for (std::size_t i = 0; i < t_star.size(); ++i) {
      const DecayCurveResidual one{t_star[i], f_star[i], 1.0, &terms};
      double r = 0;
      ASSERT_TRUE(one(p.data(), &r));
      EXPECT_DOUBLE_EQ(r, results.residuals(static_cast<Eigen::Index>(i)));
    }
  }
}

}  // namespace
}  // namespace impactfit::fit
