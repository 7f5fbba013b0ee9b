#include "impactfit/fit/prediction_band.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "impactfit/core/error.h"
#include "impactfit/fit/student_t.h"

namespace impactfit::fit {
namespace {

struct Values {
  std::vector<double> f;
  double f_p = 0, impulse = 0, f_res = 0;
};

Values Evaluate(const ImpactCase& c, const CoefficientSet& set, ContactHeightShape shape,
                double t_end, double dt) {
  const LoadingFunction lf(c, set, shape);
  Curve curve;
  lf.Sample(t_end, dt, &curve);
  const PredictionSummary s = lf.Summarize(curve);
  return {std::move(curve.force_kN_per_m), s.f_p_kN_per_m, s.impulse_kNs_per_m, s.f_res_kN_per_m};
}

bool HasCovariance(const CoefficientSet& set) {
  return set.covariance.size() == kNumCoefficients * kNumCoefficients;
}

bool HasScatter(const CoefficientSet& set) {
  const auto& sc = set.scatter;
  return sc.cases >= 3 && std::isfinite(sc.log_f_p) && std::isfinite(sc.log_impulse) &&
         std::isfinite(sc.nrmse);
}

}  // namespace

const char* const kNoPredictionBand =
    "the coefficient file carries neither a covariance nor the scatter of DEM cases about its "
    "laws: no band (a refit by `impactfit recalibrate` has both)";

bool CanComputePredictionBand(const CoefficientSet& set) {
  return HasCovariance(set) || HasScatter(set);
}

PredictionBand ComputePredictionBand(const ImpactCase& c, const CoefficientSet& set,
                                     ContactHeightShape shape, const Curve& curve, double level) {
  if (!(level > 0.0 && level < 1.0))
    throw InputError("band level = " + std::to_string(level) + "; must be in (0, 1)");
  constexpr std::size_t N = kNumCoefficients;
  const bool have_cov = HasCovariance(set);
  const auto& sc = set.scatter;
  const bool have_scatter = HasScatter(set);
  if (!have_cov && !have_scatter) throw InputError(kNoPredictionBand);
  PredictionBand band;
  band.level = level;
  band.with_coefficients = have_cov;
  band.with_scatter = have_scatter;
  const double t_end = curve.t_s.empty() ? 0.0 : curve.t_s.back();
  const double dt = curve.dt_s;
  const LoadingFunction central_lf(c, set, shape);
  const PredictionSummary central = central_lf.Summarize(curve);
  const std::size_t n = curve.force_kN_per_m.size();

  // Coefficient part: gradients by central differences.
  std::vector<double> var_f(n, 0.0);
  double var_fp = 0, var_imp = 0, var_fres = 0;
  int skipped = 0;
  if (have_cov) {
    std::vector<std::vector<double>> gf(N);
    std::vector<double> gp(N, 0.0), gi(N, 0.0), gr(N, 0.0);
    std::vector<bool> used(N, false);
    for (std::size_t k = 0; k < N; ++k) {
      const double var = set.covariance[k * N + k];
      if (!(var > 0.0) || !std::isfinite(var)) continue;
      const double h = 1e-3 * std::sqrt(var);
      CoefficientSet up = set, down = set;
      up.values[k] += h;
      down.values[k] -= h;
      try {
        const Values a = Evaluate(c, up, shape, t_end, dt), b = Evaluate(c, down, shape, t_end, dt);
        gf[k].resize(n);
        for (std::size_t i = 0; i < n; ++i) gf[k][i] = (a.f[i] - b.f[i]) / (2 * h);
        gp[k] = (a.f_p - b.f_p) / (2 * h);
        gi[k] = (a.impulse - b.impulse) / (2 * h);
        gr[k] = (a.f_res - b.f_res) / (2 * h);
        used[k] = true;
      } catch (const InputError&) {
        ++skipped;  // the function is undefined a step away: this direction is left out
      }
    }
    for (std::size_t k = 0; k < N; ++k) {
      if (!used[k]) continue;
      for (std::size_t l = 0; l < N; ++l) {
        if (!used[l]) continue;
        const double s = set.covariance[k * N + l];
        if (s == 0.0 || !std::isfinite(s)) continue;
        for (std::size_t i = 0; i < n; ++i) var_f[i] += gf[k][i] * s * gf[l][i];
        var_fp += gp[k] * s * gp[l];
        var_imp += gi[k] * s * gi[l];
        var_fres += gr[k] * s * gr[l];
      }
    }
  }
  const double p = 0.5 * (1.0 + level);
  const double t = have_scatter ? StudentTQuantile(p, static_cast<double>(sc.cases - 1))
                                : StudentTQuantile(p, 1e9);
  const auto log_interval = [&](double q, double var_q, double s_log, double* lo, double* hi) {
    if (!(q > 0.0)) {
      *lo = *hi = q;
      return;
    }
    const double v = var_q / (q * q) + (have_scatter ? s_log * s_log : 0.0);
    const double half = t * std::sqrt(v);
    *lo = q * std::exp(-half);
    *hi = q * std::exp(half);
  };
  log_interval(central.f_p_kN_per_m, var_fp, sc.log_f_p, &band.f_p_lo, &band.f_p_hi);
  log_interval(central.impulse_kNs_per_m, var_imp, sc.log_impulse, &band.impulse_lo, &band.impulse_hi);
  log_interval(central.f_res_kN_per_m, var_fres,
               std::isfinite(sc.log_f_res) ? sc.log_f_res : 0.0, &band.f_res_lo, &band.f_res_hi);
  band.f_lo_kN_per_m.resize(n);
  band.f_hi_kN_per_m.resize(n);
  const double disc = have_scatter ? sc.nrmse * central.f_p_kN_per_m : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double half = t * std::sqrt(var_f[i] + disc * disc);
    band.f_lo_kN_per_m[i] = std::max(0.0, curve.force_kN_per_m[i] - half);
    band.f_hi_kN_per_m[i] = curve.force_kN_per_m[i] + half;
  }
  band.note = std::string(have_cov ? "coefficient covariance" : "no coefficient covariance") +
              (have_scatter ? " + scatter of " + std::to_string(sc.cases) +
                                  " DEM cases about the laws (leave-one-out)"
                            : " only: no scatter of DEM cases, so this is a confidence band, not a "
                              "prediction interval") +
              (skipped ? "; " + std::to_string(skipped) + " coefficient direction(s) left out "
                                                          "(function undefined a step away)"
                       : "");
  return band;
}

}  // namespace impactfit::fit
