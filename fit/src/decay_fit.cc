// The per-case Eq. 7 fit of c1 and c2 (decay_fit.h). Includes Ceres.
#include "impactfit/fit/decay_fit.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "impactfit/core/error.h"
#include "impactfit/fit/law_residuals.h"

namespace impactfit::fit {
namespace {

std::string Num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

bool FinitePositive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

std::vector<std::string> MeasuredCaseTerms::Validate() const {
  std::vector<std::string> v;
  if (!FinitePositive(period_s)) v.push_back("period_s = " + Num(period_s) + "; must be finite and > 0");
  if (!(std::isfinite(t_p_s) && t_p_s >= 0)) v.push_back("t_p_s = " + Num(t_p_s) + "; must be finite and >= 0");
  if (!FinitePositive(h_res_star))
    v.push_back("h_res_star = " + Num(h_res_star) + "; must be finite and > 0");
  if (!(std::isfinite(b) && b >= 0)) v.push_back("b = " + Num(b) + "; must be finite and >= 0");
  if (!(std::isfinite(f_res_kN_per_m) && f_res_kN_per_m >= 0))
    v.push_back("f_res_kN_per_m = " + Num(f_res_kN_per_m) + "; must be finite and >= 0");
  if (!FinitePositive(u_m_m_per_s))
    v.push_back("u_m_m_per_s = " + Num(u_m_m_per_s) + "; must be finite and > 0");
  return v;
}

std::vector<std::string> DecayFitOptions::Validate() const {
  std::vector<std::string> v;
  if (!FinitePositive(min_c)) v.push_back("min_c = " + Num(min_c) + "; must be finite and > 0");
  if (!(std::isfinite(c1_start) && c1_start > min_c))
    v.push_back("c1_start = " + Num(c1_start) + "; must be finite and > min_c = " + Num(min_c));
  if (!(std::isfinite(c2_start) && c2_start > min_c))
    v.push_back("c2_start = " + Num(c2_start) + "; must be finite and > min_c = " + Num(min_c));
  if (max_num_iterations < 1)
    v.push_back("max_num_iterations = " + std::to_string(max_num_iterations) + "; must be >= 1");
  if (!FinitePositive(function_tolerance))
    v.push_back("function_tolerance = " + Num(function_tolerance) + "; must be finite and > 0");
  if (!FinitePositive(gradient_tolerance))
    v.push_back("gradient_tolerance = " + Num(gradient_tolerance) + "; must be finite and > 0");
  if (!FinitePositive(parameter_tolerance))
    v.push_back("parameter_tolerance = " + Num(parameter_tolerance) + "; must be finite and > 0");
  return v;
}

LoadingTerms<double> BuildMeasuredTerms(const ImpactCase& impact, const MeasuredCaseTerms& m) {
  Violations v;
  for (auto& s : impact.Validate()) v.Add(s);
  for (auto& s : m.Validate()) v.Add(s);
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
  for (auto& s : options.Validate()) v.Add(s);
  for (auto& s : impact.Validate()) v.Add(s);
  if (t_s.size() != f_kN_per_m.size())
    v.Add("t_s has " + std::to_string(t_s.size()) + " samples, f_kN_per_m " +
          std::to_string(f_kN_per_m.size()) + "; must be equal");
  if (t_s.size() < 3) v.Add("samples = " + std::to_string(t_s.size()) + "; must be >= 3");
  if (!(std::isfinite(terms.period_s) && terms.period_s > 0))
    v.Add("terms.period_s = " + Num(terms.period_s) + "; must be finite and > 0");
  for (std::size_t i = 0; i < t_s.size() && i < f_kN_per_m.size(); ++i) {
    if (!std::isfinite(t_s[i]) || t_s[i] < 0 || (i > 0 && !(t_s[i] > t_s[i - 1]))) {
      v.Add("t_s[" + std::to_string(i) + "] = " + Num(t_s[i]) + "; must be finite, >= 0, increasing");
      break;
    }
    if (!std::isfinite(f_kN_per_m[i])) {
      v.Add("f_kN_per_m[" + std::to_string(i) + "] = " + Num(f_kN_per_m[i]) + "; must be finite");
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

}  // namespace impactfit::fit
