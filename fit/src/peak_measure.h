// The averaged peak of a sampled curve, measured alike on records and on
// the loading function inside the curve fits (decay_law_fit.cc,
// global_fit.cc). Internal to fit/.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <cstddef>
#include <vector>

namespace impactfit::fit::internal {

// Means of y over the centred windows of width w about each of the first n
// samples (validation.h's averaging).
template <typename T>
std::vector<T> WindowMeans(std::span<const double> t, const T* y, std::size_t n, double w) {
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

// The largest window mean of y (WindowMeans over all n samples) and the
// time of its window's centre.
struct WindowPeak {
  double value = -std::numeric_limits<double>::infinity();
  double t_s = 0;
};
inline WindowPeak LargestWindowMean(std::span<const double> t, const double* y, std::size_t n,
                                    double w) {
  WindowPeak out;
  const std::vector<double> means = WindowMeans(t, y, n, w);
  for (std::size_t i = 0; i < n; ++i)
    if (means[i] > out.value) out = {means[i], t[i]};
  return out;
}

// The averaging width of the peaks: w = 0.5 h0/u_m (the feature
// extraction's smoothing width), at least 3 sample spacings.
inline double PeakWindow_s(double h0_m, double u_m_m_per_s, double spacing_s) {
  return std::max(0.5 * h0_m / u_m_m_per_s, 3.0 * spacing_s);
}

// The end of the impact phase, which the curve fits keep at full rate and
// over which they measure the peak: t_bar + 3 T, and past the record's peak.
inline double ImpactPhaseEnd_s(double t_bar_s, double period_s, double t_peak_s, double w_s) {
  return std::max(t_bar_s + 3.0 * period_s, t_peak_s + w_s);
}

}  // namespace impactfit::fit::internal
