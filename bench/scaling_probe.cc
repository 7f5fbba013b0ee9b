// What two threads can gain on this machine at all: the 2-thread throughput
// speed-up of trivially parallel work, with nothing shared between the
// threads (each sums its own array; no barrier until the end). It is the
// ceiling against which dem_bench's 2-thread speed-up is to be read: on a
// VM whose two vCPUs share a physical core, or slow down together, no code
// gets 2x.
//
// Usage: scaling_probe [repeats]      (default 5; the best of the repeats)
//
// Each row: one kind of work, a per-thread working set (in L1, L2, L3 or
// DRAM), the time of 1 thread doing one unit of work and of 2 threads doing
// one unit each; speed-up = 2 x t1 / t2 (2.00 = perfect).
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

enum class Op {
  kChain,   // scalar arithmetic: 8 dependent multiply-adds per element
  kVector,  // SIMD arithmetic (AVX-512 / AVX2 clones, as the engine's kernels)
  kRead,    // sequential reads, 4 independent sums
};

struct Kind {
  const char* name;
  std::size_t doubles;  // per thread
  long sweeps;
  Op op;
};

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
double VectorSweep(const double* __restrict a, std::size_t n) {
  double s = 0.0;
#pragma omp simd reduction(+ : s)
  for (std::size_t i = 0; i < n; ++i) s += a[i] * a[i];
  return s;
}

// One unit of work on a private array; returns a value so that it is kept.
double Work(const Kind& k, std::vector<double>& a) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  for (long r = 0; r < k.sweeps; ++r) {
    if (k.op == Op::kChain) {
      for (std::size_t i = 0; i < a.size(); ++i) {
        double x = a[i];
        for (int c = 0; c < 8; ++c) x = x * 0.999999 + 1e-7;
        s0 += x;
      }
    } else if (k.op == Op::kVector) {
      s0 += VectorSweep(a.data(), a.size());
    } else {
      for (std::size_t i = 0; i + 3 < a.size(); i += 4) {
        s0 += a[i];
        s1 += a[i + 1];
        s2 += a[i + 2];
        s3 += a[i + 3];
      }
    }
    a[static_cast<std::size_t>(r) % a.size()] += 1e-300 * s0;
  }
  return s0 + s1 + s2 + s3;
}

double Time(const Kind& k, int threads) {
  double sink = 0.0;
  std::vector<std::vector<double>> data(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads) reduction(+ : sink)
  {
    std::vector<double>& a = data[static_cast<std::size_t>(omp_get_thread_num())];
    a.assign(k.doubles, 1.0);  // first touch by the thread that uses it
    sink += Work(k, a);        // warm-up
  }
  const double t0 = omp_get_wtime();
#pragma omp parallel num_threads(threads) reduction(+ : sink)
  sink += Work(k, data[static_cast<std::size_t>(omp_get_thread_num())]);
  const double t = omp_get_wtime() - t0;
  if (sink == 42.0) std::printf(" ");  // keeps the work
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 5;
  if (repeats < 1) {
    std::fprintf(stderr, "usage: scaling_probe [repeats >= 1]\n");
    return 2;
  }
  const Kind kinds[] = {
      {"scalar arithmetic (dependent multiply-adds)", 1024, 20000, Op::kChain},
      {"SIMD arithmetic (vector multiply-adds)", 1024, 400000, Op::kVector},
      {"reads, L1-resident", 2048, 200000, Op::kRead},
      {"reads, L2-resident", 1 << 16, 6000, Op::kRead},
      {"reads, L3-resident", 1 << 19, 600, Op::kRead},
      {"reads, DRAM (64 MiB per thread)", 1 << 23, 20, Op::kRead},
  };
  std::printf("command: scaling_probe %d (best of %d; OMP_WAIT_POLICY=%s)\n\n", repeats, repeats,
              std::getenv("OMP_WAIT_POLICY") ? std::getenv("OMP_WAIT_POLICY") : "default");
  std::printf("| work | KiB per thread | 1 thread s | 2 threads s | 2-thread speed-up |\n|---|---|---|---|---|\n");
  for (const Kind& k : kinds) {
    double t1 = 1e300, t2 = 1e300;
    for (int r = 0; r < repeats; ++r) {  // interleaved, best of each
      t1 = std::min(t1, Time(k, 1));
      t2 = std::min(t2, Time(k, 2));
    }
    std::printf("| %s | %zu | %.4f | %.4f | %.2f |\n", k.name, k.doubles * sizeof(double) / 1024, t1,
                t2, 2.0 * t1 / t2);
  }
  return 0;
}
