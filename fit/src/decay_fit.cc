// The per-case Eq. 7 fit of c1 and c2 (decay_fit.h). Includes Ceres.
#include "impactfit/core/format.h"
#include "impactfit/fit/decay_fit.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include <Eigen/Dense>

#include "impactfit/core/error.h"
#include "impactfit/fit/features_extract.h"
#include "impactfit/fit/law_residuals.h"

namespace impactfit::fit {
namespace {

bool FinitePositive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

Violations MeasuredCaseTerms::Validate() const {
  Violations v;
  if (!FinitePositive(period_s)) v.Add("period_s = " + FormatNumber(period_s, 6) + "; must be finite and > 0");
  if (!(std::isfinite(t_p_s) && t_p_s >= 0)) v.Add("t_p_s = " + FormatNumber(t_p_s, 6) + "; must be finite and >= 0");
  if (!FinitePositive(h_res_star))
    v.Add("h_res_star = " + FormatNumber(h_res_star, 6) + "; must be finite and > 0");
  if (!(std::isfinite(b) && b >= 0)) v.Add("b = " + FormatNumber(b, 6) + "; must be finite and >= 0");
  if (!(std::isfinite(f_res_kN_per_m) && f_res_kN_per_m >= 0))
    v.Add("f_res_kN_per_m = " + FormatNumber(f_res_kN_per_m, 6) + "; must be finite and >= 0");
  if (!FinitePositive(u_m_m_per_s))
    v.Add("u_m_m_per_s = " + FormatNumber(u_m_m_per_s, 6) + "; must be finite and > 0");
  return v;
}

Violations DecayFitOptions::Validate() const {
  Violations v;
  if (!FinitePositive(min_c)) v.Add("min_c = " + FormatNumber(min_c, 6) + "; must be finite and > 0");
  if (!(std::isfinite(c1_start) && c1_start > min_c))
    v.Add("c1_start = " + FormatNumber(c1_start, 6) + "; must be finite and > min_c = " + FormatNumber(min_c, 6));
  if (!(std::isfinite(c2_start) && c2_start > min_c))
    v.Add("c2_start = " + FormatNumber(c2_start, 6) + "; must be finite and > min_c = " + FormatNumber(min_c, 6));
  if (max_num_iterations < 1)
    v.Add("max_num_iterations = " + std::to_string(max_num_iterations) + "; must be >= 1");
  if (!FinitePositive(function_tolerance))
    v.Add("function_tolerance = " + FormatNumber(function_tolerance, 6) + "; must be finite and > 0");
  if (!FinitePositive(gradient_tolerance))
    v.Add("gradient_tolerance = " + FormatNumber(gradient_tolerance, 6) + "; must be finite and > 0");
  if (!FinitePositive(parameter_tolerance))
    v.Add("parameter_tolerance = " + FormatNumber(parameter_tolerance, 6) + "; must be finite and > 0");
  return v;
}

LoadingTerms<double> BuildMeasuredTerms(const ImpactCase& impact, const MeasuredCaseTerms& m) {
  Violations v;
  v.Append(impact.Validate());
  v.Append(m.Validate());
  v.ThrowIfAny();
  LoadingTerms<double> t;
  t.shape = m.shape;
  t.fr0 = impact.Froude();
  t.fr_um = m.u_m_m_per_s / std::sqrt(impact.g_m_per_s2 * impact.h0_m);
  t.psi0 = 0;  // not used by Eq. 7 once t_p* is measured
  t.period_s = m.period_s;
  t.u_r_m_per_s = 2.0 * impact.h0_m / m.period_s;
  t.t_bar_star = impact.TBar_s() / m.period_s;
  t.t_p_star = m.t_p_s / m.period_s;
  t.c_n = t.t_bar_star > 0 ? t.t_p_star / t.t_bar_star : 0.0;
  t.h_res_star = m.h_res_star;
  t.h_res_star_sq = m.h_res_star * m.h_res_star;
  t.f_res_star = m.f_res_kN_per_m * 1000.0 / impact.ForceScale_N_per_m();
  t.k_res_star = t.f_res_star / t.h_res_star_sq;
  t.b = m.b;
  t.inertial_prefactor = 1.0 / (1.0 - impact.n0) * t.fr0 * t.fr_um;
  return t;
}

DecayFitResult FitDecayCoefficients(const std::vector<double>& t_s,
                                    const std::vector<double>& f_kN_per_m, const ImpactCase& impact,
                                    const LoadingTerms<double>& terms,
                                    const DecayFitOptions& options) {
  Violations v;
  v.Append(options.Validate());
  v.Append(impact.Validate());
  if (t_s.size() != f_kN_per_m.size())
    v.Add("t_s has " + std::to_string(t_s.size()) + " samples, f_kN_per_m " +
          std::to_string(f_kN_per_m.size()) + "; must be equal");
  if (t_s.size() < 3) v.Add("samples = " + std::to_string(t_s.size()) + "; must be >= 3");
  if (!(std::isfinite(terms.period_s) && terms.period_s > 0))
    v.Add("terms.period_s = " + FormatNumber(terms.period_s, 6) + "; must be finite and > 0");
  for (std::size_t i = 0; i < t_s.size() && i < f_kN_per_m.size(); ++i) {
    if (!std::isfinite(t_s[i]) || t_s[i] < 0 || (i > 0 && !(t_s[i] > t_s[i - 1]))) {
      v.Add("t_s[" + std::to_string(i) + "] = " + FormatNumber(t_s[i], 6) + "; must be finite, >= 0, increasing");
      break;
    }
    if (!std::isfinite(f_kN_per_m[i])) {
      v.Add("f_kN_per_m[" + std::to_string(i) + "] = " + FormatNumber(f_kN_per_m[i], 6) + "; must be finite");
      break;
    }
  }
  v.ThrowIfAny();

  const double scale_kN_per_m = impact.ForceScale_N_per_m() / 1000.0;
  DecayFitResult out;
  out.samples = static_cast<int>(t_s.size());
  double p[2] = {options.c1_start, options.c2_start};
  std::vector<double> t_star(t_s.size()), f_star(t_s.size());
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    t_star[i] = t_s[i] / terms.period_s;
    f_star[i] = f_kN_per_m[i] / scale_kN_per_m;
  }
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DecayCurveCost, ceres::DYNAMIC, 2>(
                               new DecayCurveCost{&t_star, &f_star, 1.0, &terms},
                               static_cast<int>(t_s.size())),
                           nullptr, p);
  problem.SetParameterLowerBound(p, 0, options.min_c);
  problem.SetParameterLowerBound(p, 1, options.min_c);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  so.max_num_iterations = options.max_num_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.termination = ceres::TerminationTypeToString(summary.termination_type);
  out.message = summary.message;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.c1 = p[0];
  out.c2 = p[1];
  const double ssr = 2.0 * summary.final_cost;
  out.rms_residual_star = std::sqrt(ssr / static_cast<double>(t_s.size()));
  if (!out.converged) return out;

  // Rank check (as in the law fits) before ceres::Covariance, which would log.
  ceres::CRSMatrix crs;
  double cost = 0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &crs);
  double jtj[3] = {0, 0, 0};  // (00, 01, 11)
  for (int r = 0; r < crs.num_rows; ++r) {
    double row[2] = {0, 0};
    for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k)
      row[crs.cols[static_cast<std::size_t>(k)]] = crs.values[static_cast<std::size_t>(k)];
    jtj[0] += row[0] * row[0];
    jtj[1] += row[0] * row[1];
    jtj[2] += row[1] * row[1];
  }
  const double tr = jtj[0] + jtj[2], det = jtj[0] * jtj[2] - jtj[1] * jtj[1];
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  const double lmax = 0.5 * tr + disc, lmin = 0.5 * tr - disc;
  if (!(lmax > 0) || !(lmin / lmax >= 1e-14)) {
    out.covariance_error = "rank-deficient Jacobian: c1 and c2 are not identifiable from this curve";
    return out;
  }
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  const std::vector<std::pair<const double*, const double*>> blocks = {{p, p}};
  if (!cov.Compute(blocks, &problem)) {
    out.covariance_error = "rank-deficient Jacobian (ceres::Covariance failed)";
    return out;
  }
  double c[4];
  cov.GetCovarianceBlock(p, p, c);
  const double s2 = ssr / static_cast<double>(t_s.size() - 2);
  out.c1_std_error = std::sqrt(s2 * c[0]);
  out.c2_std_error = std::sqrt(s2 * c[3]);
  out.correlation = c[1] / std::sqrt(c[0] * c[3]);
  out.covariance_ok = true;
  return out;
}


// ---- The per-case model fit ------------------------------------------------

namespace {

// Eq. 7 over the whole record with T, t_p*, c1, c2 free (decay_fit.h).
struct CaseModelCost {
  const std::vector<double>* t_s = nullptr;
  const std::vector<double>* f_star = nullptr;
  const LoadingTerms<double>* held = nullptr;  // f_res*, h_res*, prefactor, shape
  double h0_m = 0, t_bar_s = 0, beta_per_s = 0;

  template <typename T>
  bool operator()(const T* period, const T* phase, const T* c, T* residual) const {
    if (!(period[0] > 0.0) || !(c[0] > 0.0) || !(c[1] > 0.0)) return false;
    LoadingTerms<T> q;
    q.fr0 = held->fr0;
    q.fr_um = held->fr_um;
    q.psi0 = held->psi0;
    q.period_s = period[0];
    q.u_r_m_per_s = 2.0 * h0_m / period[0];
    q.t_bar_star = t_bar_s / period[0];
    q.t_p_star = phase[0];
    q.c_n = T(0.0);
    q.h_res_star = T(held->h_res_star);
    q.h_res_star_sq = T(held->h_res_star_sq);
    q.k_res_star = T(held->k_res_star);
    q.f_res_star = T(held->f_res_star);
    q.b = beta_per_s * period[0];
    q.c1 = c[0];
    q.c2 = c[1];
    q.inertial_prefactor = held->inertial_prefactor;
    q.shape = held->shape;
    for (std::size_t i = 0; i < t_s->size(); ++i)
      residual[i] = (*f_star)[i] - ForceStar((*t_s)[i] / period[0], q);
    return true;
  }
};

}  // namespace

Violations CaseModelFitOptions::Validate() const {
  Violations v;
  if (!(FinitePositive(min_c1) && max_c1 > min_c1 && std::isfinite(max_c1)))
    v.Add("c1 bounds = [" + FormatNumber(min_c1, 6) + ", " + FormatNumber(max_c1, 6) + "]; must be finite, 0 < min < max");
  if (!(FinitePositive(min_c2) && max_c2 > min_c2 && std::isfinite(max_c2)))
    v.Add("c2 bounds = [" + FormatNumber(min_c2, 6) + ", " + FormatNumber(max_c2, 6) + "]; must be finite, 0 < min < max");
  if (phase_starts < 1 || phase_starts > 64)
    v.Add("phase_starts = " + std::to_string(phase_starts) + "; must be in [1, 64]");
  if (max_num_iterations < 1)
    v.Add("max_num_iterations = " + std::to_string(max_num_iterations) + "; must be >= 1");
  return v;
}

CaseModelFitResult FitCaseModel(const std::vector<double>& t_s,
                                const std::vector<double>& f_kN_per_m,
                                const CaseModelInputs& in, const CaseModelStart& start,
                                const CaseModelFitOptions& options) {
  Violations v;
  v.Append(options.Validate());
  v.Append(in.impact.Validate());
  if (!FinitePositive(in.u_m_m_per_s)) v.Add("u_m = " + FormatNumber(in.u_m_m_per_s, 6) + "; must be finite and > 0");
  if (!(std::isfinite(in.f_res_kN_per_m) && in.f_res_kN_per_m >= 0))
    v.Add("f_res = " + FormatNumber(in.f_res_kN_per_m, 6) + " kN/m; must be finite and >= 0");
  if (!FinitePositive(in.h_res_star)) v.Add("h_res* = " + FormatNumber(in.h_res_star, 6) + "; must be finite and > 0");
  if (!(std::isfinite(in.beta_per_s) && in.beta_per_s >= 0))
    v.Add("beta = " + FormatNumber(in.beta_per_s, 6) + " 1/s; must be finite and >= 0");
  if (!FinitePositive(start.period_s)) v.Add("start T = " + FormatNumber(start.period_s, 6) + " s; must be finite and > 0");
  if (t_s.size() != f_kN_per_m.size() || t_s.size() < 8)
    v.Add("samples = " + std::to_string(t_s.size()) + " / " + std::to_string(f_kN_per_m.size()) +
          "; must be equal and >= 8");
  v.ThrowIfAny();

  MeasuredCaseTerms m;
  m.period_s = start.period_s;
  m.t_p_s = 0;
  m.h_res_star = in.h_res_star;
  m.b = 0;
  m.f_res_kN_per_m = in.f_res_kN_per_m;
  m.u_m_m_per_s = in.u_m_m_per_s;
  m.shape = in.shape;
  const LoadingTerms<double> held = BuildMeasuredTerms(in.impact, m);
  const double scale_kN_per_m = in.impact.ForceScale_N_per_m() / 1000.0;
  std::vector<double> f_star(f_kN_per_m.size());
  for (std::size_t i = 0; i < f_star.size(); ++i) f_star[i] = f_kN_per_m[i] / scale_kN_per_m;
  const bool phase_free = in.impact.alpha0_deg < 90.0;
  const double t_bar = in.impact.TBar_s();

  CaseModelFitResult best;
  best.samples = static_cast<int>(t_s.size());
  best.phase_fitted = phase_free;
  double best_cost = std::numeric_limits<double>::infinity();
  const int starts = phase_free ? options.phase_starts : 1;
  const double c1_0 = std::clamp(start.c1, options.min_c1 * 1.01, options.max_c1 * 0.99);
  const double c2_0 = std::clamp(start.c2, options.min_c2 * 1.01, options.max_c2 * 0.99);
  struct Solved {
    double period, phase, c[2];
    ceres::Solver::Summary summary;
  };
  std::optional<Solved> winner;
  for (int k = 0; k < starts; ++k) {
    Solved s{start.period_s, phase_free ? static_cast<double>(k) / starts : 0.0, {c1_0, c2_0}, {}};
    ceres::Problem problem;
    auto* cost = new ceres::AutoDiffCostFunction<CaseModelCost, ceres::DYNAMIC, 1, 1, 2>(
        new CaseModelCost{&t_s, &f_star, &held, in.impact.h0_m, t_bar, in.beta_per_s},
        static_cast<int>(t_s.size()));
    problem.AddResidualBlock(cost, nullptr, &s.period, &s.phase, s.c);
    problem.SetParameterLowerBound(&s.period, 0, start.period_s / 3.0);
    problem.SetParameterUpperBound(&s.period, 0, start.period_s * 3.0);
    problem.SetParameterLowerBound(s.c, 0, options.min_c1);
    problem.SetParameterUpperBound(s.c, 0, options.max_c1);
    problem.SetParameterLowerBound(s.c, 1, options.min_c2);
    problem.SetParameterUpperBound(s.c, 1, options.max_c2);
    if (!phase_free) problem.SetParameterBlockConstant(&s.phase);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.num_threads = 1;
    so.max_num_iterations = options.max_num_iterations;
    so.function_tolerance = 1e-14;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-12;
    ceres::Solve(so, &problem, &s.summary);
    if (!std::isfinite(s.summary.final_cost)) continue;
    if (s.summary.final_cost < best_cost) {
      best_cost = s.summary.final_cost;
      winner = s;
    }
  }
  if (!winner) {
    best.termination = "FAILURE";
    best.message = "no start of the Eq. 7 model fit could be evaluated";
    return best;
  }
  const Solved& w = *winner;
  best.termination = ceres::TerminationTypeToString(w.summary.termination_type);
  best.message = w.summary.message;
  best.converged = w.summary.termination_type == ceres::CONVERGENCE;
  best.period_s = w.period;
  best.phase = phase_free ? w.phase - std::floor(w.phase) : 0.0;
  best.c1 = w.c[0];
  best.c2 = w.c[1];
  const auto near = [](double x, double bound) { return std::abs(x - bound) <= 1e-6 * std::abs(bound); };
  best.at_bound = near(w.c[0], options.min_c1) || near(w.c[0], options.max_c1) ||
                  near(w.c[1], options.min_c2) || near(w.c[1], options.max_c2) ||
                  near(w.period, start.period_s / 3.0) || near(w.period, start.period_s * 3.0);
  if (!best.converged) return best;

  // Covariance: Jacobian at the optimum, J^T J inverted in Eigen.
  const int np = phase_free ? 4 : 3;
  std::vector<double> res(t_s.size());
  Eigen::MatrixXd jac(static_cast<Eigen::Index>(t_s.size()), np);
  {
    CaseModelCost c{&t_s, &f_star, &held, in.impact.h0_m, t_bar, in.beta_per_s};
    using Jet = ceres::Jet<double, 4>;
    const Jet period(w.period, 0), phase(best.phase, 1), c1(w.c[0], 2), c2(w.c[1], 3);
    const Jet cc[2] = {c1, c2};
    std::vector<Jet> r(t_s.size());
    c(&period, &phase, cc, r.data());
    for (std::size_t i = 0; i < r.size(); ++i) {
      res[i] = r[i].a;
      const auto row = static_cast<Eigen::Index>(i);
      jac(row, 0) = r[i].v[0];
      if (phase_free) {
        jac(row, 1) = r[i].v[1];
        jac(row, 2) = r[i].v[2];
        jac(row, 3) = r[i].v[3];
      } else {
        jac(row, 1) = r[i].v[2];
        jac(row, 2) = r[i].v[3];
      }
    }
  }
  double ssr = 0;
  for (double x : res) ssr += x * x;
  best.rms_residual_star = std::sqrt(ssr / static_cast<double>(res.size()));
  best.tau_int = IntegratedAutocorrelationTime(res);
  const Eigen::MatrixXd jtj = jac.transpose() * jac;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jtj);
  const double lmax = eig.eigenvalues().maxCoeff(), lmin = eig.eigenvalues().minCoeff();
  if (!(lmax > 0) || !(lmin / lmax >= 1e-14)) {
    best.covariance_error = "rank-deficient Jacobian: the terms are not identifiable from this curve";
    return best;
  }
  const double s2 = ssr / static_cast<double>(static_cast<int>(res.size()) - np) * best.tau_int;
  const Eigen::MatrixXd cov = jtj.inverse() * s2;
  best.period_se = std::sqrt(cov(0, 0));
  if (phase_free) {
    best.phase_se = std::sqrt(cov(1, 1));
    best.c1_se = std::sqrt(cov(2, 2));
    best.c2_se = std::sqrt(cov(3, 3));
  } else {
    best.c1_se = std::sqrt(cov(1, 1));
    best.c2_se = std::sqrt(cov(2, 2));
  }
  best.covariance_ok = true;
  return best;
}

}  // namespace impactfit::fit
