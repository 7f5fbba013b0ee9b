#include "impactfit/fit/global_fit.h"

#include <ceres/ceres.h>


#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "impactfit/core/error.h"
#include "impactfit/fit/student_t.h"
#include "clustered_covariance.h"
#include "peak_measure.h"

namespace impactfit::fit {
namespace {

constexpr int kStride = 4;  // residuals evaluated per dynamic-autodiff pass

struct CaseCost {
  const GlobalFitCase* c;
  MaterialConstants material;
  double force_scale_kN_per_m;
  double wf, wh;  // per-residual weights
  // The peak term (decay_law_fit.h's): the first `full` samples, the
  // averaging width, the record's averaged peak (f* units) and its weight.
  std::size_t full = 0;
  double window_s = 0, peak_star = 0, wp = 0;
  std::vector<double> t_full;
  ContactHeightShape shape;  // the start set's form of Eq. 17

  template <typename T>
  bool operator()(T const* const* params, T* residuals) const {
    const T* coef = params[0];
    LoadingTerms<T> terms;
    if (ComputeTerms(c->impact, coef, material, shape, &terms) !=
        TermsStatus::kOk)
      return false;
    const std::size_t n = c->t_s.size();
    std::vector<T> model(full);
    for (std::size_t i = 0; i < n; ++i) {
      const T ts = c->t_s[i] / terms.period_s;
      const T f = ForceStar(ts, terms);
      if (i < full) model[i] = f;
      residuals[i] = wf * (c->f_kN_per_m[i] / force_scale_kN_per_m - f);
    }
    for (std::size_t i = 0; i < c->h_m.size(); ++i) {
      const T ts = c->t_s[i] / terms.period_s;
      residuals[n + i] = wh * (c->h_m[i] / c->impact.h0_m - ContactHeightStar(ts, terms));
    }
    residuals[n + c->h_m.size()] =
        wp * (internal::SplitPeak(t_full, model.data(), full, window_s) - peak_star);
    if (c->f_res_kN_per_m)
      residuals[n + c->h_m.size() + 1] = wp * (terms.f_res_star - *c->f_res_kN_per_m / force_scale_kN_per_m);
    return true;
  }
};

double RmsNrmse(const std::vector<GlobalFitCase>& cases, const double* coef,
                const MaterialConstants& base, ContactHeightShape shape) {
  double sum = 0;
  int n = 0;
  for (const auto& c : cases) {
    MaterialConstants m = base;
    m.SetCaseUm(c.u_m_m_per_s);
    LoadingTerms<double> terms;
    if (ComputeTerms(c.impact, coef, m, shape, &terms) != TermsStatus::kOk)
      continue;
    const double scale = c.impact.ForceScale_N_per_m() / 1000.0;
    double sq = 0, peak = 0;
    for (std::size_t i = 0; i < c.t_s.size(); ++i) {
      const double d = c.f_kN_per_m[i] - ForceStar(c.t_s[i] / terms.period_s, terms) * scale;
      sq += d * d;
      peak = std::max(peak, c.f_kN_per_m[i]);
    }
    if (peak <= 0) continue;
    const double nrmse = std::sqrt(sq / static_cast<double>(c.t_s.size())) / peak;
    sum += nrmse * nrmse;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

}  // namespace

Violations GlobalFitOptions::Validate() const {
  Violations v;
  if (max_num_iterations < 1)
    v.Add("max_num_iterations = " + std::to_string(max_num_iterations) + "; must be >= 1");
  if (!(std::isfinite(peak_weight) && peak_weight >= 0))
    v.Add("peak_weight = " + std::to_string(peak_weight) + "; must be finite and >= 0");
  if (!(function_tolerance > 0))
    v.Add("function_tolerance = " + std::to_string(function_tolerance) + "; must be > 0");
  return v;
}

GlobalFitResult FitGlobal(const std::vector<GlobalFitCase>& cases, const CoefficientSet& start,
                          const GlobalFitOptions& options) {
  Violations v;
  v.Append(options.Validate());
  if (cases.empty()) v.Add("global fit: no cases");
  for (const auto& c : cases) {
    if (c.t_s.size() < 3 || c.t_s.size() != c.f_kN_per_m.size())
      v.Add("case " + c.id + ": needs >= 3 samples with as many forces as times");
    if (!c.h_m.empty() && c.h_m.size() != c.t_s.size())
      v.Add("case " + c.id + ": contact height has " + std::to_string(c.h_m.size()) +
            " samples, time " + std::to_string(c.t_s.size()));
    if (!(c.u_m_m_per_s > 0)) v.Add("case " + c.id + ": u_m must be > 0");
    v.Append(c.impact.Validate(), "case " + c.id + ": ");
  }
  v.ThrowIfAny();

  GlobalFitResult out;
  std::array<double, kNumCoefficients> x = start.values;
  out.rms_nrmse_start = RmsNrmse(cases, x.data(), start.material, start.contact_height_shape);
  ceres::Problem problem;
  std::vector<ceres::CostFunction*> costs;  // owned by the problem
  int used = 0;
  for (const auto& c : cases) {
    // The per-t_bar contact height is undefined at alpha0 = 90 (t_bar = 0):
    // such a case cannot enter a fit in that form.
    if (start.contact_height_shape == ContactHeightShape::kPerTBar && !(c.impact.TBar_s() > 0.0))
      continue;
    ++used;
    MaterialConstants m = start.material;
    m.SetCaseUm(c.u_m_m_per_s);
    auto* functor = new CaseCost{&c, m, c.impact.ForceScale_N_per_m() / 1000.0, 0, 0, 0, 0, 0, 0, {},
                                 start.contact_height_shape};
    // Each case weighs in by its force NRMSE (residuals over the record's
    // averaged peak F_k, per sqrt of its sample count) and by its peak once
    // more with weight options.peak_weight, as the decay laws' curve fit.
    const std::size_t n = c.t_s.size();
    const double dt = (c.t_s.back() - c.t_s.front()) / static_cast<double>(n - 1);
    functor->window_s = internal::PeakWindow_s(c.impact.h0_m, m.UmAt(c.impact.n0), dt);
    std::vector<double> fs(n);
    for (std::size_t i = 0; i < n; ++i) fs[i] = c.f_kN_per_m[i] / functor->force_scale_kN_per_m;
    const internal::WindowPeak rec_peak = internal::LargestWindowMean(c.t_s, fs.data(), n, functor->window_s);
    const double peak = rec_peak.value;
    {
      LoadingTerms<double> terms;
      double t_cut = rec_peak.t_s + functor->window_s;
      if (ComputeTerms(c.impact, start.values.data(), m, start.contact_height_shape, &terms) ==
          TermsStatus::kOk)
        t_cut = internal::ImpactPhaseEnd_s(c.impact.TBar_s(), terms.period_s, rec_peak.t_s,
                                           functor->window_s);
      while (functor->full < n && c.t_s[functor->full] <= t_cut) ++functor->full;
      functor->t_full.assign(c.t_s.begin(), c.t_s.begin() + static_cast<std::ptrdiff_t>(functor->full));
      functor->peak_star =
          internal::SplitPeak(functor->t_full, fs.data(), functor->full, functor->window_s);
    }
    const double f_scale = peak > 0 ? peak : 1.0;
    functor->wf = c.weight / (f_scale * std::sqrt(static_cast<double>(n)));
    functor->wh = c.h_m.empty() ? 0.0 : c.weight / std::sqrt(static_cast<double>(c.h_m.size()));
    functor->wp = c.weight * options.peak_weight / f_scale;
    auto* cost = new ceres::DynamicAutoDiffCostFunction<CaseCost, kStride>(functor);
    cost->AddParameterBlock(static_cast<int>(kNumCoefficients));
    const int extra = 1 + (c.f_res_kN_per_m ? 1 : 0);
    cost->SetNumResiduals(static_cast<int>(c.t_s.size() + c.h_m.size()) + extra);
    problem.AddResidualBlock(cost, nullptr, x.data());
    costs.push_back(cost);
    out.residuals += static_cast<int>(c.t_s.size() + c.h_m.size()) + extra;
  }
  if (used == 0)
    throw InputError("global fit: no case with alpha0 < 90 deg, which the contact height tbar "
                     "needs (t_bar = 0 at 90 deg)");
  out.cases = used;
  std::vector<int> held;
  for (Coef id : options.held) held.push_back(static_cast<int>(Index(id)));
  std::sort(held.begin(), held.end());
  held.erase(std::unique(held.begin(), held.end()), held.end());
  if (!held.empty())
    problem.SetManifold(x.data(), new ceres::SubsetManifold(static_cast<int>(kNumCoefficients), held));
  ceres::Solver::Options so;
  so.max_num_iterations = options.max_num_iterations;
  so.function_tolerance = options.function_tolerance;
  so.linear_solver_type = ceres::DENSE_QR;
  so.logging_type = ceres::SILENT;
  // A step into a region where some case's function is undefined (no
  // decay, h_res*^2 <= 0) is refused and the trust region shrinks: allow
  // many in a row, far from the optimum they are the rule.
  so.max_num_consecutive_invalid_steps = 100;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.termination = ceres::TerminationTypeToString(summary.termination_type);
  out.message = summary.message;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.cost_start = summary.initial_cost;
  out.cost_final = summary.final_cost;
  out.values = x;
  out.rms_nrmse_final = RmsNrmse(cases, x.data(), start.material, start.contact_height_shape);
  if (options.compute_covariance && out.converged) {
    constexpr int N = static_cast<int>(kNumCoefficients);
    std::vector<int> free;
    for (int k = 0; k < N; ++k)
      if (!std::binary_search(held.begin(), held.end(), k)) free.push_back(k);
    const int P = static_cast<int>(free.size());
    const internal::ClusteredCovariance cc =
        internal::CaseClusteredCovariance(costs, x.data(), N, free, 1e-14);
    switch (cc.status) {
      case internal::ClusteredStatus::kTooFewCases:
        out.covariance_error = "not identifiable: " + std::to_string(out.cases) + " cases for " +
                               std::to_string(P) +
                               " free coefficients (the covariance counts cases)";
        break;
      case internal::ClusteredStatus::kNotEvaluated:
        out.covariance_error = "the Jacobian could not be evaluated at the optimum";
        break;
      case internal::ClusteredStatus::kRankDeficient:
        out.covariance_error =
            "not identifiable jointly: the Jacobian of the free coefficients is rank-deficient for "
            "these cases (e.g. without h(t), h_res* and k_res* trade off in f_res*)";
        break;
      case internal::ClusteredStatus::kOk: {
        std::array<double, kNumCoefficients> se{};  // 0 for the held coefficients
        out.covariance.assign(kNumCoefficients * kNumCoefficients, 0.0);
        for (int a = 0; a < P; ++a) {
          const auto fa = static_cast<std::size_t>(free[static_cast<std::size_t>(a)]);
          se[fa] = std::sqrt(std::max(0.0, cc.cov(a, a)));
          for (int c = 0; c < P; ++c)
            out.covariance[fa * kNumCoefficients +
                           static_cast<std::size_t>(free[static_cast<std::size_t>(c)])] = cc.cov(a, c);
        }
        out.std_errors = se;
        out.held = options.held;
        break;
      }
    }
  }
  return out;
}

std::string FormatGlobalFit(const GlobalFitResult& r, const CoefficientSet& start) {
  std::string s = "global fit of all coefficients against the whole curves (Eq. 7";
  s += " and, where recorded, h(t) with Eq. 17):\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %s after %d iterations over %d cases (%d residuals); "
                "cost %.6g -> %.6g; RMS case NRMSE %.4f -> %.4f\n",
                r.termination.c_str(), r.iterations, r.cases, r.residuals, r.cost_start,
                r.cost_final, r.rms_nrmse_start, r.rms_nrmse_final);
  s += line;
  if (!r.std_errors) s += "  standard errors: " + r.covariance_error + "\n";
  std::snprintf(line, sizeof line, "  %-14s %12s %12s %12s\n", "name", "start", "global",
                "std. error");
  s += line;
  for (const auto& info : CoefficientTable()) {
    const std::size_t k = Index(info.id);
    const std::string se = r.std_errors ? std::to_string((*r.std_errors)[k]) : "-";
    std::snprintf(line, sizeof line, "  %-14s %12.6g %12.6g %12s\n", std::string(info.name).c_str(),
                  start.values[k], r.values[k], se.c_str());
    s += line;
  }
  return s;
}

GlobalFitOptions GlobalOptionsFor(const FitChainResult& staged) {
  GlobalFitOptions o;
  for (const CoefficientEstimate& e : staged.coefficients)
    if (e.status != EstimateStatus::kFitted &&
        std::find(o.held.begin(), o.held.end(), e.id) == o.held.end())
      o.held.push_back(e.id);
  return o;
}

FitChainResult GlobalAsChainResult(const FitChainResult& staged, const GlobalFitResult& global) {
  FitChainResult out = staged;
  constexpr std::size_t N = kNumCoefficients;
  const bool ok = global.converged && global.std_errors && global.covariance.size() == N * N;
  const std::string reason =
      !global.converged ? "the global fit did not converge (" + global.termination + ")"
                        : "the global fit has no covariance: " + global.covariance_error;
  const int dof = global.cases - static_cast<int>(N - global.held.size());
  const double t975 = ok && dof > 0 ? StudentTQuantile(0.975, dof) : 0.0;
  const auto cov = [&global](std::size_t a, std::size_t b) { return global.covariance[a * N + b]; };
  for (CoefficientEstimate& e : out.coefficients) {
    if (e.status != EstimateStatus::kFitted) continue;
    if (std::find(global.held.begin(), global.held.end(), e.id) != global.held.end()) continue;
    const std::size_t k = Index(e.id);
    e.bootstrap_ci95.reset();
    e.termination = global.termination;
    if (!ok) {
      e.status = global.converged ? EstimateStatus::kNotIdentifiable : EstimateStatus::kNotConverged;
      e.reason = reason;
      e.value.reset();
      e.std_error.reset();
      e.ci95.reset();
      continue;
    }
    const double v = global.values[k], se = (*global.std_errors)[k];
    e.cases = global.cases;
    e.value = v;
    e.std_error = se;
    e.ci95 = std::make_pair(v - t975 * se, v + t975 * se);
  }
  out.cross_covariance.clear();
  for (LawFitResult& law : out.laws) {
    law.termination = global.termination;
    law.converged = global.converged;
    law.note = "global fit of the 18 coefficients to the curves (case-clustered covariance)";
    law.bootstrap_resamples = 0;
    law.bootstrap_failures = 0;
    const std::size_t n = law.coefficients.size();
    law.correlation.assign(n, std::vector<double>(n, std::numeric_limits<double>::quiet_NaN()));
    for (std::size_t a = 0; a < n; ++a) {
      law.coefficients[a] = out.coefficients[Index(law.coefficients[a].id)];
      if (law.coefficients[a].status != EstimateStatus::kFitted) continue;
      for (std::size_t b = 0; b < n; ++b) {
        const std::size_t ia = Index(law.coefficients[a].id), ib = Index(law.coefficients[b].id);
        const double d = ok ? std::sqrt(cov(ia, ia) * cov(ib, ib)) : 0.0;
        law.correlation[a][b] = d > 0 ? cov(ia, ib) / d : std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  if (ok) {
    std::vector<std::string> law_of(N);
    for (const LawFitResult& law : out.laws)
      for (const auto& e : law.coefficients) law_of[Index(e.id)] = law.law;
    for (std::size_t a = 0; a < N; ++a)
      for (std::size_t b = a + 1; b < N; ++b)
        if (law_of[a] != law_of[b] && cov(a, a) > 0 && cov(b, b) > 0)
          out.cross_covariance.push_back({static_cast<Coef>(a), static_cast<Coef>(b), cov(a, b)});
  }
  return out;
}

}  // namespace impactfit::fit
