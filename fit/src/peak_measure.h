// The averaged peak of a sampled curve, measured alike on records and on
// the loading function inside the curve fits (decay_law_fit.cc,
// global_fit.cc). Internal to fit/.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace impactfit::fit::internal {

// Means of y over the centred windows of width w about each of the first n
// samples (validation.h's averaging).
template <typename T>
std::vector<T> WindowMeans(const std::vector<double>& t, const T* y, std::size_t n, double w) {
  std::vector<T> out(n);
  T sum = T(0.0);
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (hi < n && t[hi] <= t[i] + 0.5 * w) sum += y[hi++];
    while (t[lo] < t[i] - 0.5 * w) sum -= y[lo++];
    out[i] = sum / static_cast<double>(hi - lo);
  }
  return out;
}

// The largest window mean of a curve, measured so that noise does not bias
// it upwards (the largest of noisy means would be): the window is chosen on
// the even-numbered samples and its mean taken over the odd-numbered ones,
// so that the noise that picks the window does not also inflate its mean
// (for noise uncorrelated from one sample to the next). Record and model
// are measured alike.
template <typename T>
T SplitPeak(const std::vector<double>& t, const T* y, std::size_t n, double w) {
  std::vector<double> te, to;
  std::vector<T> ye, yo;
  for (std::size_t i = 0; i < n; ++i) {
    (i % 2 == 0 ? te : to).push_back(t[i]);
    (i % 2 == 0 ? ye : yo).push_back(y[i]);
  }
  const std::vector<T> even = WindowMeans(te, ye.data(), te.size(), w);
  std::size_t at = 0;
  for (std::size_t i = 1; i < even.size(); ++i)
    if (even[i] > even[at]) at = i;
  T sum = T(0.0);
  int k = 0;
  for (std::size_t i = 0; i < to.size(); ++i)
    if (std::abs(to[i] - te[at]) <= 0.5 * w) {
      sum += yo[i];
      ++k;
    }
  return k > 0 ? sum / static_cast<double>(k) : even[at];
}

}  // namespace impactfit::fit::internal
