#include "impactfit/fit/decay_law_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "impactfit/core/error.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/fit/student_t.h"
#include "clustered_covariance.h"
#include "peak_measure.h"

namespace impactfit::fit {
namespace {

using internal::SplitPeak;
using internal::WindowMeans;

constexpr std::array<Coef, 6> kDecay = {Coef::kC1Amp,   Coef::kA3Slope, Coef::kA3Intercept,
                                        Coef::kC2Slope, Coef::kA4Slope, Coef::kA4Intercept};
constexpr int kP = 6;
// Samples kept after the impact phase (the slow decay and the rest), per
// case: the curve there is smooth on this scale.
constexpr std::size_t kSamplesAfterImpact = 600;

// One case, its samples reduced to what the fit needs.
struct CurveCase {
  std::string id;
  ImpactCase impact;
  MaterialConstants material;
  ContactHeightShape shape = ContactHeightShape::kExponential;  // the staged set's Eq. 17 form
  double force_scale_kN_per_m = 1;  // 1/2 rho g h0^2, kN/m
  std::vector<double> t_s, f_star, weight;  // kept samples; weight = w_k sqrt(dt/t_k)/F_k
  std::size_t full = 0;             // the first `full` samples are consecutive, at full rate
  double window_s = 0;              // peak averaging width
  double peak_star = 0;             // the record's peak (SplitPeak), f* units
  double peak_weight = 0;           // w_k lambda / F_k
};

struct CurveCost {
  const CurveCase* c;
  const std::array<double, kNumCoefficients>* held;

  template <typename T>
  bool operator()(T const* const* params, T* r) const {
    std::array<T, kNumCoefficients> coef;
    for (std::size_t k = 0; k < kNumCoefficients; ++k) coef[k] = T((*held)[k]);
    for (int k = 0; k < kP; ++k) coef[Index(kDecay[static_cast<std::size_t>(k)])] = params[0][k];
    LoadingTerms<T> terms;
    if (ComputeTerms(c->impact, coef.data(), c->material, c->shape, &terms) !=
        TermsStatus::kOk)
      return false;
    const std::size_t n = c->t_s.size();
    std::vector<T> model(n);
    for (std::size_t i = 0; i < n; ++i) {
      model[i] = ForceStar(c->t_s[i] / terms.period_s, terms);
      r[i] = c->weight[i] * (c->f_star[i] - model[i]);
    }
    r[n] = c->peak_weight * (SplitPeak(c->t_s, model.data(), c->full, c->window_s) - c->peak_star);
    return true;
  }
};

std::optional<CurveCase> MakeCase(const CaseFeatures& f, const CaseRecord& rec,
                                  const CoefficientSet& staged, double peak_weight) {
  if (rec.t_s.size() < 8 || rec.t_s.size() != rec.f_kN_per_m.size()) return std::nullopt;
  CurveCase c;
  c.id = f.id;
  c.impact = f.impact;
  c.material = staged.material;
  c.shape = staged.contact_height_shape;  // kTBarZero at alpha0 = 90 for tbar: no curve case
  if (std::isfinite(f.u_m_m_per_s) && f.u_m_m_per_s > 0) c.material.SetCaseUm(f.u_m_m_per_s);
  LoadingTerms<double> terms;
  if (ComputeTerms(c.impact, staged.values.data(), c.material, c.shape, &terms) !=
      TermsStatus::kOk)
    return std::nullopt;
  c.force_scale_kN_per_m = c.impact.ForceScale_N_per_m() / 1000.0;
  const std::size_t n = rec.t_s.size();
  const double duration = rec.t_s.back() - rec.t_s.front();
  if (!(duration > 0)) return std::nullopt;
  const double dt = duration / static_cast<double>(n - 1);
  c.window_s = internal::PeakWindow_s(c.impact.h0_m, c.material.UmAt(c.impact.n0), dt);
  std::vector<double> fs(n);
  for (std::size_t i = 0; i < n; ++i) fs[i] = rec.f_kN_per_m[i] / c.force_scale_kN_per_m;
  const internal::WindowPeak rec_peak = internal::LargestWindowMean(rec.t_s, fs.data(), n, c.window_s);
  const double peak = rec_peak.value;
  if (!(peak > 0)) return std::nullopt;
  // All samples over the impact, every s-th after it.
  const double t_full =
      internal::ImpactPhaseEnd_s(c.impact.TBar_s(), terms.period_s, rec_peak.t_s, c.window_s);
  std::size_t full = 0;
  while (full < n && rec.t_s[full] <= t_full) ++full;
  const std::size_t rest = n - full;
  const std::size_t stride =
      std::max<std::size_t>(1, (rest + kSamplesAfterImpact - 1) /
                                   kSamplesAfterImpact);
  const double scale = f.weight / peak;
  for (std::size_t i = 0; i < n; i += (i < full ? 1 : stride)) {
    const double span = (i < full ? 1.0 : static_cast<double>(std::min(stride, n - i))) * dt;
    c.t_s.push_back(rec.t_s[i]);
    c.f_star.push_back(fs[i]);
    c.weight.push_back(scale * std::sqrt(span / duration));
  }
  c.full = full;
  c.peak_star = SplitPeak(c.t_s, c.f_star.data(), full, c.window_s);
  c.peak_weight = scale * peak_weight;
  return c;
}

}  // namespace

void FitDecayLawsToCurves(const std::vector<CaseFeatures>& cases,
                          const std::vector<CaseRecord>& records, const CoefficientSet& start,
                          const LawFitOptions& options, FitChainResult* fit) {
  if (cases.size() != records.size())
    throw InputError("decay laws: " + std::to_string(cases.size()) + " cases but " +
                     std::to_string(records.size()) + " records");
  {
    Violations v;
    v.Append(options.Validate());
    v.ThrowIfAny();
  }
  LawFitResult* laws[2] = {nullptr, nullptr};
  for (auto& l : fit->laws) {
    if (l.law == "c1") laws[0] = &l;
    if (l.law == "c2") laws[1] = &l;
  }
  if (!laws[0] || !laws[1]) return;  // not requested
  const CoefficientSet staged = FittedCoefficientSet(*fit, start, cases, "staged");

  std::vector<CurveCase> used;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (!options.include_outside &&
        CheckValidity(cases[i].impact, start.domain).AnyFail())
      continue;
    if (!(cases[i].weight > 0)) continue;
    if (auto c = MakeCase(cases[i], records[i], staged, options.decay_peak_weight)) used.push_back(std::move(*c));
  }

  const int K = static_cast<int>(used.size());
  if (K <= kP + 1) return;  // too few curves: the feature-based laws stay

  std::array<double, kNumCoefficients> held = staged.values;
  std::array<double, kP> x{};
  for (int k = 0; k < kP; ++k) x[static_cast<std::size_t>(k)] = held[Index(kDecay[static_cast<std::size_t>(k)])];

  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<ceres::CostFunction*> costs;
  for (const auto& c : used) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<CurveCost, kP>(new CurveCost{&c, &held});
    cost->AddParameterBlock(kP);
    cost->SetNumResiduals(static_cast<int>(c.t_s.size() + 1));
    problem.AddResidualBlock(cost, nullptr, x.data());
    costs.push_back(cost);
  }
  // A start at which some case has no decay (c1 or c2 <= 0): the published
  // decay laws instead.
  {
    double cost = 0;
    if (!problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr) ||
        !std::isfinite(cost))
      for (int k = 0; k < kP; ++k) x[static_cast<std::size_t>(k)] = start[kDecay[static_cast<std::size_t>(k)]];
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = std::max(options.max_num_iterations, 200);
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  const bool converged = summary.termination_type == ceres::CONVERGENCE;

  std::string reason;
  Eigen::MatrixXd cov;
  if (!converged) {
    reason = "the fit of the decay laws to the curves did not converge (" +
             std::string(ceres::TerminationTypeToString(summary.termination_type)) + "): " +
             summary.message;
  } else {
    const internal::ClusteredCovariance cc = internal::CaseClusteredCovariance(
        costs, x.data(), kP, {0, 1, 2, 3, 4, 5}, options.min_reciprocal_condition_number);
    if (cc.status == internal::ClusteredStatus::kNotEvaluated)
      reason = "the decay laws' Jacobian could not be evaluated at the optimum";
    else if (cc.status != internal::ClusteredStatus::kOk)
      reason = "rank-deficient Jacobian: the curves do not identify the six decay coefficients";
    else
      cov = cc.cov;
  }

  fit->cross_covariance.erase(
      std::remove_if(fit->cross_covariance.begin(), fit->cross_covariance.end(),
                     [](const FitChainResult::CrossCovariance& e) {
                       return std::find(kDecay.begin(), kDecay.end(), e.a) != kDecay.end();
                     }),
      fit->cross_covariance.end());
  if (reason.empty())
    for (int a = 0; a < 3; ++a)
      for (int b = 3; b < kP; ++b)
        fit->cross_covariance.push_back({kDecay[static_cast<std::size_t>(a)],
                                         kDecay[static_cast<std::size_t>(b)], cov(a, b)});
  const double t975 = StudentTQuantile(0.975, K - kP);
  for (int l = 0; l < 2; ++l) {
    LawFitResult& law = *laws[l];
    law.cases_used.clear();
    for (const auto& c : used) law.cases_used.push_back(c.id);
    law.excluded.clear();
    law.converged = converged;
    law.termination = ceres::TerminationTypeToString(summary.termination_type);
    law.message = summary.message;
    law.iterations = static_cast<int>(summary.iterations.size());
    law.ssr = 2.0 * summary.final_cost;
    law.dof = K - kP;
    law.sigma = std::sqrt(law.ssr / K);
    law.whitened = false;
    law.note = "fitted to the force curves of " + std::to_string(K) +
               " cases with every other term from its law (c1 and c2 jointly; "
               "case-clustered covariance)";
    law.correlation.assign(3, std::vector<double>(3, std::numeric_limits<double>::quiet_NaN()));
    for (int a = 0; a < 3; ++a) {
      const int ia = 3 * l + a;
      CoefficientEstimate& e = law.coefficients[static_cast<std::size_t>(a)];
      e.cases = K;
      e.termination = law.termination;
      e.bootstrap_ci95.reset();
      if (!reason.empty()) {
        e.status = converged ? EstimateStatus::kNotIdentifiable : EstimateStatus::kNotConverged;
        e.reason = reason;
        e.value.reset();
        e.std_error.reset();
        e.ci95.reset();
        continue;
      }
      const double v = x[static_cast<std::size_t>(ia)];
      const double se = std::sqrt(std::max(cov(ia, ia), 0.0));
      e.status = EstimateStatus::kFitted;
      e.reason.clear();
      e.value = v;
      e.std_error = se;
      e.ci95 = std::make_pair(v - t975 * se, v + t975 * se);
      for (int b = 0; b < 3; ++b) {
        const int ib = 3 * l + b;
        const double d = std::sqrt(cov(ia, ia) * cov(ib, ib));
        law.correlation[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] =
            d > 0 ? cov(ia, ib) / d : std::numeric_limits<double>::quiet_NaN();
      }
    }
    for (const auto& e : law.coefficients) {
      CoefficientEstimate& out = fit->coefficients[Index(e.id)];
      const double published = out.published;
      out = e;
      out.published = published;
    }
  }
}

FitChainResult FitLawsToRecords(const std::vector<CaseFeatures>& cases,
                                const std::vector<CaseRecord>& records,
                                const CoefficientSet& start, const LawFitOptions& options) {
  FitChainResult fit = FitLaws(cases, start, options);
  if (options.decay_laws_from_curves) FitDecayLawsToCurves(cases, records, start, options, &fit);
  return fit;
}

}  // namespace impactfit::fit
