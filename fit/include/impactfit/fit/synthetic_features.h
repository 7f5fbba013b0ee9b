// Synthetic per-case features generated from a coefficient set (the laws of
// Eqs. 13-24 evaluated at each case) plus seeded Gaussian noise, for the
// law-fit recovery tests, the fit benchmark and self-checks of the chain.
// Each feature's noise has standard deviation sigma = absolute + relative*|value|
// and, when report_std_errors, that sigma is stored as the feature's
// std_error (so the fits can whiten by it).
#pragma once

#include <cstdint>
#include <vector>

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/features.h"
#include "impactfit/fit/loading_function.h"

namespace impactfit::fit {

struct NoiseLevel {
  double absolute = 0;
  double relative = 0;
};

struct SyntheticFeatureOptions {
  NoiseLevel h_res_star{0.0, 0.02};
  NoiseLevel k_res_star{0.0, 0.02};
  NoiseLevel tp_over_tbar{0.02, 0.0};
  NoiseLevel b{0.0, 0.03};
  NoiseLevel u_r{0.0, 0.02};
  NoiseLevel c1{0.02, 0.0};
  NoiseLevel c2{0.02, 0.0};
  bool report_std_errors = true;
  std::uint64_t seed = 1;  // std::mt19937_64
  // u_m given to every case (the published set knows it only at n0 = 0.45;
  // synthetic data may use one value for all).
  double u_m_m_per_s = 0;  // <= 0: the coefficient set's material u_m
};

// One CaseFeatures per case (ids "S001", ...; source "synthetic"), at_rest.
// A case where the laws are undefined (Fr0^2 + a1 <= 0, ...) gets every law
// feature kMissing with the reason. tp_over_tbar is kMissing at alpha0 = 90.
std::vector<CaseFeatures> SyntheticFeatures(const std::vector<ImpactCase>& cases,
                                            const CoefficientSet& coefficients,
                                            const SyntheticFeatureOptions& options = {});

}  // namespace impactfit::fit
