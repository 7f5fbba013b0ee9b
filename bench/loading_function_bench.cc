// Time to evaluate the loading function: a 5 s curve sampled at 1 ms (5001
// samples), for the reference case T01 and a vertical front. Target < 50 us.
//   build/bin/loading_function_bench
#include <benchmark/benchmark.h>

#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/loading_function.h"

namespace {

using impactfit::fit::Curve;
using impactfit::fit::ImpactCase;
using impactfit::fit::LoadingFunction;

void BM_Curve5sAt1ms(benchmark::State& state) {
  const auto coefficients =
      impactfit::data::ReadCoefficientFile(impactfit::data::PublishedCoefficientsPath()).set;
  ImpactCase c;
  c.h0_m = 3;
  c.alpha0_deg = static_cast<double>(state.range(0));
  c.u0_m_per_s = 8;
  c.n0 = 0.45;
  const LoadingFunction lf(c, coefficients);
  Curve curve;
  for (auto _ : state) {
    lf.Sample(5.0, 1e-3, &curve);
    benchmark::DoNotOptimize(curve.force_kN_per_m.data());
    benchmark::ClobberMemory();
  }
  state.counters["samples"] = static_cast<double>(curve.t_s.size());
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(curve.t_s.size()), benchmark::Counter::kIsIterationInvariantRate |
                                                 benchmark::Counter::kInvert);
}
BENCHMARK(BM_Curve5sAt1ms)->Arg(60)->Arg(90)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
