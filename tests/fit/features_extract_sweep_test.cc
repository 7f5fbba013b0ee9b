// Seed sweep (label slow, about 12 s): the fixed-seed tests of
// features_extract_test.cc must not pass by the luck of their seeds. For six
// cases across the design, 40 seeds each, every check of
// synthetic_records.h (4 SE + method bias per feature, error honesty of
// f_res and h_res) is run and the seeds with any failing check counted.
//
// Expected: with honest errors each 4-SE check fails with probability 6e-5
// and each error-honesty bound (1.25 x white-noise error, about 3 SD of the
// tau_int estimate) with about 0.3 %, so a seed fails with about 1 % and 40
// seeds give at most 2 failing seeds (binomial tail 6 %) .. we allow 2.
// Measured (2026-12-12): 0, 0, 1, 0, 0, 1 failing seeds.
//
// Exception, stated: at u0 = 2 m/s the oscillation is only about 5 noise
// sigmas, the peak's parabola is curvature-poor and the delta-method error
// of the vertex time is optimistic; t_p is checked there separately, in at
// least 36 of 40 seeds (measured 39).
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>

#include "synthetic_records.h"

namespace impactfit::fit {
namespace {

using namespace test_support;  // NOLINT(build/namespaces): test helpers

int FailuresOf(const std::function<void()>& checks) {
  ::testing::TestPartResultArray results;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
    checks();
  }
  for (int q = 0; q < results.size(); ++q)
    std::printf("  %s\n", results.GetTestPartResult(q).message());
  return results.size();
}

TEST(FeatureExtractionSweep, FortySeedsPerCase) {
  struct Sweep {
    ImpactCase c;
    double max_rel_se_T;  // precision the data afford (amplitude over noise)
    bool peak_checked;    // first peak compared with the function's
    bool has_arrival;     // h_res* > 1: t_bar and b exist
  };
  const Sweep sweeps[] = {
      {Case(3, 60, 8, 0.45), 2e-3, true, true},   {Case(5, 60, 8, 0.45), 2e-3, true, true},
      {Case(3, 60, 2, 0.45), 2e-2, false, false}, {Case(3, 90, 8, 0.45), 2e-3, false, false},
      {Case(2, 40, 12, 0.45), 1e-2, true, true},  {Case(4, 80, 4, 0.45), 1e-2, true, true}};
  for (const Sweep& k : sweeps) {
    int failing_seeds = 0, peak_ok = 0;
    for (unsigned seed = 100; seed < 140; ++seed) {
      const Synthetic s = MakeRecord(k.c, kSigmaF_kN_per_m, kSigmaH_m, seed);
      const CaseFeatures f = ExtractFeatures(s.record);
      const int fails = FailuresOf([&] {
        ExpectRecovered(s, f, kSigmaF_kN_per_m, kSigmaH_m, k.max_rel_se_T);
        if (k.peak_checked) ExpectFirstPeak(s, f);
        if (k.has_arrival) ExpectArrivalAndGrowth(s, f);
      });
      if (fails > 0) {
        ++failing_seeds;
        std::printf("  ^ h0 %g alpha0 %g u0 %g seed %u\n", k.c.h0_m, k.c.alpha0_deg, k.c.u0_m_per_s,
                    seed);
      }
      if (!k.peak_checked) {
        const FunctionPeak fp = FirstMaxOfFunction(s.lf, s.record.t_s.back());
        if (f.t_p_s.quality == Quality::kGood &&
            std::abs(f.t_p_s.value - fp.t_s) <= 4 * f.t_p_s.std_error + kTimeBias_s)
          ++peak_ok;
      }
    }
    std::printf("h0 %g alpha0 %g u0 %g: %d of 40 seeds with a failing check\n", k.c.h0_m,
                k.c.alpha0_deg, k.c.u0_m_per_s, failing_seeds);
    EXPECT_LE(failing_seeds, 2) << "h0 " << k.c.h0_m << " alpha0 " << k.c.alpha0_deg << " u0 "
                                << k.c.u0_m_per_s;
    if (!k.peak_checked && k.c.alpha0_deg < 90) {
      std::printf("  t_p within 4 SE in %d of 40 seeds\n", peak_ok);
      EXPECT_GE(peak_ok, 36);
    }
  }
}

}  // namespace
}  // namespace impactfit::fit
