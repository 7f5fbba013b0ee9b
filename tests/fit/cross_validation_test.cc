// Leave-one-out cross-validation on data generated from a "true" coefficient
// set that differs from the published one: the refitted function must predict
// the held-out records better than the published one.
#include "impactfit/fit/cross_validation.h"

#include <gtest/gtest.h>

#include "impactfit/core/error.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/synthetic_features.h"

namespace impactfit::fit {
namespace {

TEST(CrossValidation, RefitBeatsPublishedOnDataFromOtherCoefficients) {
  const CoefficientSet published =
      data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  CoefficientSet truth = published;
  truth[Coef::kA1Slope] *= 1.15;    // higher residual heights
  truth[Coef::kUrCoeff] *= 1.2;     // shorter periods
  truth[Coef::kC2Slope] *= 1.25;    // faster decay
  std::vector<ImpactCase> impacts;
  for (double h0 : {2.0, 3.0})
    for (double alpha0 : {40.0, 60.0, 80.0, 90.0})
      for (double u0 : {4.0, 8.0, 12.0}) {
        ImpactCase c;
        c.h0_m = h0;
        c.alpha0_deg = alpha0;
        c.u0_m_per_s = u0;
        c.n0 = 0.45;
        c.L_m = 60;
        impacts.push_back(c);
      }
  // n0 varies too, so that the cn law (slope against Psi0) is identifiable.
  for (double n0 : {0.40, 0.50}) {
    ImpactCase c = impacts[4];
    c.n0 = n0;
    impacts.push_back(c);
  }
  SyntheticFeatureOptions noise;
  noise.seed = 7;
  std::vector<CaseFeatures> features = SyntheticFeatures(impacts, truth, noise);
  std::vector<CaseRecord> records;
  for (std::size_t i = 0; i < impacts.size(); ++i) {
    const ImpactCase& c = impacts[i];
    const LoadingFunction lf(c, truth);
    // The measured residual force, as extraction reports it from the record.
    features[i].f_res_kN_per_m = {lf.ResidualForce_kN_per_m(), 0.0, Quality::kGood, ""};
    Curve curve;
    lf.Sample(lf.SettleTime_s(), 5e-3, &curve);
    records.push_back({curve.t_s, curve.force_kN_per_m});
  }
  LawFitOptions options;
  const CrossValidationResult r = LeaveOneOut(features, records, published, options);
  ASSERT_EQ(r.folds.size(), impacts.size());
  EXPECT_EQ(r.compared, static_cast<int>(impacts.size()));
  EXPECT_LT(r.mean_nrmse_refitted, 0.5 * r.mean_nrmse_published)
      << FormatCrossValidation(r);
  EXPECT_LT(r.mean_abs_residual_error_refitted, 0.5 * r.mean_abs_residual_error_published);
  EXPECT_LT(r.mean_abs_impulse_error_refitted, r.mean_abs_impulse_error_published);
  EXPECT_NE(FormatCrossValidation(r).find("mean over"), std::string::npos);
  // Folds fitted two at a time: the same folds, bit for bit.
  const CrossValidationResult r2 = LeaveOneOut(features, records, published, options, nullptr, nullptr, 2);
  EXPECT_EQ(FormatCrossValidation(r2), FormatCrossValidation(r));
  EXPECT_EQ(r2.mean_nrmse_refitted, r.mean_nrmse_refitted);
  EXPECT_EQ(r2.mean_abs_impulse_error_refitted, r.mean_abs_impulse_error_refitted);
}

TEST(CrossValidation, RejectsMismatchedInputs) {
  const CoefficientSet published =
      data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  std::vector<CaseFeatures> cases(3);
  std::vector<CaseRecord> records(2);
  EXPECT_THROW(LeaveOneOut(cases, records, published, {}), InputError);
  cases.resize(2);
  EXPECT_THROW(LeaveOneOut(cases, records, published, {}), InputError);
  cases.resize(3);
  records.resize(3);
  EXPECT_THROW(LeaveOneOut(cases, records, published, {}, nullptr, nullptr, 0), InputError);
}

}  // namespace
}  // namespace impactfit::fit
