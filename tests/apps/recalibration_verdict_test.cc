// The verdict of a recalibration (recalibration_report.h): for design only
// when every condition holds, and each failing condition alone turns it into
// "check of the chain only".
#include <gtest/gtest.h>

#include "impactfit/pipeline/recalibration_report.h"

namespace impactfit::pipeline {
namespace {

RecalibrationReport GoodRefit() {
  RecalibrationReport r;
  r.paper_resolution = true;
  for (const auto& info : fit::CoefficientTable()) {
    fit::CoefficientEstimate e;
    e.id = info.id;
    e.name = std::string(info.name);
    e.law = std::string(info.law);
    e.published = 1.0;
    e.status = fit::EstimateStatus::kFitted;
    e.value = 1.01;
    e.std_error = 0.02;
    e.ci95 = std::pair{0.97, 1.05};
    r.fit.coefficients.push_back(e);
  }
  for (const auto& law : fit::LawNames()) {
    fit::LawFitResult l;
    l.law = std::string(law);
    l.converged = true;
    for (const auto& e : r.fit.coefficients)
      if (e.law == l.law) l.coefficients.push_back(e);
    r.fit.laws.push_back(l);
  }
  fit::CrossValidationResult cv;
  cv.compared = 40;
  cv.mean_nrmse_published = 0.15;
  cv.mean_nrmse_refitted = 0.12;
  cv.mean_abs_peak_error_published = 0.2;
  cv.mean_abs_peak_error_refitted = 0.18;
  cv.mean_abs_impulse_error_published = 0.16;
  cv.mean_abs_impulse_error_refitted = 0.10;
  cv.mean_abs_residual_error_published = 0.17;
  cv.mean_abs_residual_error_refitted = 0.09;
  r.cross_validation = cv;
  r.verification = {"C72 re-simulated: bit for bit"};
  r.verification_exact = true;
  r.refit_domain.h0_m = {2, 5};
  return r;
}

TEST(RecalibrationVerdict, AGoodRefitIsForDesignInsideItsDomain) {
  const Verdict v = JudgeRecalibration(GoodRefit());
  EXPECT_TRUE(v.for_design);
  EXPECT_NE(v.use.find("Use for design inside the validity domain"), std::string::npos) << v.use;
  EXPECT_NE(v.use.find("h0 2-5 m"), std::string::npos) << v.use;
  ASSERT_GE(v.findings.size(), 3u);
  EXPECT_NE(v.findings[0].find("7 of 7 laws"), std::string::npos) << v.findings[0];
  EXPECT_NE(v.findings[1].find("18 of 18 published values"), std::string::npos) << v.findings[1];
}

TEST(RecalibrationVerdict, EachFailingConditionMakesItACheckOfTheChainOnly) {
  std::vector<std::pair<std::string, RecalibrationReport>> bad;
  {
    auto r = GoodRefit();
    r.paper_resolution = false;
    bad.emplace_back("coarse resolution", r);
  }
  {
    auto r = GoodRefit();
    r.fit.coefficients[4].status = fit::EstimateStatus::kNotIdentifiable;
    r.fit.coefficients[4].value.reset();
    bad.emplace_back("a coefficient not identifiable", r);
  }
  {
    auto r = GoodRefit();
    r.cross_validation->mean_abs_peak_error_refitted = 0.3;  // worse than published 0.2
    bad.emplace_back("worse on f_max", r);
  }
  {
    auto r = GoodRefit();
    r.cross_validation.reset();
    bad.emplace_back("no validation", r);
  }
  {
    auto r = GoodRefit();
    r.verification_exact = false;
    bad.emplace_back("a record not reproduced", r);
  }
  {
    auto r = GoodRefit();
    r.failed_runs = {"C12: incomplete"};
    bad.emplace_back("a failed run", r);
  }
  for (const auto& [why, r] : bad) {
    const Verdict v = JudgeRecalibration(r);
    EXPECT_FALSE(v.for_design) << why;
    EXPECT_NE(v.use.find("Check of the chain only, not for design"), std::string::npos) << why;
  }
  // The worse metric is named as such.
  auto r = GoodRefit();
  r.cross_validation->mean_abs_peak_error_refitted = 0.3;
  const Verdict v = JudgeRecalibration(r);
  bool named = false;
  for (const auto& f : v.findings) named = named || f.find("f_max 0.3 vs 0.2 (**worse**)") != std::string::npos;
  EXPECT_TRUE(named);
}

}  // namespace
}  // namespace impactfit::pipeline
