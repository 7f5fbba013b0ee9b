// The full extract -> fit chain on synthetic force-time DATASETS: Eq. 7 and
// Eq. 17 with the published coefficients over the 80-case design, with
// seeded multiplicative noise (each sample times 1 + eps, eps ~ N(0, sigma)),
// written as HDF5 datasets, read back and extracted exactly as
// `impactfit fit` / `recalibrate` do (pipeline::LoadFeatures, pipeline::LoadCurves),
// then the seven law fits, with the decay laws fitted to the curves (the
// default, fit::FitLawsToRecords) and to the per-case features. Both
// estimators must recover the model that made the data:
// - at sigma = 1e-4, every coefficient within 1 % of its published value, or
//   within 0.1 of its standard error where 1 % of the value is smaller (the
//   coefficients near zero);
// - at sigma = 1 % on the force and the contact height, every law's value
//   within 2 % of the published law's over the design envelope, and the
//   published value inside the 95 % interval for at least 17 of the 18.
// One tolerance for every coefficient; no per-law allowance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "impactfit/pipeline/feature_sources.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/decay_law_fit.h"
#include "impactfit/fit/global_fit.h"
#include "impactfit/fit/validity.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/fit/laws.h"
#include "support/temp_dir.h"

namespace impactfit {
namespace {
namespace fs = std::filesystem;

const fit::CoefficientSet& Published() {
  static const fit::CoefficientSet set =
      data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  return set;
}

// The time from which the function is at rest to 1e-5 (xi and the growth of
// h both within 1e-5 of their limits).
double RestTime_s(const fit::LoadingFunction& lf) {
  const auto& p = lf.terms();
  const double l = std::log(1e5);
  double t_star = std::pow(l / p.c2, 1.0 / p.c1);
  if (p.h_res_star > 1.0) t_star = std::max(t_star, p.t_bar_star + l / p.b);
  return t_star * p.period_s;
}

struct Chain {
  fit::FitChainResult staged;
  std::vector<fit::CaseFeatures> cases;
  pipeline::CaseCurves curves;
};

Chain RunChainWithCurves(double sigma, unsigned seed, const fs::path& dir, bool decay_from_curves) {
  fs::create_directories(dir);
  const auto design = data::ReadCampaign(data::DefaultCampaignPath());
  std::vector<fs::path> files;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const auto& c : design) {
    fit::ImpactCase ic;
    ic.h0_m = c.h0_m;
    ic.alpha0_deg = c.alpha0_deg;
    ic.u0_m_per_s = c.u0_m_per_s;
    ic.n0 = c.n0;
    ic.L_m = c.L_m;
    const fit::LoadingFunction lf(ic, Published());
    const double t_rest = RestTime_s(lf);
    fit::Curve curve;
    lf.Sample(1.5 * t_rest, 1e-3, &curve);
    data::Dataset ds;
    ds.id = c.id;
    ds.source = data::DatasetSource::kSynthetic;
    ds.inputs.h0_m = c.h0_m;
    ds.inputs.alpha0_deg = c.alpha0_deg;
    ds.inputs.u0_m_per_s = c.u0_m_per_s;
    ds.inputs.n0 = c.n0;
    ds.inputs.L_m = c.L_m;
    ds.inputs.rho_s_kg_per_m3 = ic.rho_s_kg_per_m3;
    ds.stop_reason = "at rest";
    ds.config["t_rest_s"] = t_rest;
    ds.config["u_m_m_per_s"] = Published().material.u_m_m_per_s;
    ds.series.t_s = curve.t_s;
    std::vector<double> f(curve.t_s.size()), h(curve.t_s.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      f[i] = curve.force_kN_per_m[i] * (1.0 + sigma * normal(rng));
      h[i] = lf.ContactHeightAt_m(curve.t_s[i]) * (1.0 + sigma * normal(rng));
    }
    ds.series.channels.push_back({data::kForceChannel, "kN/m", 1, f, ""});
    ds.series.channels.push_back({data::kContactHeightChannel, "m", 1, h, ""});
    files.push_back(dir / (c.id + ".h5"));
    data::WriteDataset(files.back(), ds);
  }
  pipeline::ExtractionSettings settings;
  settings.default_u_m_m_per_s = Published().material.u_m_m_per_s;
  settings.law_start = &Published();
  const auto cases = pipeline::LoadFeatures(files, settings);
  EXPECT_EQ(cases.size(), design.size());
  const pipeline::CaseCurves curves =
      pipeline::LoadCurves(files, cases, settings.default_u_m_m_per_s, "the chain test");
  fs::remove_all(dir);
  fit::LawFitOptions options;
  options.decay_laws_from_curves = decay_from_curves;
  return {fit::FitLawsToRecords(cases, curves.records, Published(), options), cases, curves};
}

fit::FitChainResult RunChain(double sigma, unsigned seed, const fs::path& dir, bool decay_from_curves) {
  return RunChainWithCurves(sigma, seed, dir, decay_from_curves).staged;
}


void Print(const fit::FitChainResult& r) {
  for (const auto& e : r.coefficients)
    std::printf("%-14s published %10.5g  fitted %10.5g +- %.3g\n", e.name.c_str(), e.published,
                e.value.value_or(NAN), e.std_error.value_or(NAN));
  for (const auto& law : r.laws)
    std::printf("law %-5s %d cases, %zu excluded, %s\n", law.law.c_str(),
                static_cast<int>(law.cases_used.size()), law.excluded.size(),
                law.termination.c_str());
}

class RecalibrationChain : public ::testing::TestWithParam<bool> {};

TEST_P(RecalibrationChain, NearlyNoiselessRecordsReturnThePublishedCoefficients) {
  const fit::FitChainResult r = RunChain(1e-4, 1, test_support::TempDir() / "clean", GetParam());
  Print(r);
  ASSERT_EQ(r.coefficients.size(), fit::kNumCoefficients);
  for (const auto& e : r.coefficients) {
    SCOPED_TRACE(e.name);
    ASSERT_EQ(e.status, fit::EstimateStatus::kFitted) << e.reason;
    ASSERT_TRUE(e.std_error.has_value());
    const double tol = std::max(0.01 * std::abs(e.published), 0.1 * *e.std_error);
    EXPECT_NEAR(*e.value, e.published, tol);
  }
}

// The seven laws at a point of the envelope, for one coefficient array.
std::array<double, 7> Laws(const double* k, const fit::MaterialConstants& m, double fr0,
                           double alpha0, double n0) {
  using fit::Coef;
  using fit::Index;
  const auto c = [k](Coef id) { return k[Index(id)]; };
  return {std::sqrt(fit::HresStarSquared(fr0, alpha0, c(Coef::kA1Slope), c(Coef::kA1Intercept))),
          fit::KresStar(fr0, m.k_p, c(Coef::kKresBreak), c(Coef::kKresExponent)),
          fit::Cn(n0 - m.n_cr, c(Coef::kCnSlope), c(Coef::kCnIntercept)),
          fit::GrowthRateB(fr0, alpha0, c(Coef::kBDecay), c(Coef::kA2Quad), c(Coef::kA2Lin),
                           c(Coef::kA2Const)),
          fit::RarefactionVelocity(fr0, m.u_m_m_per_s, c(Coef::kUrCoeff), c(Coef::kUrExponent)),
          fit::DecayShapeC1(fr0, alpha0, c(Coef::kC1Amp), c(Coef::kA3Slope), c(Coef::kA3Intercept)),
          fit::DecaySpeedC2(fr0, alpha0, c(Coef::kC2Slope), c(Coef::kA4Slope),
                            c(Coef::kA4Intercept))};
}

TEST_P(RecalibrationChain, OnePercentNoiseGivesThePublishedLawsWithinTheirIntervals) {
  const fit::FitChainResult r = RunChain(0.01, 2, test_support::TempDir() / "noisy", GetParam());
  Print(r);
  ASSERT_EQ(r.coefficients.size(), fit::kNumCoefficients);
  std::array<double, fit::kNumCoefficients> fitted{};
  int inside = 0;
  for (const auto& e : r.coefficients) {
    SCOPED_TRACE(e.name);
    ASSERT_EQ(e.status, fit::EstimateStatus::kFitted) << e.reason;
    ASSERT_TRUE(e.ci95.has_value());
    fitted[fit::Index(e.id)] = *e.value;
    if (e.ci95->first <= e.published && e.published <= e.ci95->second) ++inside;
  }
  EXPECT_GE(inside, 17) << "published values inside the 95 % intervals";
  // Every law within 2 % of the published law over the design's envelope
  // (Fr0 of the in-domain cases, alpha0 40-90 deg, n0 0.40-0.55).
  const char* names[7] = {"h_res*", "k_res*", "c_n", "b", "u_r", "c1", "c2"};
  const auto& m = Published().material;
  double worst[7] = {};
  for (double fr0 = 0.29; fr0 <= 2.7; fr0 += 0.02)
    for (double alpha0 = 40; alpha0 <= 90; alpha0 += 5)
      for (double n0 = 0.40; n0 <= 0.5501; n0 += 0.05) {
        const auto pub = Laws(Published().data(), m, fr0, alpha0, n0);
        const auto fit = Laws(fitted.data(), m, fr0, alpha0, n0);
        for (std::size_t k = 0; k < 7; ++k)
          if (std::isfinite(pub[k]) && std::abs(pub[k]) > 0)
            worst[k] = std::max(worst[k], std::abs(fit[k] / pub[k] - 1.0));
      }
  for (std::size_t k = 0; k < 7; ++k) {
    std::printf("law %-6s largest relative difference over the envelope %.3g %%\n", names[k],
                100 * worst[k]);
    EXPECT_LE(worst[k], 0.02) << names[k];
  }
}

// One source, two executables (tests/apps/CMakeLists.txt): the default
// estimator's chain (10-13 s each in a release build, 2.5 min under
// ASan+UBSan) carries the label long_under_sanitizers, which the sanitizer
// run leaves out (its code, the decay laws fitted to the curves, is
// sanitized through the leave-one-out test, tests/fit/cross_validation_test.cc);
// the per-case decay route and the global fit carry the label slow.
#ifdef IMPACTFIT_CHAIN_SLOW
// The global fit (recalibrate's result) recovers the published
// coefficients from the in-domain records too, started 3 % off every law
// the curves inform (the k_res* breakpoint is held). It is a refinement of
// the staged fit, not a search: the period and the phase of cos^2 make the
// curve fit multimodal, and from 10 % off it stops in a local minimum.
TEST(RecalibrationChainGlobal, StartedOffTheGlobalFitReturnsThePublishedCoefficients) {
  const Chain chain = RunChainWithCurves(1e-4, 3, test_support::TempDir() / "global", true);
  std::vector<fit::GlobalFitCase> in_domain;
  for (std::size_t i = 0; i < chain.cases.size(); ++i)
    if (!fit::CheckValidity(chain.cases[i].impact, Published().domain).AnyFail())
      in_domain.push_back(chain.curves.curves[i]);
  ASSERT_GT(in_domain.size(), 30u);
  // Each law's coefficients scaled together, by 1.03 and 0.97 in turn (so
  // that every law stays defined: a2(alpha0) is a small difference of large
  // terms near 90 deg, which independent changes would turn negative).
  fit::CoefficientSet start = Published();
  const std::vector<std::vector<fit::Coef>> laws = {
      {fit::Coef::kA1Slope, fit::Coef::kA1Intercept},
      {fit::Coef::kKresExponent},
      {fit::Coef::kCnSlope, fit::Coef::kCnIntercept},
      {fit::Coef::kBDecay, fit::Coef::kA2Quad, fit::Coef::kA2Lin, fit::Coef::kA2Const},
      {fit::Coef::kUrCoeff, fit::Coef::kUrExponent},
      {fit::Coef::kC1Amp, fit::Coef::kA3Slope, fit::Coef::kA3Intercept},
      {fit::Coef::kC2Slope, fit::Coef::kA4Slope, fit::Coef::kA4Intercept}};
  for (std::size_t l = 0; l < laws.size(); ++l)
    for (fit::Coef id : laws[l]) start[id] *= (l % 2 == 0 ? 1.03 : 0.97);
  const fit::GlobalFitResult g = fit::FitGlobal(in_domain, start);
  ASSERT_TRUE(g.converged) << g.message;
  std::printf("global fit: %s, %d iterations, cost %g -> %g; %s\n", g.termination.c_str(),
              g.iterations, g.cost_start, g.cost_final, g.message.c_str());
  for (const auto& info : fit::CoefficientTable()) {
    if (!g.std_errors) {
      const std::size_t k = fit::Index(info.id);
      std::printf("%-14s published %10.5g  global %10.5g\n", std::string(info.name).c_str(),
                  Published().values[k], g.values[k]);
      continue;
    }
    SCOPED_TRACE(std::string(info.name));
    const std::size_t k = fit::Index(info.id);
    const double pub = Published().values[k];
    std::printf("%-14s published %10.5g  global %10.5g +- %.3g\n", std::string(info.name).c_str(),
                pub, g.values[k], (*g.std_errors)[k]);
    EXPECT_NEAR(g.values[k], pub, std::max(0.01 * std::abs(pub), 0.1 * (*g.std_errors)[k]));
  }
  ASSERT_TRUE(g.std_errors.has_value()) << g.covariance_error;
}

INSTANTIATE_TEST_SUITE_P(DecayLaws, RecalibrationChain, ::testing::Values(false),
                         [](const ::testing::TestParamInfo<bool>&) { return std::string("FromFeatures"); });
#else
INSTANTIATE_TEST_SUITE_P(DecayLaws, RecalibrationChain, ::testing::Values(true),
                         [](const ::testing::TestParamInfo<bool>&) { return std::string("FromCurves"); });
#endif

}  // namespace
}  // namespace impactfit
