#include "impactfit/fit/signal.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "impactfit/core/error.h"
#include "impactfit/core/format.h"

namespace impactfit::fit {
BaselineStats MeasureBaseline(const std::vector<double>& t_s, const std::vector<double>& x,
                              double window_end_s) {
  if (t_s.size() != x.size())
    throw std::invalid_argument("MeasureBaseline: t and x differ in size");
  BaselineStats b;
  double sum = 0;
  for (std::size_t i = 0; i < t_s.size() && t_s[i] < window_end_s; ++i) {
    sum += x[i];
    ++b.samples;
  }
  if (b.samples < 2)
    throw InputError("baseline window t < " + FormatNumber(window_end_s, 10) + " s holds " +
                     std::to_string(b.samples) +
                     " samples; must hold at least 2 pre-impact samples (record starts at t = " +
                     (t_s.empty() ? std::string("?") : FormatNumber(t_s.front(), 10)) + " s)");
  b.mean = sum / static_cast<double>(b.samples);
  double ss = 0;
  for (std::size_t i = 0; i < b.samples; ++i) ss += (x[i] - b.mean) * (x[i] - b.mean);
  b.sigma = std::sqrt(ss / static_cast<double>(b.samples - 1));
  return b;
}

std::optional<std::size_t> DetectOnset(const std::vector<double>& x, const BaselineStats& baseline,
                                       std::size_t first_index, double k_sigma,
                                       std::size_t sustain_samples) {
  const double threshold = baseline.mean + k_sigma * baseline.sigma;
  const std::size_t need = std::max<std::size_t>(sustain_samples, 1);
  std::size_t run = 0;
  for (std::size_t i = first_index; i < x.size(); ++i) {
    run = x[i] > threshold ? run + 1 : 0;
    if (run == need) return i + 1 - need;
  }
  return std::nullopt;
}

std::vector<std::string> ValidateLowPass(int order, double cutoff_Hz, double sample_rate_Hz) {
  std::vector<std::string> v;
  if (order < 1 || order > 10)
    v.push_back("lowpass order = " + std::to_string(order) + "; must be in 1..10");
  if (!std::isfinite(sample_rate_Hz) || !(sample_rate_Hz > 0.0))
    v.push_back("sample rate = " + FormatNumber(sample_rate_Hz, 10) + " Hz; must be > 0");
  else if (!std::isfinite(cutoff_Hz) || !(cutoff_Hz > 0.0) || !(cutoff_Hz < 0.5 * sample_rate_Hz))
    v.push_back("lowpass cutoff = " + FormatNumber(cutoff_Hz, 10) + " Hz; must be in (0, " +
                FormatNumber(0.5 * sample_rate_Hz, 10) + ") (below the Nyquist frequency of the " +
                FormatNumber(sample_rate_Hz, 10) + " Hz sampling)");
  return v;
}

std::vector<Biquad> DesignButterworthLowPass(int order, double cutoff_Hz, double sample_rate_Hz) {
  Violations violations;
  for (auto& m : ValidateLowPass(order, cutoff_Hz, sample_rate_Hz)) violations.Add(std::move(m));
  violations.ThrowIfAny();
  const double K = std::tan(std::numbers::pi * cutoff_Hz / sample_rate_Hz);
  const double K2 = K * K;
  std::vector<Biquad> sections;
  for (int k = 0; k < order / 2; ++k) {
    const double theta = std::numbers::pi * (2.0 * k + 1.0) / (2.0 * order);
    const double a = 2.0 * std::sin(theta);  // analog section s^2 + a s + 1
    const double norm = 1.0 + a * K + K2;
    sections.push_back({K2 / norm, 2.0 * K2 / norm, K2 / norm, 2.0 * (K2 - 1.0) / norm,
                        (1.0 - a * K + K2) / norm});
  }
  if (order % 2 == 1)  // analog 1/(s + 1)
    sections.push_back({K / (1.0 + K), K / (1.0 + K), 0.0, (K - 1.0) / (K + 1.0), 0.0});
  return sections;
}

double ZeroPhaseButterworthGain(int order, double cutoff_Hz, double sample_rate_Hz, double f_Hz) {
  const double r = std::tan(std::numbers::pi * f_Hz / sample_rate_Hz) /
                   std::tan(std::numbers::pi * cutoff_Hz / sample_rate_Hz);
  return 1.0 / (1.0 + std::pow(r, 2.0 * order));
}

namespace {

// Direct form II transposed, starting from the steady state for a constant
// input x0 (the cascade's sections each see the previous one's output).
void FilterInPlace(const std::vector<Biquad>& sections, std::vector<double>* x) {
  if (x->empty()) return;
  double level = x->front();
  for (const Biquad& s : sections) {
    const double dc = (s.b0 + s.b1 + s.b2) / (1.0 + s.a1 + s.a2);
    const double y0 = dc * level;
    double z2 = s.b2 * level - s.a2 * y0;
    double z1 = s.b1 * level - s.a1 * y0 + z2;
    for (double& v : *x) {
      const double in = v;
      const double out = s.b0 * in + z1;
      z1 = s.b1 * in - s.a1 * out + z2;
      z2 = s.b2 * in - s.a2 * out;
      v = out;
    }
    level = y0;
  }
}

}  // namespace

std::vector<double> FilterForwardBackward(const std::vector<Biquad>& sections,
                                          const std::vector<double>& x, std::size_t padlen) {
  const std::size_t n = x.size();
  if (n < 2) return x;
  padlen = std::min(padlen, n - 1);
  std::vector<double> ext;
  ext.reserve(n + 2 * padlen);
  for (std::size_t i = padlen; i >= 1; --i) ext.push_back(2.0 * x.front() - x[i]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (std::size_t i = 1; i <= padlen; ++i) ext.push_back(2.0 * x.back() - x[n - 1 - i]);
  FilterInPlace(sections, &ext);
  std::reverse(ext.begin(), ext.end());
  FilterInPlace(sections, &ext);
  std::reverse(ext.begin(), ext.end());
  return std::vector<double>(ext.begin() + static_cast<std::ptrdiff_t>(padlen),
                             ext.begin() + static_cast<std::ptrdiff_t>(padlen + n));
}

std::vector<double> LowPassZeroPhase(const std::vector<double>& x, double dt_s, double cutoff_Hz,
                                     int order) {
  const double fs = 1.0 / dt_s;
  const std::vector<Biquad> sections = DesignButterworthLowPass(order, cutoff_Hz, fs);
  const auto period = static_cast<std::size_t>(std::ceil(fs / cutoff_Hz));
  const std::size_t padlen = std::max<std::size_t>(3 * (2 * sections.size() + 1), period);
  return FilterForwardBackward(sections, x, padlen);
}

std::optional<double> UniformStep(const std::vector<double>& t_s, double rel_tol) {
  if (t_s.size() < 2) return std::nullopt;
  const double dt = (t_s.back() - t_s.front()) / static_cast<double>(t_s.size() - 1);
  if (!(dt > 0.0)) return std::nullopt;
  for (std::size_t i = 1; i < t_s.size(); ++i)
    if (std::abs((t_s[i] - t_s[i - 1]) - dt) > rel_tol * dt) return std::nullopt;
  return dt;
}

std::vector<double> UniformTimes(double t0_s, double t1_s, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    throw InputError("resampling step = " + FormatNumber(dt_s, 10) + " s; must be > 0");
  if (!(t1_s >= t0_s)) return {};
  const double span = (t1_s - t0_s) / dt_s;
  if (span > 1e8)
    throw InputError("resampling step = " + FormatNumber(dt_s, 10) + " s gives " + FormatNumber(span, 10) +
                     " samples; must give at most 1e8");
  const auto n = static_cast<std::size_t>(std::floor(span + 1e-9)) + 1;
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = t0_s + static_cast<double>(i) * dt_s;
  return t;
}

std::vector<double> InterpolateLinear(const std::vector<double>& t_s, const std::vector<double>& x,
                                      const std::vector<double>& t_new_s, std::size_t components) {
  if (t_s.empty() || x.size() != t_s.size() * components)
    throw std::invalid_argument("InterpolateLinear: sizes do not match");
  std::vector<double> out;
  out.reserve(t_new_s.size() * components);
  std::size_t j = 0;
  for (const double t : t_new_s) {
    while (j + 1 < t_s.size() && t_s[j + 1] < t) ++j;
    if (j + 1 >= t_s.size() || t <= t_s[j]) {
      const std::size_t k = t <= t_s[j] ? j : t_s.size() - 1;  // at or beyond the ends: hold
      for (std::size_t c = 0; c < components; ++c) out.push_back(x[k * components + c]);
      continue;
    }
    const double w = (t - t_s[j]) / (t_s[j + 1] - t_s[j]);
    for (std::size_t c = 0; c < components; ++c)
      out.push_back((1.0 - w) * x[j * components + c] + w * x[(j + 1) * components + c]);
  }
  return out;
}

}  // namespace impactfit::fit
