// Times the whole staged fit (7 laws, 18 coefficients) with a case bootstrap
// over the 80-case design on synthetic features (published laws + seeded
// noise, synthetic_features.h defaults), and prints the coefficient table.
// Target: < 10 s with 200 resamples.
//   build/bin/fit_bench [resamples=200] [repeats=3]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/fit/synthetic_features.h"

int main(int argc, char** argv) noexcept {
  using namespace impactfit;
  try {
    const int resamples = argc > 1 ? std::atoi(argv[1]) : 200;
    const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
    const fit::CoefficientSet published =
        data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
    std::vector<fit::ImpactCase> cases;
    for (const data::CampaignCase& c : data::ReadCampaign(data::DefaultCampaignPath())) {
      fit::ImpactCase k;
      k.h0_m = c.h0_m;
      k.alpha0_deg = c.alpha0_deg;
      k.u0_m_per_s = c.u0_m_per_s;
      k.n0 = c.n0;
      k.L_m = c.L_m;
      cases.push_back(k);
    }
    const auto features = fit::SyntheticFeatures(cases, published);
    fit::LawFitOptions options;
    options.include_outside = true;  // all 80 cases
    options.bootstrap_resamples = resamples;
    options.seed = 2021;
    fit::FitChainResult result;
    std::printf("%-8s %-10s %-10s %-12s\n", "repeat", "cases", "resamples", "wall_s");
    double best = 1e300;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      result = fit::FitLaws(features, published, options);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      best = std::min(best, s);
      std::printf("%-8d %-10zu %-10d %-12.3f\n", r, features.size(), resamples, s);
    }
    std::printf("best %.3f s (target < 10 s)\n\n", best);
    std::cout << fit::FormatFitTable(result);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
