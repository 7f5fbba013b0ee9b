#include "decay_batch.h"

#include <cmath>

#if defined(__x86_64__) && defined(IMPACTFIT_HAVE_LIBMVEC)
#include <immintrin.h>
// glibc libmvec vector variants (x86_64 vector function ABI names).
extern "C" __m128d _ZGVbN2v_exp(__m128d);
extern "C" __m128d _ZGVbN2v_log(__m128d);
extern "C" __attribute__((target("avx2"))) __m256d _ZGVdN4v_exp(__m256d);
extern "C" __attribute__((target("avx2"))) __m256d _ZGVdN4v_log(__m256d);
#endif

namespace impactfit::fit::internal {
namespace {

std::size_t Scalar(const double* t, std::size_t begin, std::size_t n, double c1, double c2,
                   double* out) {
  for (std::size_t i = begin; i < n; ++i) out[i] = std::exp(-c2 * std::exp(c1 * std::log(t[i])));
  return n;
}

#if defined(__x86_64__) && defined(IMPACTFIT_HAVE_LIBMVEC)
__attribute__((target("avx2"))) std::size_t Avx2(const double* t, std::size_t n, double c1,
                                                  double c2, double* out) {
  const __m256d vc1 = _mm256_set1_pd(c1), vc2 = _mm256_set1_pd(-c2);
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    __m256d v = _ZGVdN4v_log(_mm256_loadu_pd(t + i));
    v = _ZGVdN4v_exp(_mm256_mul_pd(v, vc1));
    _mm256_storeu_pd(out + i, _ZGVdN4v_exp(_mm256_mul_pd(v, vc2)));
  }
  return i;
}

std::size_t Sse2(const double* t, std::size_t n, double c1, double c2, double* out) {
  const __m128d vc1 = _mm_set1_pd(c1), vc2 = _mm_set1_pd(-c2);
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    __m128d v = _ZGVbN2v_log(_mm_loadu_pd(t + i));
    v = _ZGVbN2v_exp(_mm_mul_pd(v, vc1));
    _mm_storeu_pd(out + i, _ZGVbN2v_exp(_mm_mul_pd(v, vc2)));
  }
  return i;
}
#endif

}  // namespace

void DecayXiBatch(const double* t_star, std::size_t n, double c1, double c2, double* out) {
  std::size_t done = 0;
#if defined(__x86_64__) && defined(IMPACTFIT_HAVE_LIBMVEC)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  done = avx2 ? Avx2(t_star, n, c1, c2, out) : Sse2(t_star, n, c1, c2, out);
#endif
  Scalar(t_star, done, n, c1, c2, out);
}

}  // namespace impactfit::fit::internal
