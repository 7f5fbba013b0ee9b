#include "impactfit/fit/features_extract.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <sstream>
#include <utility>

#include "impactfit/core/error.h"
#include "impactfit/core/format.h"

namespace impactfit::fit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMinRecordSamples = 8;
// Longest period searched, in units of h0/u_m (header essay).
constexpr double kMaxPeriodTransits = 50.0;
// Shortest period the start value looks for, in h0/u_m: the published u_r law
// gives T >= 3.2 h0/u_m over the 80-case design.
constexpr double kMinPeriodTransits = 3.0;
constexpr double kPeriodMaxDeviation = 0.3;  // |T/T0 - 1| beyond this: doubtful
constexpr double kPeriodMaxRelError = 0.05;  // SE_T/T beyond this: doubtful
constexpr double kGrowthMaxRelError = 0.5;   // SE_b/b beyond this: doubtful
constexpr double kDriftSigmas = 3.0;         // drift must exceed this many SE to count
constexpr double kPeakTopFraction = 0.05;    // the peak parabola spans the top 5 %
constexpr double kMinEffectiveSamples = 10.0;
constexpr std::size_t kMaxLags =
    2000;  // cap of the tau_int lag sum  // n/tau_int an at-rest window needs

Measured Good(double value, double std_error, std::string note) {
  return {value, std_error, Quality::kGood, std::move(note)};
}
Measured Missing(std::string note) { return {kNaN, kNaN, Quality::kMissing, std::move(note)}; }
Quality Worst(Quality a, Quality b) {
  if (a == Quality::kMissing || b == Quality::kMissing) return Quality::kMissing;
  if (a == Quality::kDoubtful || b == Quality::kDoubtful) return Quality::kDoubtful;
  return Quality::kGood;
}
void MarkDoubtful(Measured* m, const std::string& why) {
  if (m->quality == Quality::kGood) m->quality = Quality::kDoubtful;
  m->note += (m->note.empty() ? "" : "; ") + std::string("doubtful: ") + why;
}

// ---- signals ----------------------------------------------------------------

// Cumulative trapezoidal integral F[i] = int_{t0}^{t_i} y dt.
std::vector<double> CumulativeIntegral(const std::vector<double>& t, const std::vector<double>& y) {
  std::vector<double> f(t.size(), 0.0);
  for (std::size_t i = 1; i < t.size(); ++i)
    f[i] = f[i - 1] + 0.5 * (y[i] + y[i - 1]) * (t[i] - t[i - 1]);
  return f;
}

// Linear interpolation of y at x (clamped to the record).
double Interpolate(const std::vector<double>& t, const std::vector<double>& y, double x) {
  if (x <= t.front()) return y.front();
  if (x >= t.back()) return y.back();
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  const double a = (x - t[i - 1]) / (t[i] - t[i - 1]);
  return y[i - 1] + a * (y[i] - y[i - 1]);
}

// int_{t0}^{x} y dt for the piecewise-linear y.
double IntegralAt(const std::vector<double>& t, const std::vector<double>& y,
                  const std::vector<double>& cum, double x) {
  if (x <= t.front()) return 0.0;
  if (x >= t.back()) return cum.back();
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  const double yx = Interpolate(t, y, x);
  return cum[i - 1] + 0.5 * (y[i - 1] + yx) * (x - t[i - 1]);
}

// Centred time-weighted box average of width w (one-sided at the ends).
std::vector<double> BoxSmooth(const std::vector<double>& t, const std::vector<double>& y,
                              double w) {
  const std::vector<double> cum = CumulativeIntegral(t, y);
  std::vector<double> s(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double a = std::max(t.front(), t[i] - 0.5 * w);
    const double b = std::min(t.back(), t[i] + 0.5 * w);
    s[i] = b > a ? (IntegralAt(t, y, cum, b) - IntegralAt(t, y, cum, a)) / (b - a) : y[i];
  }
  return s;
}

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double MedianSpacing(const std::vector<double>& t) {
  std::vector<double> d(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) d[i - 1] = t[i] - t[i - 1];
  return Median(std::move(d));
}

// Robust white-noise level of y from its second differences (var = 6 sigma^2),
// by the median absolute deviation; insensitive to the smooth signal.
double NoiseSigma(const std::vector<double>& y, std::size_t begin, std::size_t end) {
  std::vector<double> d;
  for (std::size_t i = begin + 1; i + 1 < end; ++i) d.push_back(y[i + 1] - 2.0 * y[i] + y[i - 1]);
  if (d.size() < 3) return kNaN;
  const double med = Median(d);
  for (double& x : d) x = std::abs(x - med);
  return 1.4826 * Median(std::move(d)) / std::sqrt(6.0);
}

// ---- least squares -------------------------------------------------------------

struct LmOutcome {
  Eigen::VectorXd x;
  Eigen::VectorXd residual;
  Eigen::MatrixXd jacobian;
  double ssr = kNaN;
  bool converged = false;
  int iterations = 0;
};

// Levenberg-Marquardt with Marquardt's diagonal scaling. eval(x, &r, J) fills
// the residuals and, when J is not null, the Jacobian.
template <typename Eval>
LmOutcome LevenbergMarquardt(const Eval& eval, Eigen::VectorXd x, int max_iterations = 200) {
  LmOutcome out;
  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  eval(x, &r, &jac);
  double ssr = r.squaredNorm();
  if (!std::isfinite(ssr)) {
    out.x = x;
    return out;
  }
  double mu = 1e-3;
  bool converged = false;
  for (int it = 0; it < max_iterations && !converged; ++it) {
    out.iterations = it + 1;
    const Eigen::MatrixXd a = jac.transpose() * jac;
    const Eigen::VectorXd g = jac.transpose() * r;
    const double diag_floor = 1e-12 * std::max(a.diagonal().maxCoeff(), 1e-300);
    bool stepped = false;
    while (mu < 1e12) {
      Eigen::MatrixXd ad = a;
      ad.diagonal() += mu * a.diagonal().cwiseMax(diag_floor);
      const Eigen::VectorXd dx = ad.ldlt().solve(-g);
      const Eigen::VectorXd xn = x + dx;
      Eigen::VectorXd rn;
      eval(xn, &rn, nullptr);
      const double ssrn = rn.squaredNorm();
      if (dx.allFinite() && std::isfinite(ssrn) && ssrn < ssr) {
        converged = (ssr - ssrn) <= 1e-10 * ssr || dx.norm() <= 1e-10 * (x.norm() + 1e-10);
        x = xn;
        ssr = ssrn;
        eval(x, &r, &jac);
        mu = std::max(mu / 3.0, 1e-12);
        stepped = true;
        break;
      }
      mu *= 4.0;
    }
    // No step lowers the cost even with a vanishing step: a minimum to
    // machine precision.
    if (!stepped) converged = true;
  }
  out.x = x;
  out.residual = r;
  out.jacobian = jac;
  out.ssr = ssr;
  out.converged = converged;
  return out;
}

// Covariance sigma^2 tau_int (J^T J)^-1 with sigma^2 = SSR/(n - p), tau_int of
// the residuals (header essay). Column-scaled rank check; nullopt when rank
// deficient or n <= p.
struct FitCovariance {
  Eigen::MatrixXd cov;
  bool tau_capped = false;
};
// tau_floor: the channel's tau_int from its long at-rest window; a short fit
// window (the peak's top, the t_bar hinge: a few dozen residuals) cannot
// estimate its own correlation, so the larger of the two is used.
std::optional<FitCovariance> Covariance(const Eigen::MatrixXd& jac, const Eigen::VectorXd& residual,
                                        double tau_floor) {
  const Eigen::Index n = jac.rows();
  const Eigen::Index p = jac.cols();
  if (n <= p) return std::nullopt;
  Eigen::VectorXd scale = jac.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < p; ++j)
    if (!(scale[j] > 0.0)) return std::nullopt;
  const Eigen::MatrixXd js = jac * scale.cwiseInverse().asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(js);
  qr.setThreshold(1e-10);
  if (qr.rank() < p) return std::nullopt;
  const Eigen::MatrixXd inv_s = (js.transpose() * js).inverse();
  FitCovariance fc;
  const std::vector<double> res(residual.data(), residual.data() + n);
  const double tau = std::max(tau_floor, IntegratedAutocorrelationTime(res, &fc.tau_capped));
  const double sigma2 = residual.squaredNorm() / static_cast<double>(n - p) * tau;
  fc.cov = sigma2 * scale.cwiseInverse().asDiagonal() * inv_s * scale.cwiseInverse().asDiagonal();
  return fc;
}

// ---- features -----------------------------------------------------------------

struct Window {
  std::size_t begin = 0;  // first sample index
  std::string note;
  bool short_window = false;
  // The producer's stop rule certified rest from t_rest on (came_to_rest and
  // t_rest given): the window need not prove rest by its own length.
  bool certified = false;
};

Window RestWindow(const ImpactRecord& r, const FeatureExtractionOptions& o) {
  const std::vector<double>& t = r.t_s;
  const std::size_t n = t.size();
  Window w;
  double t_from;
  if (r.t_rest_s) {
    t_from = *r.t_rest_s;
    w.certified = r.came_to_rest.value_or(false);
    w.note = "at-rest window [t_rest, t_end] = [" + FormatNumber(t_from, 6) + ", " + FormatNumber(t.back(), 6) + "] s";
  } else {
    t_from = t.back() - o.rest_window_fraction * (t.back() - t.front());
    w.note = "at-rest window: last " + FormatNumber(100.0 * o.rest_window_fraction, 6) + " % of the record [" +
             FormatNumber(t_from, 6) + ", " + FormatNumber(t.back(), 6) + "] s (t_rest unknown)";
  }
  w.begin = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t_from) - t.begin());
  const std::size_t min_n = static_cast<std::size_t>(o.min_rest_window_samples);
  if (n - w.begin < min_n) {
    w.short_window = true;
    w.begin = n > min_n ? n - min_n : 0;
    w.note += "; only " + FormatNumber(static_cast<double>(n - w.begin), 6) + " samples there, widened";
  }
  return w;
}

// Mean over [begin, end) of y(t) (time-weighted), its correlated error and a
// steadiness test (least-squares drift over the window).
Measured WindowMean(const std::vector<double>& t, const std::vector<double>& y, const Window& w,
                    const FeatureExtractionOptions& o, bool* steady, double* tau_int) {
  const std::size_t n = t.size();
  const std::span<const double> ys(y.data() + w.begin, n - w.begin);
  CorrelatedMean cm = MeanWithCorrelatedError(ys);
  *tau_int = cm.tau_int;
  double integral = 0.0;
  for (std::size_t i = w.begin + 1; i < n; ++i)
    integral += 0.5 * (y[i] + y[i - 1]) * (t[i] - t[i - 1]);
  const double duration = t.back() - t[w.begin];
  const double mean = duration > 0.0 ? integral / duration : cm.mean;

  // Drift: slope of a least-squares line times the window length.
  double tm = 0.0;
  for (std::size_t i = w.begin; i < n; ++i) tm += t[i];
  tm /= static_cast<double>(ys.size());
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = w.begin; i < n; ++i) {
    sxx += (t[i] - tm) * (t[i] - tm);
    sxy += (t[i] - tm) * (y[i] - cm.mean);
  }
  const double slope = sxx > 0.0 ? sxy / sxx : 0.0;
  std::vector<double> res(ys.size());
  double ssr = 0.0;
  for (std::size_t i = w.begin; i < n; ++i) {
    res[i - w.begin] = y[i] - cm.mean - slope * (t[i] - tm);
    ssr += res[i - w.begin] * res[i - w.begin];
  }
  const double dof = static_cast<double>(ys.size()) - 2.0;
  const double tau = IntegratedAutocorrelationTime(res);
  const double slope_se = (sxx > 0.0 && dof > 0.0) ? std::sqrt(ssr / dof * tau / sxx) : kNaN;
  const double drift = slope * duration;
  const double drift_se = slope_se * duration;
  const double n_eff = static_cast<double>(ys.size()) / cm.tau_int;
  const bool drifting = std::abs(drift) > kDriftSigmas * drift_se &&
                        std::abs(drift) > o.rest_drift_tolerance * std::abs(mean);
  const bool too_few = !w.certified && !(n_eff >= kMinEffectiveSamples);
  *steady = !drifting && !too_few;

  Measured m = Good(mean, cm.std_error,
                    w.note + "; time-weighted mean of " + FormatNumber(static_cast<double>(ys.size()), 6) +
                        " samples, error with tau_int = " + FormatNumber(cm.tau_int, 6));
  if (w.short_window) MarkDoubtful(&m, "short at-rest window");
  if (cm.tau_capped && !w.certified)
    MarkDoubtful(&m, "autocorrelation sum capped: error is a lower bound");
  if (too_few)
    MarkDoubtful(&m, "not steady: the window holds only " + FormatNumber(n_eff, 6) +
                         " independent samples (n/tau_int; at least " + FormatNumber(kMinEffectiveSamples, 6) +
                         " needed to show rest)");
  if (drifting)
    MarkDoubtful(&m, "not steady: drift " + FormatNumber(drift, 6) + " over the window (" +
                         FormatNumber(std::abs(drift) / drift_se, 6) + " standard errors, " +
                         FormatNumber(100.0 * std::abs(drift) / std::abs(mean), 6) + " % of the mean)");
  return m;
}

struct Peak {
  Measured f_p, t_p;
  std::size_t index = 0;  // sample nearest the peak
};

Peak FirstPeak(const ImpactRecord& r, const std::vector<double>& fs, double w, double dt,
               double tau_floor, const FeatureExtractionOptions& o) {
  const std::vector<double>& t = r.t_s;
  const std::vector<double>& f = r.f_kN_per_m;
  const std::size_t n = t.size();
  Peak p;
  const auto gmax_it = std::max_element(fs.begin(), fs.end());
  const double gmax = *gmax_it;
  if (!(gmax > 0.0)) {
    p.f_p = Missing("no positive force in the record");
    p.t_p = Missing("no positive force in the record");
    return p;
  }
  const double threshold = o.peak_threshold_fraction * gmax;
  std::size_t i = 0;
  while (fs[i] < threshold) ++i;
  std::size_t best = i;
  bool confirmed = false;
  for (; i < n; ++i) {
    if (fs[i] > fs[best]) best = i;
    if (fs[i] < (1.0 - o.peak_drop_fraction) * fs[best]) {
      confirmed = true;
      break;
    }
  }
  if (!confirmed) best = static_cast<std::size_t>(gmax_it - fs.begin());
  p.index = best;

  // Least-squares parabola through the raw samples of the peak's top: where
  // the smoothed force stays within max(kPeakTopFraction f_p, 3 sigma_s) of
  // its maximum, at least +-w (a top shallower than the noise is
  // curvature-starved: the vertex and its delta-method error go wrong).
  const double tc = t[best];
  const double sigma_s = NoiseSigma(f, 0, n) / std::sqrt(std::max(1.0, w / dt));
  const double top = fs[best] - std::max(kPeakTopFraction * fs[best], 3.0 * sigma_s);
  std::size_t lo = best, hi = best + 1;
  while (lo > 0 && fs[lo - 1] >= top) --lo;
  while (hi < n && fs[hi] >= top) ++hi;
  lo = std::min(lo,
                static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), tc - w) - t.begin()));
  hi = std::max(hi,
                static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), tc + w) - t.begin()));
  const double half_width = std::max(tc - t[lo], t[hi - 1] - tc);
  while (hi - lo < 5 && (lo > 0 || hi < n)) {
    if (lo > 0) --lo;
    if (hi - lo < 5 && hi < n) ++hi;
  }
  const Eigen::Index m = static_cast<Eigen::Index>(hi - lo);
  Eigen::MatrixXd x(m, 3);
  Eigen::VectorXd y(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const std::size_t j = lo + static_cast<std::size_t>(k);
    const double u = (t[j] - tc) / half_width;
    x(k, 0) = 1.0;
    x(k, 1) = u;
    x(k, 2) = u * u;
    y[k] = f[j];
  }
  const Eigen::Vector3d c = x.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd res = y - x * c;
  const std::optional<FitCovariance> cov = Covariance(x, res, tau_floor);
  const double u_first = (t[lo] - tc) / half_width;
  const double u_last = (t[hi - 1] - tc) / half_width;
  const std::string how = "first maximum above " + FormatNumber(100.0 * o.peak_threshold_fraction, 6) +
                          " % of the global maximum followed by a " +
                          FormatNumber(100.0 * o.peak_drop_fraction, 6) +
                          " % drop (smoothed), refined by a parabola through " +
                          FormatNumber(static_cast<double>(m), 6) + " raw samples";
  const double u_v = c[2] < 0.0 ? -c[1] / (2.0 * c[2]) : kNaN;
  if (std::isfinite(u_v) && u_v >= u_first && u_v <= u_last) {
    const double fp = c[0] - c[1] * c[1] / (4.0 * c[2]);
    double se_f = kNaN, se_t = kNaN;
    if (cov) {
      const Eigen::Vector3d gf(1.0, -c[1] / (2.0 * c[2]), c[1] * c[1] / (4.0 * c[2] * c[2]));
      const Eigen::Vector3d gt(0.0, -1.0 / (2.0 * c[2]), c[1] / (2.0 * c[2] * c[2]));
      se_f = std::sqrt(gf.dot(cov->cov * gf));
      se_t = half_width * std::sqrt(gt.dot(cov->cov * gt));
    }
    p.f_p = Good(fp, se_f, how + " (vertex)");
    p.t_p = Good(tc + half_width * u_v, se_t, how + " (vertex)");
  } else {
    const auto parabola = [&c](double u) { return c[0] + c[1] * u + c[2] * u * u; };
    const bool first_end = parabola(u_first) >= parabola(u_last);
    const double u_e = first_end ? u_first : u_last;
    const std::size_t j = first_end ? lo : hi - 1;
    double se_f = kNaN;
    if (cov) {
      const Eigen::Vector3d g(1.0, u_e, u_e * u_e);
      se_f = std::sqrt(g.dot(cov->cov * g));
    }
    p.f_p = Good(parabola(u_e), se_f, how + " (largest at the window edge)");
    p.t_p = Good(t[j], kNaN, how + " (largest at the window edge)");
    if (j == 0) {
      p.f_p.note += ": peak at the record start (a front arriving at once, alpha0 = 90)";
      p.t_p.note += ": peak at the record start (a front arriving at once, alpha0 = 90)";
    } else {
      MarkDoubtful(&p.f_p, "the parabola has no maximum inside its window");
      MarkDoubtful(&p.t_p, "the parabola has no maximum inside its window");
    }
  }
  if (!confirmed) {
    MarkDoubtful(&p.f_p, "no drop of the set fraction after any maximum; global maximum used");
    MarkDoubtful(&p.t_p, "no drop of the set fraction after any maximum; global maximum used");
  }
  return p;
}

// g = (s^k - s0^k)/k and dg/dk, with the series about k = 0 (g -> ln(s/s0)).
void BoxCoxDifference(double s, double s0, double k, double* g, double* dg) {
  const double ls = std::log(s), l0 = std::log(s0);
  if (std::abs(k) < 1e-4) {
    *g = (ls - l0) + 0.5 * k * (ls * ls - l0 * l0);
    *dg = 0.5 * (ls * ls - l0 * l0) + k * (ls * ls * ls - l0 * l0 * l0) / 3.0;
    return;
  }
  const double a = std::pow(s, k), b = std::pow(s0, k);
  *g = (a - b) / k;
  *dg = ((a * ls - b * l0) * k - (a - b)) / (k * k);
}

// Least-squares fit of the modulated cos^2 term over [t_p + T0/4, + cycles T0]
// (header essay). s = (t - t_0)/T0 is the time since the record start (the
// impact) in units of T0, tau = s - s_start. Model, 9 parameters:
//   y = c0 + E (c2 + c3 tau) + E (1 + gamma tau) (A cos(w tau) + B sin(w tau)),
//   E = exp(-lambda s^kappa).
Measured FitPeriod(const ImpactRecord& r, double t_p, double t0, double t_kink, double tau_floor,
                   const FeatureExtractionOptions& o) {
  const std::vector<double>& t = r.t_s;
  const std::vector<double>& f = r.f_kN_per_m;
  const double t_start = t_p + 0.25 * t0;
  const double t_stop = std::min(t.back(), t_start + o.period_fit_cycles * t0);
  const std::size_t lo =
      static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t_start) - t.begin());
  const std::size_t hi =
      static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t_stop) - t.begin());
  if ((t_stop - t_start) < t0 || hi - lo < 20)
    return Missing("the record holds less than one period after the first peak (T0 = " + FormatNumber(t0, 6) +
                   " s)");

  const Eigen::Index m = static_cast<Eigen::Index>(hi - lo);
  Eigen::VectorXd sv(m), tau(m), y(m);
  double yscale = 0.0;
  for (std::size_t j = lo; j < hi; ++j) yscale = std::max(yscale, std::abs(f[j]));
  if (!(yscale > 0.0)) yscale = 1.0;
  const double s_start = (t_start - t.front()) / t0;
  // The hinge only where the kink lies inside the window (else the column is
  // zero or collinear with gamma).
  const double s_kink = (t_kink - t.front()) / t0;
  const bool kink = t_kink > t_start + 0.1 * t0 && t_kink < t_stop - 0.1 * t0;
  const Eigen::Index np = kink ? 11 : 9;
  for (Eigen::Index k = 0; k < m; ++k) {
    const std::size_t j = lo + static_cast<std::size_t>(k);
    sv[k] = (t[j] - t.front()) / t0;
    tau[k] = sv[k] - s_start;
    y[k] = f[j] / yscale;
  }
  // Parameters: 0 omega, 1 lambda, 2 kappa, 3 gamma, 4 c0, 5 d, 6 c3, 7 A, 8 B,
  // 9 gamma_kink, 10 c_kink (only when the kink lies inside the window).
  // Trend c0 + d G + E (c3 tau + c_kink q), G = (1 - E)/lambda -> g as
  // lambda -> 0: a weak decay is not the degenerate c0 = -c2 -> infinity.
  // One pseudo-residual w_prior ln(kappa) keeps kappa near 1 where the data
  // cannot fix it (no decay): kappa = 4 or 1/4 costs one noise sample of SSR
  // (sigma from the raw second differences, not from the start misfit).
  double w_prior = 0.0;
  const auto eval = [&sv, &tau, &y, m, s_start, s_kink, kink, np, &w_prior](
                        const Eigen::VectorXd& x, Eigen::VectorXd* res, Eigen::MatrixXd* jac) {
    res->resize(m + 1);
    if (jac) jac->setZero(m + 1, np);
    const double lambda = x[1];
    for (Eigen::Index k = 0; k < m; ++k) {
      const double u = tau[k];
      // E = exp(-lambda g), normalised to 1 at the window start (lambda
      // cannot trade against the amplitudes), g in Box-Cox form so that
      // kappa -> 0 is the power law (s/s_start)^-lambda.
      double g, dg;
      BoxCoxDifference(sv[k], s_start, x[2], &g, &dg);
      const double lg = lambda * g;
      const double e = std::exp(-lg);
      double big_g, dbig_g;  // G and dG/dlambda
      if (std::abs(lg) < 1e-6) {
        big_g = g * (1.0 - 0.5 * lg);
        dbig_g = -0.5 * g * g + lambda * g * g * g / 3.0;
      } else {
        big_g = -std::expm1(-lg) / lambda;
        dbig_g = (g * e * lambda + std::expm1(-lg)) / (lambda * lambda);
      }
      const double cs = std::cos(x[0] * u), sn = std::sin(x[0] * u);
      const double hinge = kink ? std::max(0.0, sv[k] - s_kink) : 0.0;
      const double mod = 1.0 + x[3] * u + (kink ? x[9] * hinge : 0.0);
      const double wave = x[7] * cs + x[8] * sn;
      const double body = x[6] * u + (kink ? x[10] * hinge : 0.0) + mod * wave;  // times E
      (*res)[k] = x[4] + x[5] * big_g + e * body - y[k];
      if (!jac) continue;
      Eigen::MatrixXd& jj = *jac;
      jj(k, 0) = e * mod * u * (-x[7] * sn + x[8] * cs);
      jj(k, 1) = x[5] * dbig_g - g * e * body;
      jj(k, 2) = (x[5] * e - lambda * e * body) * dg;
      jj(k, 3) = e * u * wave;
      jj(k, 4) = 1.0;
      jj(k, 5) = big_g;
      jj(k, 6) = e * u;
      jj(k, 7) = e * mod * cs;
      jj(k, 8) = e * mod * sn;
      if (kink) {
        jj(k, 9) = e * hinge * wave;
        jj(k, 10) = e * hinge;
      }
    }
    (*res)[m] = x[2] > 0.0 ? w_prior * std::log(x[2]) : std::numeric_limits<double>::quiet_NaN();
    if (jac) (*jac)(m, 2) = w_prior / x[2];
  };
  // Start: omega = 2 pi (T = T0), lambda = 1, kappa = 1, gamma = 0, linear
  // part solved exactly.
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(np);
  x0[0] = 2.0 * std::numbers::pi;
  x0[1] = 1.0;
  x0[2] = 1.0;
  {
    Eigen::VectorXd res;
    Eigen::MatrixXd jac;
    eval(x0, &res, &jac);
    std::vector<Eigen::Index> cols{4, 5, 6, 7, 8};
    if (kink) cols.push_back(10);
    Eigen::MatrixXd lin(m, static_cast<Eigen::Index>(cols.size()));
    for (std::size_t c = 0; c < cols.size(); ++c)
      lin.col(static_cast<Eigen::Index>(c)) = jac.col(cols[c]).head(m);
    const Eigen::VectorXd sol = lin.colPivHouseholderQr().solve(y);
    for (std::size_t c = 0; c < cols.size(); ++c) x0[cols[c]] = sol[static_cast<Eigen::Index>(c)];
    w_prior = NoiseSigma(f, lo, hi) / yscale / std::log(4.0);
  }
  const LmOutcome fit = LevenbergMarquardt(eval, x0, 500);
  const std::string how =
      "least-squares fit of the modulated cos^2 term to " + FormatNumber(static_cast<double>(m), 6) +
      " raw samples over [" + FormatNumber(t_start, 6) + ", " + FormatNumber(t_stop, 6) +
      "] s, started from the spacing of the first maxima T0 = " + FormatNumber(t0, 6) + " s";
  if (!fit.converged || !(fit.x[0] > 0.0)) {
    Measured out = Good(t0, kNaN, "spacing of the first maxima");
    MarkDoubtful(&out, "the cos^2 fit did not converge");
    return out;
  }
  const double period = 2.0 * std::numbers::pi * t0 / fit.x[0];
  const std::optional<FitCovariance> cov = Covariance(fit.jacobian, fit.residual, tau_floor);
  const double se =
      cov ? 2.0 * std::numbers::pi * t0 * std::sqrt(cov->cov(0, 0)) / (fit.x[0] * fit.x[0]) : kNaN;
  Measured out = Good(period, se, how);
  if (!cov)
    MarkDoubtful(&out, "rank-deficient fit, no standard error");
  else if (cov->tau_capped)
    MarkDoubtful(&out, "autocorrelation sum capped: error is a lower bound");
  if (std::abs(period / t0 - 1.0) > kPeriodMaxDeviation)
    MarkDoubtful(&out, "fitted T far from the start value");
  if (!(se / period <= kPeriodMaxRelError))
    MarkDoubtful(&out, "relative standard error above " + FormatNumber(100.0 * kPeriodMaxRelError, 6) + " %");
  return out;
}

// Start value T0: the median spacing of the first maxima of the smoothed
// force after the first peak, each confirmed by a fall of delta on both sides
// (zigzag with hysteresis, delta = max(4 sigma_smoothed, 2 % f_p)). Up to
// kStartPeaks maxima. 0 when fewer than two maxima exist.
constexpr int kStartPeaks = 4;
double PeriodGuess_s(const std::vector<double>& t, const std::vector<double>& fs,
                     std::size_t first_peak, double delta, double max_period_s) {
  std::vector<double> peaks{t[first_peak]};
  bool seeking_trough = true;
  std::size_t ext = first_peak;  // running extreme
  for (std::size_t i = first_peak + 1; i < t.size() && peaks.size() < kStartPeaks; ++i) {
    if (seeking_trough) {
      if (fs[i] < fs[ext]) ext = i;
      if (fs[i] > fs[ext] + delta) {
        seeking_trough = false;
        ext = i;
      }
    } else {
      if (fs[i] > fs[ext]) ext = i;
      if (fs[i] < fs[ext] - delta) {
        double tp = t[ext];
        if (ext > 0 && ext + 1 < t.size()) {  // parabolic refinement
          const double den = fs[ext - 1] - 2.0 * fs[ext] + fs[ext + 1];
          if (den < 0.0)
            tp += 0.5 * (fs[ext - 1] - fs[ext + 1]) / den * 0.5 * (t[ext + 1] - t[ext - 1]);
        }
        if (tp - peaks.back() > max_period_s) break;
        peaks.push_back(tp);
        seeking_trough = true;
        ext = i;
      }
    }
  }
  if (peaks.size() < 2) return 0.0;
  std::vector<double> gaps;
  for (std::size_t k = 1; k < peaks.size(); ++k) gaps.push_back(peaks[k] - peaks[k - 1]);
  return Median(std::move(gaps));
}

// Least-squares fit of the modulated cos^2 term (header essay).
Measured Period(const ImpactRecord& r, const std::vector<double>& fs, const Peak& peak, double w,
                double dt, double t_kink, double tau_floor, const FeatureExtractionOptions& o) {
  const std::vector<double>& t = r.t_s;
  const std::vector<double>& f = r.f_kN_per_m;
  if (!peak.t_p.usable()) return Missing("no first peak");
  const double transit = r.impact.h0_m / r.u_m_m_per_s;
  // The start value is read off a force smoothed over the shortest plausible
  // period (kMinPeriodTransits h0/u_m), not over w: on coarse DEM records the
  // top of the impact peak carries grain-scale swings of 20-30 % of f_p over
  // a few w, which the zigzag took for maxima (T01 at D/h0 = 1/6: T0 =
  // 0.068 s against a visible 0.3 s oscillation). A box of width T_min keeps
  // 94 % of an oscillation of period 5 T_min.
  const double w_guess = std::max(w, kMinPeriodTransits * transit);
  const std::vector<double> fg = w_guess > w ? BoxSmooth(t, f, w_guess) : fs;
  std::size_t start = peak.index;  // the broad smoothing moves the peak a little
  while (start + 1 < t.size() && fg[start + 1] >= fg[start]) ++start;
  while (start > 0 && fg[start - 1] > fg[start] && t[peak.index] - t[start - 1] < w_guess) --start;
  const double sigma_s = NoiseSigma(f, 0, f.size()) / std::sqrt(std::max(1.0, w_guess / dt));
  const double delta = std::max(4.0 * sigma_s, 0.02 * peak.f_p.value);
  const double t0 = PeriodGuess_s(t, fg, start, delta, kMaxPeriodTransits * transit);
  if (!(t0 > 0.0))
    return Missing("no post-peak oscillation found (fewer than two maxima confirmed by a fall of " +
                   FormatNumber(delta, 6) + " kN/m)");
  return FitPeriod(r, peak.t_p.value, t0, t_kink, tau_floor, o);
}

struct Arrival {
  Measured t_bar;
  std::size_t index = 0;  // first sample at or past t_bar
};

Arrival ArrivalTime(const ImpactRecord& r, const std::vector<double>& hs, double w, double dt,
                    double tau_floor) {
  const std::vector<double>& t = r.t_s;
  const double h0 = r.impact.h0_m;
  Arrival a;
  const std::string how = "first time the smoothed h(t) reaches h0 = " + FormatNumber(h0, 6) + " m";
  if (hs.front() >= h0) {
    a.t_bar = Good(t.front(), kNaN, how + ": h starts at or above h0 (front arriving at once)");
    return a;
  }
  std::size_t i = 1;
  while (i < t.size() && hs[i] < h0) ++i;
  if (i == t.size()) {
    a.t_bar = Missing("h(t) never reaches h0 = " + FormatNumber(h0, 6) +
                      " m (max of the smoothed h: " + FormatNumber(*std::max_element(hs.begin(), hs.end()), 6) +
                      " m): the mass stopped before its front flattened");
    return a;
  }
  const double frac = (h0 - hs[i - 1]) / (hs[i] - hs[i - 1]);
  const double t_cross = t[i - 1] + frac * (t[i] - t[i - 1]);
  a.index = i;
  // Hinge fit h = h0 + s1 min(t - t_k, 0) + s2 max(t - t_k, 0) to the raw
  // samples within 2w of the smoothed crossing (the box average crosses late
  // by up to w/2 at a concave kink; the hinge does not).
  const std::size_t lo =
      static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t_cross - 2.0 * w) - t.begin());
  const std::size_t hi =
      static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t_cross + 2.0 * w) - t.begin());
  const Eigen::Index m = static_cast<Eigen::Index>(hi - lo);
  const double s1_0 = (h0 - Interpolate(t, hs, t_cross - w)) / std::min(w, t_cross - t.front());
  const double s2_0 = (Interpolate(t, hs, t_cross + w) - h0) / w;
  if (m >= 8 && s1_0 > 0.0) {
    Eigen::VectorXd tt(m), y(m);
    for (Eigen::Index k = 0; k < m; ++k) {
      const std::size_t j = lo + static_cast<std::size_t>(k);
      tt[k] = (t[j] - t_cross) / w;
      y[k] = r.h_m[j];
    }
    // Parameters: 0 (t_k - t_cross)/w, 1 s1 w [m], 2 s2 w [m].
    const auto eval = [&tt, &y, m, h0](const Eigen::VectorXd& x, Eigen::VectorXd* res,
                                       Eigen::MatrixXd* jac) {
      res->resize(m);
      if (jac) jac->resize(m, 3);
      for (Eigen::Index k = 0; k < m; ++k) {
        const double d = tt[k] - x[0];
        const bool before = d < 0.0;
        (*res)[k] = h0 + (before ? x[1] : x[2]) * d - y[k];
        if (jac) {
          (*jac)(k, 0) = before ? -x[1] : -x[2];
          (*jac)(k, 1) = before ? d : 0.0;
          (*jac)(k, 2) = before ? 0.0 : d;
        }
      }
    };
    // The SSR has gradient jumps where t_k passes a sample, so local descent
    // can stick on a sample time: first the global minimum of the profile
    // SSR(t_k) on a fine grid (for fixed t_k the slopes are closed-form, their
    // columns having disjoint support), then Levenberg-Marquardt from there
    // for the error.
    const auto profile = [&tt, &y, m, h0](double uk, double* s1, double* s2) {
      double a1 = 0, b1 = 0, a2 = 0, b2 = 0;
      for (Eigen::Index k = 0; k < m; ++k) {
        const double d = tt[k] - uk, z = y[k] - h0;
        (d < 0.0 ? a1 : a2) += d * d;
        (d < 0.0 ? b1 : b2) += d * z;
      }
      *s1 = a1 > 0.0 ? b1 / a1 : 0.0;
      *s2 = a2 > 0.0 ? b2 / a2 : 0.0;
      double ssr = 0.0;
      for (Eigen::Index k = 0; k < m; ++k) {
        const double d = tt[k] - uk;
        const double rk = h0 + (d < 0.0 ? *s1 : *s2) * d - y[k];
        ssr += rk * rk;
      }
      return ssr;
    };
    constexpr int kGrid = 400;
    double best_u = 0.0, best_ssr = std::numeric_limits<double>::infinity(), bs1 = s1_0 * w,
           bs2 = s2_0 * w;
    for (int g = 0; g <= kGrid; ++g) {
      const double uk = tt[2] + (tt[m - 3] - tt[2]) * g / kGrid;
      double s1, s2;
      const double ssr = profile(uk, &s1, &s2);
      if (s1 > 0.0 && ssr < best_ssr) {
        best_ssr = ssr;
        best_u = uk;
        bs1 = s1;
        bs2 = s2;
      }
    }
    Eigen::VectorXd x0(3);
    x0 << best_u, bs1, bs2;
    const LmOutcome fit = LevenbergMarquardt(eval, x0, 200);
    const double tk = t_cross + fit.x[0] * w;
    if (fit.converged && fit.x[1] > 0.0 && tk > t[lo] && tk < t[hi - 1]) {
      const std::optional<FitCovariance> cov = Covariance(fit.jacobian, fit.residual, tau_floor);
      a.t_bar =
          Good(tk, cov ? w * std::sqrt(cov->cov(0, 0)) : kNaN,
               how + ": two-slope line through h0 fitted to " + FormatNumber(static_cast<double>(m), 6) +
                   " raw h samples within 2w of the smoothed crossing at " + FormatNumber(t_cross, 6) + " s");
      if (!cov) MarkDoubtful(&a.t_bar, "rank-deficient hinge fit, no standard error");
      return a;
    }
  }
  // Fallback: the smoothed crossing, error = smoothed noise / slope.
  const double sigma = NoiseSigma(r.h_m, 0, t.size());
  const double sigma_s = sigma / std::sqrt(std::max(1.0, w / dt));
  a.t_bar = Good(t_cross, s1_0 > 0.0 ? sigma_s / s1_0 : kNaN, how + " (smoothed crossing)");
  MarkDoubtful(&a.t_bar, "the hinge fit failed; the smoothed crossing lags a kink by up to w/2");
  a.index = i;
  return a;
}

// Growth rate of h(t) past t_bar in the model's own form (Eq. 17,
// reconstructed): h = H - (H - h0) exp(-beta (t - t_bar)) for t >= t_bar,
// t_bar from Eq. 2 (as in prediction), H the at-rest mean h_res; beta [1/s]
// is the one free parameter, fitted to the raw h samples from t_bar on.
Measured GrowthRate(const ImpactRecord& r, const Measured& h_res, const std::vector<double>& hs,
                    double tau_floor) {
  const std::vector<double>& t = r.t_s;
  const std::vector<double>& h = r.h_m;
  const double h0 = r.impact.h0_m;
  if (!h_res.usable()) return Missing("no h_res: " + h_res.note);
  const double t_bar = t.front() + r.impact.TBar_s();
  const std::size_t lo =
      static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t_bar) - t.begin());
  const std::size_t n = t.size();
  if (n - lo < 10) return Missing("fewer than 10 h samples after t_bar (Eq. 2)");
  const double H = h_res.value;
  const double sigma = NoiseSigma(h, lo, n);
  if (!(H - h0 > 3.0 * sigma))
    return Missing("h_res - h0 = " + FormatNumber(H - h0, 6) + " m is within the noise (" + FormatNumber(sigma, 6) +
                   " m): no growth past t_bar to fit");
  const double span = t.back() - t_bar;
  // beta start: the time to 63 % of the growth on the smoothed h.
  double beta0 = 3.0 / span;
  for (std::size_t i = lo; i < n; ++i) {
    if (hs[i] >= h0 + (1.0 - std::exp(-1.0)) * (H - h0)) {
      if (t[i] > t_bar) beta0 = 1.0 / (t[i] - t_bar);
      break;
    }
  }
  const Eigen::Index m = static_cast<Eigen::Index>(n - lo);
  Eigen::VectorXd u(m), y(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const std::size_t j = lo + static_cast<std::size_t>(k);
    u[k] = (t[j] - t_bar) / span;
    y[k] = h[j];
  }
  // Parameter: log(beta*span), so that beta stays positive.
  const auto eval = [&u, &y, m, h0, H](const Eigen::VectorXd& x, Eigen::VectorXd* res,
                                       Eigen::MatrixXd* jac) {
    res->resize(m);
    if (jac) jac->resize(m, 1);
    const double k = std::exp(x[0]);
    for (Eigen::Index i = 0; i < m; ++i) {
      const double e = std::exp(-k * u[i]);
      (*res)[i] = H - (H - h0) * e - y[i];
      if (jac) (*jac)(i, 0) = (H - h0) * u[i] * e * k;
    }
  };
  // A coarse scan first: the cost is unimodal in log beta, but LM from a poor
  // start can stall on the plateau of very fast growth.
  double start_lk = std::log(beta0 * span);
  double best = std::numeric_limits<double>::infinity();
  for (double lk = -3.0; lk <= 12.0; lk += 0.25) {
    const double k = std::exp(lk);
    double ssr = 0;
    for (Eigen::Index i = 0; i < m; ++i) {
      const double d = H - (H - h0) * std::exp(-k * u[i]) - y[i];
      ssr += d * d;
    }
    if (ssr < best) {
      best = ssr;
      start_lk = lk;
    }
  }
  Eigen::VectorXd x0(1);
  x0 << start_lk;
  const LmOutcome fit = LevenbergMarquardt(eval, x0, 500);
  if (!fit.converged) return Missing("the Eq. 17 fit did not converge");
  const double k = std::exp(fit.x[0]);
  const double beta = k / span;
  const std::optional<FitCovariance> cov = Covariance(fit.jacobian, fit.residual, tau_floor);
  const double se = cov ? beta * std::sqrt(cov->cov(0, 0)) : kNaN;
  Measured out = Good(beta, se,
                      "fit of Eq. 17 (reconstructed) h = h_res - (h_res - h0) exp(-beta (t - t_bar)) "
                      "to " + FormatNumber(static_cast<double>(m), 6) + " h samples from t_bar (Eq. 2) on" +
                          (cov && cov->tau_capped
                               ? "; autocorrelation sum capped (the shape misfits slowly): the "
                                 "error is a lower bound"
                               : ""));
  if (!cov) MarkDoubtful(&out, "rank-deficient fit, no standard error");
  if (!(se / beta <= kGrowthMaxRelError))
    MarkDoubtful(&out, "relative standard error above " + FormatNumber(100.0 * kGrowthMaxRelError, 6) + " %");
  if (h_res.quality == Quality::kDoubtful) MarkDoubtful(&out, "h_res is doubtful");
  return out;
}

void ValidateRecord(const ImpactRecord& r, const FeatureExtractionOptions& o) {
  Violations v;
  v.Append(o.Validate());
  v.Append(r.impact.Validate(), "impact.");
  if (!std::isfinite(r.u_m_m_per_s) || !(r.u_m_m_per_s > 0.0))
    v.Add("u_m = " + FormatNumber(r.u_m_m_per_s, 6) +
          "; must be a finite number > 0 (compression-wave velocity for this n0, m/s)");
  const std::size_t n = r.t_s.size();
  if (n == 0) {
    v.Add("t_s: the record is empty; must hold at least " +
          FormatNumber(static_cast<double>(kMinRecordSamples), 6) + " samples");
  } else if (n < kMinRecordSamples) {
    v.Add("t_s holds " + FormatNumber(static_cast<double>(n), 6) + " samples; must hold at least " +
          FormatNumber(static_cast<double>(kMinRecordSamples), 6));
  }
  if (r.f_kN_per_m.size() != n)
    v.Add("f_kN_per_m holds " + FormatNumber(static_cast<double>(r.f_kN_per_m.size()), 6) +
          " samples; must hold as many as t_s (" + FormatNumber(static_cast<double>(n), 6) + ")");
  if (!r.h_m.empty() && r.h_m.size() != n)
    v.Add("h_m holds " + FormatNumber(static_cast<double>(r.h_m.size()), 6) +
          " samples; must be empty (no h(t) channel) or hold as many as t_s (" +
          FormatNumber(static_cast<double>(n), 6) + ")");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(r.t_s[i])) {
      v.Add("t_s[" + std::to_string(i) + "] = " + FormatNumber(r.t_s[i], 6) + "; must be finite");
      break;
    }
    if (i > 0 && !(r.t_s[i] > r.t_s[i - 1])) {
      v.Add("t_s[" + std::to_string(i) + "] = " + FormatNumber(r.t_s[i], 6) + "; must be > t_s[" +
            std::to_string(i - 1) + "] = " + FormatNumber(r.t_s[i - 1], 6) + " (time strictly increasing)");
      break;
    }
  }
  const auto finite = [&v](const std::vector<double>& x, const char* name) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!std::isfinite(x[i])) {
        v.Add(std::string(name) + "[" + std::to_string(i) + "] = " + FormatNumber(x[i], 6) +
              "; must be finite");
        return;
      }
    }
  };
  finite(r.f_kN_per_m, "f_kN_per_m");
  finite(r.h_m, "h_m");
  if (r.t_rest_s && n > 0 &&
      (!std::isfinite(*r.t_rest_s) || *r.t_rest_s < r.t_s.front() || *r.t_rest_s > r.t_s.back()))
    v.Add("t_rest = " + FormatNumber(*r.t_rest_s, 6) + " s; must lie within the record [" + FormatNumber(r.t_s.front(), 6) +
          ", " + FormatNumber(r.t_s.back(), 6) + "] s");
  v.ThrowIfAny();
}

}  // namespace

Violations FeatureExtractionOptions::Validate() const {
  Violations v;
  const auto open01 = [&v](const char* name, double x) {
    if (!(x > 0.0 && x < 1.0))
      v.Add(std::string(name) + " = " + FormatNumber(x, 6) + "; must be in (0, 1)");
  };
  if (!(smoothing_transit_fraction > 0.0 && smoothing_transit_fraction <= 10.0))
    v.Add("smoothing_transit_fraction = " + FormatNumber(smoothing_transit_fraction, 6) +
                "; must be in (0, 10] (box width in units of h0/u_m)");
  open01("peak_threshold_fraction", peak_threshold_fraction);
  open01("peak_drop_fraction", peak_drop_fraction);
  if (!(period_fit_cycles >= 1.0 && period_fit_cycles <= 20.0))
    v.Add("period_fit_cycles = " + FormatNumber(period_fit_cycles, 6) + "; must be in [1, 20]");
  open01("rest_window_fraction", rest_window_fraction);
  if (min_rest_window_samples < 5)
    v.Add("min_rest_window_samples = " + std::to_string(min_rest_window_samples) +
                "; must be >= 5");
  if (!(rest_drift_tolerance >= 0.0) || !std::isfinite(rest_drift_tolerance))
    v.Add("rest_drift_tolerance = " + FormatNumber(rest_drift_tolerance, 6) +
                "; must be a finite number >= 0");
  return v;
}

double IntegratedAutocorrelationTime(std::span<const double> x, bool* capped) {
  if (capped) *capped = false;
  const std::size_t n = x.size();
  if (n < 4) return 1.0;
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  const auto autocov = [&x, n, mean](std::size_t lag) {
    double c = 0.0;
    for (std::size_t i = 0; i + lag < n; ++i) c += (x[i] - mean) * (x[i + lag] - mean);
    return c / static_cast<double>(n);
  };
  const double c0 = autocov(0);
  if (!(c0 > 0.0)) return 1.0;
  // Geyer's initial positive sequence: Gamma_m = rho_2m + rho_2m+1 while > 0.
  // At most n/4 lags (beyond, the estimate is noise) and kMaxLags (cost
  // O(n * lags); a correlation time of thousands of samples is a drift, not
  // noise).
  const std::size_t max_lag = std::min(n / 4, kMaxLags);
  double sum = 0.0;  // sum of Gamma_m
  std::size_t lag = 0;
  bool hit_cap = true;
  while (lag + 1 <= max_lag) {
    const double gamma = (autocov(lag) + autocov(lag + 1)) / c0;
    if (!(gamma > 0.0)) {
      hit_cap = false;
      break;
    }
    sum += gamma;
    lag += 2;
  }
  if (capped) *capped = hit_cap;
  return std::max(1.0, 2.0 * sum - 1.0);
}

CorrelatedMean MeanWithCorrelatedError(std::span<const double> x) {
  CorrelatedMean out;
  const std::size_t n = x.size();
  if (n == 0) return out;
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  out.mean = mean;
  if (n < 2) return out;
  double var = 0.0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= static_cast<double>(n - 1);
  out.tau_int = IntegratedAutocorrelationTime(x, &out.tau_capped);
  out.std_error = std::sqrt(var * out.tau_int / static_cast<double>(n));
  return out;
}

CaseFeatures ExtractFeatures(const ImpactRecord& r, const FeatureExtractionOptions& o) {
  ValidateRecord(r, o);
  CaseFeatures cf;
  cf.id = r.id;
  cf.source = r.source;
  cf.impact = r.impact;
  cf.u_m_m_per_s = r.u_m_m_per_s;
  const std::vector<double>& t = r.t_s;
  const std::vector<double>& f = r.f_kN_per_m;
  const double h0 = r.impact.h0_m;
  const double dt = MedianSpacing(t);
  const double w = std::max(o.smoothing_transit_fraction * h0 / r.u_m_m_per_s, 3.0 * dt);
  const bool has_h = !r.h_m.empty();

  // The at-rest window first: its noise correlation (when steady) is the
  // floor of tau_int for the short fit windows of the peak and t_bar.
  const Window rest = RestWindow(r, o);
  bool f_steady = true;
  double f_tau = 1.0;
  cf.f_res_kN_per_m = WindowMean(t, f, rest, o, &f_steady, &f_tau);
  if (r.came_to_rest.has_value() && !*r.came_to_rest)
    MarkDoubtful(&cf.f_res_kN_per_m, "the run never came to rest (producer's stop rule)");
  cf.at_rest = r.came_to_rest.value_or(true) && f_steady;
  const double f_tau_floor = f_steady ? f_tau : 1.0;

  const std::vector<double> fs = BoxSmooth(t, f, w);
  const Peak peak = FirstPeak(r, fs, w, dt, f_tau_floor, o);
  cf.f_p_kN_per_m = peak.f_p;
  cf.t_p_s = peak.t_p;

  const std::string no_h = "no h(t) channel in the record";
  std::vector<double> hs;
  double h_tau_floor = 1.0;
  if (has_h) {
    hs = BoxSmooth(t, r.h_m, w);
    bool h_steady = true;
    double h_tau = 1.0;
    cf.h_res_m = WindowMean(t, r.h_m, rest, o, &h_steady, &h_tau);
    if (h_steady) h_tau_floor = h_tau;
    if (r.came_to_rest.has_value() && !*r.came_to_rest)
      MarkDoubtful(&cf.h_res_m, "the run never came to rest (producer's stop rule)");
    // The contact height of a deposit at rest is the top of one grain: a
    // steady window has next to no scatter (seen: SE 5e-6 m at D = 0.5 m),
    // yet h_res is known only to about a grain. Floor the error at the
    // quantisation error of a grain, D/sqrt(12), when D is known, so that
    // such cases do not dominate the whitened law fits.
    if (r.impact.D_m && cf.h_res_m.usable()) {
      const double floor_se = *r.impact.D_m / std::sqrt(12.0);
      if (!(cf.h_res_m.std_error >= floor_se)) {
        cf.h_res_m.std_error = floor_se;
        cf.h_res_m.note += "; std. error floored at D/sqrt(12)";
      }
    }
    cf.h_res_star = {cf.h_res_m.value / h0, cf.h_res_m.std_error / h0, cf.h_res_m.quality,
                     "h_res/h0"};
    const double scale_N_per_m =
        0.5 * r.impact.BulkDensity() * r.impact.g_m_per_s2 * cf.h_res_m.value * cf.h_res_m.value;
    const double k = cf.f_res_kN_per_m.value * 1000.0 / scale_N_per_m;
    const double rel_f = cf.f_res_kN_per_m.std_error / cf.f_res_kN_per_m.value;
    const double rel_h = cf.h_res_m.std_error / cf.h_res_m.value;
    cf.k_res_star = {k, std::abs(k) * std::sqrt(rel_f * rel_f + 4.0 * rel_h * rel_h),
                     Worst(cf.f_res_kN_per_m.quality, cf.h_res_m.quality),
                     "f_res/(1/2 rho g h_res^2) (Eq. 3), rho = rho_s (1 - n0)"};
    if (cf.k_res_star.quality == Quality::kDoubtful)
      cf.k_res_star.note += "; doubtful: f_res or h_res doubtful";
  } else {
    cf.h_res_m = Missing(no_h);
    cf.h_res_star = Missing(no_h);
    cf.k_res_star = Missing(no_h + " (k_res* needs h_res)");
  }

  Arrival arrival;
  if (has_h) {
    arrival = ArrivalTime(r, hs, w, dt, h_tau_floor);
    cf.t_bar_s = arrival.t_bar;
  } else {
    cf.t_bar_s = Missing(no_h);
  }

  // The kink of h* (Eq. 17) for the envelope of the cos^2 fit: the measured
  // t_bar, else Eq. 2 from the case inputs.
  const double t_kink = cf.t_bar_s.usable() ? cf.t_bar_s.value : t.front() + r.impact.TBar_s();
  cf.period_s = Period(r, fs, peak, w, dt, t_kink, f_tau_floor, o);
  if (cf.period_s.usable()) {
    const double ur = 2.0 * h0 / cf.period_s.value;
    cf.u_r_m_per_s = {ur, ur * cf.period_s.std_error / cf.period_s.value, cf.period_s.quality,
                      "2 h0/T (Eq. 6)"};
  } else {
    cf.u_r_m_per_s = Missing("no period T");
  }

  if (r.impact.alpha0_deg >= 90.0) {
    cf.tp_over_tbar =
        Missing("alpha0 = 90 deg: t_bar = 0, t_p/t_bar undefined (excluded from the c_n law)");
  } else if (!cf.t_bar_s.usable()) {
    cf.tp_over_tbar = Missing("no t_bar: " + cf.t_bar_s.note);
  } else if (!cf.t_p_s.usable()) {
    cf.tp_over_tbar = Missing("no first peak");
  } else if (cf.t_bar_s.value - t.front() < w) {
    cf.tp_over_tbar =
        Missing("t_bar = " + FormatNumber(cf.t_bar_s.value, 6) +
                " s is within one smoothing width of the record start: ratio undefined");
  } else {
    const double ratio = cf.t_p_s.value / cf.t_bar_s.value;
    const double rp = cf.t_p_s.std_error / cf.t_p_s.value;
    const double rb = cf.t_bar_s.std_error / cf.t_bar_s.value;
    cf.tp_over_tbar = {ratio, ratio * std::sqrt(rp * rp + rb * rb),
                       Worst(cf.t_p_s.quality, cf.t_bar_s.quality),
                       "measured t_p / measured t_bar"};
  }

  cf.growth_rate_per_s = has_h ? GrowthRate(r, cf.h_res_m, hs, h_tau_floor) : Missing(no_h);
  if (o.contact_height_shape == ContactHeightShape::kPerTBar) {
    // b per unit t_bar (Eq. 2's), undefined where t_bar = 0.
    const Measured& g = cf.growth_rate_per_s;
    const double t_bar = r.impact.TBar_s();
    if (!g.usable())
      cf.b = Missing(g.note);
    else if (!(t_bar > 0.0))
      cf.b = Missing("alpha0 = 90 deg: t_bar = 0, b = beta t_bar (contact height tbar) undefined");
    else
      cf.b = {g.value * t_bar, g.std_error * t_bar, g.quality,
              "b = beta t_bar, t_bar of Eq. 2 (contact height tbar); " + g.note};
  } else if (cf.growth_rate_per_s.usable() && cf.period_s.usable()) {
    const Measured& g = cf.growth_rate_per_s;
    const double b = g.value * cf.period_s.value;
    const double rb = g.std_error / g.value, rt = cf.period_s.std_error / cf.period_s.value;
    cf.b = {b, b * std::sqrt(rb * rb + rt * rt), Worst(g.quality, cf.period_s.quality),
            "b = beta T (window T); " + g.note};
  } else {
    cf.b = Missing(cf.growth_rate_per_s.usable() ? "no period T to express b per unit t* = t/T"
                                                 : cf.growth_rate_per_s.note);
  }

  const std::string eq7 = "not measured by ExtractFeatures: set by the Eq. 7 fit";
  cf.c1 = Missing(eq7);
  cf.c2 = Missing(eq7);

  double impulse = 0.0;
  for (std::size_t i = 1; i < t.size(); ++i) impulse += 0.5 * (f[i] + f[i - 1]) * (t[i] - t[i - 1]);
  cf.impulse_kNs_per_m = Good(impulse, kNaN,
                              "trapezoid of f over the whole record [" + FormatNumber(t.front(), 6) + ", " +
                                  FormatNumber(t.back(), 6) + "] s, residual part included");
  return cf;
}

}  // namespace impactfit::fit
