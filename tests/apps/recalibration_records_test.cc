// The chain on the bundled paper-resolution records (data/records/paper80),
// as `impactfit recalibrate` runs it (the staged fit, then the global fit
// from it, the result): every law fitted, the global fit's leave-one-out
// coverage of the 95 % prediction intervals of f_max, impulse and f_res
// between 85 and 99 %, and the refit's leave-one-out errors no worse than
// the published coefficients' on all four measures: the NRMSE of f(t),
// f_max, the impulse and f_res.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <thread>

#include "impactfit/pipeline/feature_sources.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/cross_validation.h"
#include "impactfit/fit/decay_law_fit.h"
#include "impactfit/fit/law_fits.h"

namespace impactfit {
namespace {
namespace fs = std::filesystem;

TEST(RecalibrationRecords, BundledRecordsGiveCalibratedIntervalsAndABetterRefit) {
  const fs::path dir = data::PackagedDataDir() / "records" / "paper80";
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".h5") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 80u);
  const fit::CoefficientSet published =
      data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  pipeline::ExtractionSettings settings;
  settings.default_u_m_m_per_s = published.material.u_m_m_per_s;
  settings.law_start = &published;
  const std::vector<fit::CaseFeatures> cases = pipeline::LoadFeatures(files, settings);
  const pipeline::CaseCurves all_curves =
      pipeline::LoadCurves(files, cases, settings.default_u_m_m_per_s, "test");
  const fit::FitChainResult fit = fit::FitLawsToRecords(cases, all_curves.records, published, {});
  for (const auto& c : fit.coefficients)
    EXPECT_EQ(c.status, fit::EstimateStatus::kFitted) << c.name << ": " << c.reason;
  {
    // The global fit over the in-domain cases converges with a covariance.
    const fit::ValidityPartition inside = fit::PartitionByValidity(cases, published.domain);
    std::vector<fit::GlobalFitCase> in_curves;
    for (std::size_t i = 0; i < cases.size(); ++i)
      for (const auto& c : inside.inside)
        if (c.id == cases[i].id) in_curves.push_back(all_curves.curves[i]);
    const fit::GlobalFitResult g = fit::FitGlobal(
        in_curves, fit::FittedCoefficientSet(fit, published, inside.inside, "staged"));
    EXPECT_TRUE(g.converged) << g.message;
    EXPECT_TRUE(g.std_errors.has_value()) << g.covariance_error;
  }

  const fit::ValidityPartition part = fit::PartitionByValidity(cases, published.domain);
  ASSERT_EQ(part.inside.size(), 39u);
  std::set<std::string> inside;
  for (const auto& c : part.inside) inside.insert(c.id);
  std::vector<fs::path> used_files;
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (inside.count(cases[i].id)) used_files.push_back(files[i]);
  const pipeline::CaseCurves curves =
      pipeline::LoadCurves(used_files, part.inside, settings.default_u_m_m_per_s, "test");
  const fit::CrossValidationResult cv =
      fit::LeaveOneOut(part.inside, curves.records, published, {}, nullptr, &curves.curves,
                       static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  ASSERT_EQ(cv.compared, 39);
  const fit::Coverage cover = fit::LeaveOneOutCoverage(cv, 0.95);
  std::printf("coverage of the 95 %% intervals: f_max %.3f, impulse %.3f, f_res %.3f (%d folds)\n",
              cover.f_p, cover.impulse, cover.f_res, cover.folds);
  for (double c : {cover.f_p, cover.impulse, cover.f_res}) {
    EXPECT_GE(c, 0.85);
    EXPECT_LE(c, 0.99);
  }
  std::printf("leave-one-out, published vs refit: NRMSE %.4f %.4f, f_max %.4f %.4f, impulse %.4f "
              "%.4f, f_res %.4f %.4f\n",
              cv.mean_nrmse_published, cv.mean_nrmse_refitted, cv.mean_abs_peak_error_published,
              cv.mean_abs_peak_error_refitted, cv.mean_abs_impulse_error_published,
              cv.mean_abs_impulse_error_refitted, cv.mean_abs_residual_error_published,
              cv.mean_abs_residual_error_refitted);
  EXPECT_LE(cv.mean_nrmse_refitted, cv.mean_nrmse_published);
  EXPECT_LE(cv.mean_abs_peak_error_refitted, cv.mean_abs_peak_error_published);
  EXPECT_LE(cv.mean_abs_impulse_error_refitted, cv.mean_abs_impulse_error_published);
  EXPECT_LE(cv.mean_abs_residual_error_refitted, cv.mean_abs_residual_error_published);
}

}  // namespace
}  // namespace impactfit
