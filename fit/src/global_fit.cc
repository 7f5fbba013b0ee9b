#include "impactfit/fit/global_fit.h"

#include <ceres/ceres.h>

#include <cmath>
#include <cstdio>

#include "impactfit/core/error.h"

namespace impactfit::fit {
namespace {

constexpr int kStride = 4;  // residuals evaluated per dynamic-autodiff pass

struct CaseCost {
  const GlobalFitCase* c;
  MaterialConstants material;
  double force_scale_kN_per_m;
  double wf, wh;  // per-residual weights

  template <typename T>
  bool operator()(T const* const* params, T* residuals) const {
    const T* coef = params[0];
    LoadingTerms<T> terms;
    if (ComputeTerms(c->impact, coef, material, ContactHeightShape::kExponential, &terms) !=
        TermsStatus::kOk)
      return false;
    const std::size_t n = c->t_s.size();
    for (std::size_t i = 0; i < n; ++i) {
      const T ts = c->t_s[i] / terms.period_s;
      residuals[i] = wf * (c->f_kN_per_m[i] / force_scale_kN_per_m - ForceStar(ts, terms));
    }
    for (std::size_t i = 0; i < c->h_m.size(); ++i) {
      const T ts = c->t_s[i] / terms.period_s;
      residuals[n + i] = wh * (c->h_m[i] / c->impact.h0_m - ContactHeightStar(ts, terms));
    }
    return true;
  }
};

double RmsNrmse(const std::vector<GlobalFitCase>& cases, const double* coef,
                const MaterialConstants& base) {
  double sum = 0;
  int n = 0;
  for (const auto& c : cases) {
    MaterialConstants m = base;
    m.SetCaseUm(c.u_m_m_per_s);
    LoadingTerms<double> terms;
    if (ComputeTerms(c.impact, coef, m, ContactHeightShape::kExponential, &terms) != TermsStatus::kOk)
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

std::vector<std::string> GlobalFitOptions::Validate() const {
  std::vector<std::string> v;
  if (max_num_iterations < 1)
    v.push_back("max_num_iterations = " + std::to_string(max_num_iterations) + "; must be >= 1");
  if (!(function_tolerance > 0))
    v.push_back("function_tolerance = " + std::to_string(function_tolerance) + "; must be > 0");
  return v;
}

GlobalFitResult FitGlobal(const std::vector<GlobalFitCase>& cases, const CoefficientSet& start,
                          const GlobalFitOptions& options) {
  Violations v;
  for (auto& m : options.Validate()) v.Add(std::move(m));
  if (cases.empty()) v.Add("global fit: no cases");
  for (const auto& c : cases) {
    if (c.t_s.size() < 3 || c.t_s.size() != c.f_kN_per_m.size())
      v.Add("case " + c.id + ": needs >= 3 samples with as many forces as times");
    if (!c.h_m.empty() && c.h_m.size() != c.t_s.size())
      v.Add("case " + c.id + ": contact height has " + std::to_string(c.h_m.size()) +
            " samples, time " + std::to_string(c.t_s.size()));
    if (!(c.u_m_m_per_s > 0)) v.Add("case " + c.id + ": u_m must be > 0");
    for (auto& m : c.impact.Validate()) v.Add("case " + c.id + ": " + m);
  }
  v.ThrowIfAny();

  GlobalFitResult out;
  std::array<double, kNumCoefficients> x = start.values;
  out.rms_nrmse_start = RmsNrmse(cases, x.data(), start.material);
  ceres::Problem problem;
  std::vector<CaseCost*> keep;
  for (const auto& c : cases) {
    MaterialConstants m = start.material;
    m.SetCaseUm(c.u_m_m_per_s);
    const double wf = c.weight / std::sqrt(static_cast<double>(c.t_s.size()));
    const double wh = c.h_m.empty() ? 0.0 : c.weight / std::sqrt(static_cast<double>(c.h_m.size()));
    auto* cost = new ceres::DynamicAutoDiffCostFunction<CaseCost, kStride>(
        new CaseCost{&c, m, c.impact.ForceScale_N_per_m() / 1000.0, wf, wh});
    cost->AddParameterBlock(static_cast<int>(kNumCoefficients));
    cost->SetNumResiduals(static_cast<int>(c.t_s.size() + c.h_m.size()));
    problem.AddResidualBlock(cost, nullptr, x.data());
    out.residuals += static_cast<int>(c.t_s.size() + c.h_m.size());
  }
  out.cases = static_cast<int>(cases.size());
  ceres::Solver::Options so;
  so.max_num_iterations = options.max_num_iterations;
  so.function_tolerance = options.function_tolerance;
  so.linear_solver_type = ceres::DENSE_QR;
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
  out.rms_nrmse_final = RmsNrmse(cases, x.data(), start.material);
  if (options.compute_covariance && out.converged) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.min_reciprocal_condition_number = 1e-14;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
    const int dof = out.residuals - static_cast<int>(kNumCoefficients);
    if (dof <= 0) {
      out.covariance_error = "not identifiable: fewer residuals than coefficients";
    } else if (!cov.Compute(blocks, &problem)) {
      out.covariance_error =
          "not identifiable jointly: the Jacobian of the 18 coefficients is rank-deficient for "
          "these cases (e.g. without h(t), h_res* and k_res* trade off in f_res*)";
    } else {
      std::array<double, kNumCoefficients * kNumCoefficients> c{};
      cov.GetCovarianceBlock(x.data(), x.data(), c.data());
      const double sigma2 = 2.0 * summary.final_cost / dof;
      std::array<double, kNumCoefficients> se{};
      for (std::size_t k = 0; k < kNumCoefficients; ++k)
        se[k] = std::sqrt(std::max(0.0, c[k * kNumCoefficients + k] * sigma2));
      out.std_errors = se;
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

}  // namespace impactfit::fit
