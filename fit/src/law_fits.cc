// The staged law fits (law_fits.h): problem building, solving, covariance and
// bootstrap. The only translation unit of the law fits that includes Ceres.
#include "impactfit/core/format.h"
#include "impactfit/fit/law_fits.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/manifold.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <sstream>

#include "impactfit/core/error.h"
#include "impactfit/fit/law_residuals.h"
#include "impactfit/fit/student_t.h"

namespace impactfit::fit {
namespace {

constexpr int kMaxParameters = 4;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Params = std::array<double, kMaxParameters>;

// One case selected for a law, before weighting.
struct SelectedCase {
  std::string id;
  LawObservation obs;    // factor not yet set
  double std_error = 0;  // NaN when the feature carries none
  double weight = 1;
};

// Everything a law's job needs beyond the generic machinery.
struct LawSetup {
  std::string law;
  int law_index = 0;
  std::vector<Coef> coefs;  // published parameterisation, Coef order
  int num_parameters = 0;
  std::vector<SelectedCase> cases;
  std::vector<ExcludedCase> excluded;
  std::string law_reason;  // non-empty: the whole law is not identifiable
  Params start{};          // internal parameterisation
  std::array<bool, kMaxParameters> held{};
  std::array<std::string, kMaxParameters> held_reason;
  std::array<std::optional<double>, kMaxParameters> lower, upper;
  // internal -> published values and d published / d internal (row-major);
  // identity when empty.
  std::function<void(const double*, double*, double*)> to_published;
  // Checks a bootstrap resample and sets its start (holding the full-sample
  // estimate on entry); false when the law is not identifiable in it.
  std::function<bool(const std::vector<LawObservation>&, Params*)> prepare_resample;
  std::string note;
  bool include_doubtful = false;  // doubtful features enter the fit (else excluded, listed)
};

struct SolveSettings {
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 1;
  int max_num_iterations = 100;
  double function_tolerance = 1e-12, gradient_tolerance = 1e-12, parameter_tolerance = 1e-12;
  double min_reciprocal_condition_number = 1e-14;
};

struct SolveOutcome {
  bool converged = false;
  std::string termination, message;
  int iterations = 0;
  Params p{};
  double ssr = 0;
  bool covariance_ok = false;
  std::string covariance_error;
  std::vector<double> covariance;  // P x P row-major, unscaled (J^T J)^-1
};

ceres::LossFunction* MakeLoss(const SolveSettings& s) {
  switch (s.loss) {
    case RobustLoss::kNone:
      return nullptr;
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(s.loss_scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(s.loss_scale);
  }
  return nullptr;
}

template <typename Model>
SolveOutcome Solve(const std::vector<LawObservation>& obs, const Model& model, const Params& start,
                   const LawSetup& setup, const SolveSettings& s, bool want_covariance) {
  constexpr int P = Model::kNumParameters;
  SolveOutcome out;
  out.p = start;
  double* x = out.p.data();
  ceres::Problem problem;
  ceres::LossFunction* loss = MakeLoss(s);  // shared by every block, owned by the problem
  for (const LawObservation& o : obs) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<LawResidual<Model>, 1, P>(new LawResidual<Model>{o, model}),
        loss, x);
  }
  std::vector<int> held;
  for (int i = 0; i < P; ++i)
    if (setup.held[static_cast<std::size_t>(i)]) held.push_back(i);
  if (!held.empty()) problem.SetManifold(x, new ceres::SubsetManifold(P, held));
  for (int i = 0; i < P; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (setup.held[k]) continue;
    if (setup.lower[k]) problem.SetParameterLowerBound(x, i, *setup.lower[k]);
    if (setup.upper[k]) problem.SetParameterUpperBound(x, i, *setup.upper[k]);
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  so.max_num_iterations = s.max_num_iterations;
  so.function_tolerance = s.function_tolerance;
  so.gradient_tolerance = s.gradient_tolerance;
  so.parameter_tolerance = s.parameter_tolerance;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.termination = ceres::TerminationTypeToString(summary.termination_type);
  out.message = summary.message;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.converged = summary.termination_type == ceres::CONVERGENCE ||
                  summary.termination_type == ceres::USER_SUCCESS;
  out.ssr = 2.0 * summary.final_cost;
  if (!out.converged || !want_covariance) return out;

  // Rank check on the evaluated Jacobian (tangent space: held columns are
  // absent) with the criterion ceres::Covariance's DENSE_SVD applies, so that
  // a rank-deficient problem is reported here rather than logged by Ceres.
  ceres::CRSMatrix crs;
  double cost = 0;
  if (!problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &crs)) {
    out.covariance_error = "the Jacobian could not be evaluated at the optimum";
    return out;
  }
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1];
         ++k)
      jac(r, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac);
  const Eigen::VectorXd sv = svd.singularValues();
  const double ratio = sv.size() > 0 && sv(0) > 0 ? sv(sv.size() - 1) / sv(0) : 0.0;
  if (!(ratio >= std::sqrt(s.min_reciprocal_condition_number))) {
    out.covariance_error = "rank-deficient Jacobian (smallest/largest singular value = " +
                           FormatNumber(ratio, 3) + ")";
    return out;
  }
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.min_reciprocal_condition_number = s.min_reciprocal_condition_number;
  co.null_space_rank = 0;
  co.apply_loss_function = true;
  co.num_threads = 1;
  ceres::Covariance covariance(co);
  const std::vector<std::pair<const double*, const double*>> blocks = {{x, x}};
  if (!covariance.Compute(blocks, &problem)) {
    out.covariance_error = "rank-deficient Jacobian (ceres::Covariance failed)";
    return out;
  }
  out.covariance.assign(static_cast<std::size_t>(P * P), 0.0);
  covariance.GetCovarianceBlock(x, x, out.covariance.data());
  out.covariance_ok = true;
  return out;
}

// Percentile of sorted values (linear interpolation between order statistics).
double Percentile(const std::vector<double>& sorted, double p) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

std::size_t DistinctCount(const std::vector<LawObservation>& obs, double LawObservation::*field) {
  std::set<double> values;
  for (const auto& o : obs) values.insert(o.*field);
  return values.size();
}

CoefficientEstimate BlankEstimate(Coef id, const CoefficientSet& start) {
  const CoefficientInfo& info = CoefficientTable()[Index(id)];
  CoefficientEstimate e;
  e.id = id;
  e.name = std::string(info.name);
  e.law = std::string(info.law);
  e.equation = std::string(info.equation);
  e.unit = std::string(info.unit);
  e.published = start[id];
  return e;
}

std::vector<Coef> LawCoefficients(const std::string& law) {
  std::vector<Coef> out;
  for (const auto& info : CoefficientTable())
    if (info.law == law) out.push_back(info.id);
  return out;
}

SolveSettings SettingsFrom(const LawFitOptions& o) {
  SolveSettings s;
  s.loss = o.loss;
  s.loss_scale = o.loss_scale;
  s.max_num_iterations = o.max_num_iterations;
  s.function_tolerance = o.function_tolerance;
  s.gradient_tolerance = o.gradient_tolerance;
  s.parameter_tolerance = o.parameter_tolerance;
  s.min_reciprocal_condition_number = o.min_reciprocal_condition_number;
  return s;
}

// Applies whitening and weights: factor = sqrt(w)/s.
std::vector<LawObservation> Whiten(const std::vector<SelectedCase>& cases, bool whitened) {
  std::vector<LawObservation> obs;
  obs.reserve(cases.size());
  for (const auto& c : cases) {
    LawObservation o = c.obs;
    o.factor = std::sqrt(c.weight) / (whitened ? c.std_error : 1.0);
    obs.push_back(o);
  }
  return obs;
}

// The generic job: solve, covariance, intervals, bootstrap, result.
template <typename Model>
LawFitResult RunLaw(const LawSetup& setup, const Model& model, const LawFitOptions& options) {
  constexpr int P = Model::kNumParameters;
  const auto P_sz = static_cast<std::size_t>(P);
  LawFitResult r;
  r.law = setup.law;
  r.excluded = setup.excluded;
  r.bootstrap_resamples = options.bootstrap_resamples;
  r.note = setup.note;
  r.termination = "not run";
  for (const auto& c : setup.cases) r.cases_used.push_back(c.id);
  const int n = static_cast<int>(setup.cases.size());
  for (Coef id : setup.coefs) {
    CoefficientEstimate e;
    const CoefficientInfo& info = CoefficientTable()[Index(id)];
    e.id = id;
    e.name = std::string(info.name);
    e.law = std::string(info.law);
    e.equation = std::string(info.equation);
    e.unit = std::string(info.unit);
    e.cases = n;
    r.coefficients.push_back(e);
  }
  int num_free = 0;
  for (std::size_t i = 0; i < P_sz; ++i)
    if (!setup.held[i]) ++num_free;

  auto all_not_identifiable = [&r](const std::string& reason) {
    for (auto& e : r.coefficients) {
      e.status = EstimateStatus::kNotIdentifiable;
      e.reason = reason;
      e.termination = r.termination;
    }
    r.message = reason;
    return r;
  };
  if (!setup.law_reason.empty()) return all_not_identifiable(setup.law_reason);
  if (num_free == 0) {
    all_not_identifiable(setup.held_reason[0]);
    for (std::size_t i = 0; i < P_sz; ++i) r.coefficients[i].reason = setup.held_reason[i];
    return r;
  }
  if (n <= num_free)
    return all_not_identifiable(std::to_string(n) + " usable cases for " + std::to_string(num_free) +
                                " coefficients (need more cases than coefficients)");

  bool whitened = true;
  for (const auto& c : setup.cases)
    if (!(std::isfinite(c.std_error) && c.std_error > 0)) whitened = false;
  r.whitened = whitened;
  const std::vector<LawObservation> obs = Whiten(setup.cases, whitened);
  const SolveSettings settings = SettingsFrom(options);

  const SolveOutcome fit = Solve(obs, model, setup.start, setup, settings, true);
  r.converged = fit.converged;
  r.termination = fit.termination;
  r.message = fit.message;
  r.iterations = fit.iterations;
  r.ssr = fit.ssr;
  r.dof = n - num_free;
  r.sigma = std::sqrt(fit.ssr / r.dof);

  // Published values and the Jacobian of the map.
  std::array<double, kMaxParameters> published{};
  std::array<double, kMaxParameters * kMaxParameters> jmap{};
  if (setup.to_published) {
    setup.to_published(fit.p.data(), published.data(), jmap.data());
  } else {
    for (std::size_t i = 0; i < P_sz; ++i) {
      published[i] = fit.p[i];
      jmap[i * P_sz + i] = 1.0;
    }
  }

  for (std::size_t i = 0; i < P_sz; ++i) {
    CoefficientEstimate& e = r.coefficients[i];
    e.termination = fit.termination;
    if (setup.held[i]) {
      e.status = EstimateStatus::kNotIdentifiable;
      e.reason = setup.held_reason[i];
    } else if (!fit.converged) {
      e.status = EstimateStatus::kNotConverged;
      e.reason = "fit did not converge (" + fit.termination + "): " + fit.message;
    } else if (!fit.covariance_ok) {
      e.status = EstimateStatus::kNotIdentifiable;
      e.reason = fit.covariance_error;
    } else {
      e.status = EstimateStatus::kFitted;
    }
  }
  if (!fit.converged || !fit.covariance_ok) return r;

  // Published covariance: sigma^2 J C J^T.
  const double s2 = fit.ssr / r.dof;
  std::vector<double> cov(P_sz * P_sz, 0.0);
  for (std::size_t a = 0; a < P_sz; ++a)
    for (std::size_t b = 0; b < P_sz; ++b) {
      double sum = 0;
      for (std::size_t k = 0; k < P_sz; ++k)
        for (std::size_t l = 0; l < P_sz; ++l)
          sum += jmap[a * P_sz + k] * fit.covariance[k * P_sz + l] * jmap[b * P_sz + l];
      cov[a * P_sz + b] = s2 * sum;
    }
  const double t975 = StudentTQuantile(0.975, r.dof);
  r.correlation.assign(P_sz, std::vector<double>(P_sz, kNaN));
  for (std::size_t i = 0; i < P_sz; ++i) {
    CoefficientEstimate& e = r.coefficients[i];
    if (e.status != EstimateStatus::kFitted) continue;
    const double se = std::sqrt(std::max(cov[i * P_sz + i], 0.0));
    e.value = published[i];
    e.std_error = se;
    e.ci95 = std::make_pair(published[i] - t975 * se, published[i] + t975 * se);
    for (std::size_t j = 0; j < P_sz; ++j) {
      if (r.coefficients[j].status != EstimateStatus::kFitted) continue;
      const double d = std::sqrt(cov[i * P_sz + i] * cov[j * P_sz + j]);
      r.correlation[i][j] = d > 0 ? cov[i * P_sz + j] / d : kNaN;
    }
  }

  // Case bootstrap.
  if (options.bootstrap_resamples > 0) {
    std::mt19937_64 rng(options.seed + static_cast<std::uint64_t>(setup.law_index));
    std::uniform_int_distribution<std::size_t> pick(0, obs.size() - 1);
    std::vector<std::vector<double>> samples(P_sz);
    std::vector<LawObservation> resample(obs.size());
    for (int b = 0; b < options.bootstrap_resamples; ++b) {
      for (auto& o : resample) o = obs[pick(rng)];
      Params start = fit.p;
      if (setup.prepare_resample && !setup.prepare_resample(resample, &start)) {
        ++r.bootstrap_failures;
        continue;
      }
      const SolveOutcome bs = Solve(resample, model, start, setup, settings, false);
      if (!bs.converged) {
        ++r.bootstrap_failures;
        continue;
      }
      std::array<double, kMaxParameters> pub{};
      std::array<double, kMaxParameters * kMaxParameters> jac{};
      if (setup.to_published) {
        setup.to_published(bs.p.data(), pub.data(), jac.data());
      } else {
        std::copy(bs.p.begin(), bs.p.end(), pub.begin());
      }
      for (std::size_t i = 0; i < P_sz; ++i) samples[i].push_back(pub[i]);
    }
    constexpr std::size_t kMinResamples = 10;
    for (std::size_t i = 0; i < P_sz; ++i) {
      CoefficientEstimate& e = r.coefficients[i];
      if (e.status != EstimateStatus::kFitted || samples[i].size() < kMinResamples) continue;
      std::sort(samples[i].begin(), samples[i].end());
      e.bootstrap_ci95 = std::make_pair(Percentile(samples[i], 0.025), Percentile(samples[i], 0.975));
    }
    if (r.bootstrap_failures > 0) {
      if (!r.note.empty()) r.note += "; ";
      r.note += std::to_string(r.bootstrap_failures) + " of " +
                std::to_string(options.bootstrap_resamples) + " bootstrap resamples dropped";
    }
  }
  return r;
}

// ---- Case selection -------------------------------------------------------

using FeatureOf = const Measured& (*)(const CaseFeatures&);

// Selects the cases with a usable feature (and weight > 0); the regressors
// are filled from the case inputs.
void SelectCases(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                 const char* feature_name, FeatureOf feature, LawSetup* setup,
                 const std::function<std::string(const CaseFeatures&)>& extra_exclusion = {}) {
  for (const CaseFeatures& c : cases) {
    if (c.weight == 0.0) {
      setup->excluded.push_back({c.id, "weight = 0"});
      continue;
    }
    if (extra_exclusion) {
      const std::string why = extra_exclusion(c);
      if (!why.empty()) {
        setup->excluded.push_back({c.id, why});
        continue;
      }
    }
    const Measured& m = feature(c);
    if (!m.usable() || !std::isfinite(m.value)) {
      setup->excluded.push_back(
          {c.id, std::string("no usable ") + feature_name + (m.note.empty() ? "" : ": " + m.note)});
      continue;
    }
    if (m.quality == Quality::kDoubtful && !setup->include_doubtful) {
      setup->excluded.push_back({c.id, std::string("doubtful ") + feature_name +
                                           (m.note.empty() ? "" : ": " + m.note)});
      continue;
    }
    SelectedCase s;
    s.id = c.id;
    s.obs.fr0 = c.impact.Froude();
    s.obs.alpha0_deg = c.impact.alpha0_deg;
    s.obs.psi0 = c.impact.n0 - start.material.n_cr;
    s.obs.u_m_m_per_s = c.u_m_m_per_s;
    if (c.period_s.usable() && c.period_s.value > 0)
      s.obs.t_bar_star = c.impact.TBar_s() / c.period_s.value;
    s.obs.y = m.value;
    s.std_error = m.std_error;
    s.weight = c.weight;
    setup->cases.push_back(s);
  }
  if (setup->cases.empty()) {
    int doubtful = 0;
    for (const auto& e : setup->excluded)
      if (e.reason.rfind("doubtful ", 0) == 0) ++doubtful;
    setup->law_reason = std::string("no case has a usable ") + feature_name;
    if (doubtful > 0)
      setup->law_reason += " (" + std::to_string(doubtful) +
                           " doubtful left out; --include-doubtful lets them in)";
  }
}

std::vector<LawObservation> RawObservations(const LawSetup& setup) {
  std::vector<LawObservation> obs;
  for (const auto& c : setup.cases) obs.push_back(c.obs);
  return obs;
}

// Requires `need` distinct values of a regressor; returns the reason when short.
std::string NeedDistinct(const std::vector<LawObservation>& obs, double LawObservation::*field,
                         const char* name, std::size_t need, const char* what) {
  const std::size_t k = DistinctCount(obs, field);
  if (k >= need) return "";
  return "only " + std::to_string(k) + " distinct " + name + " value" + (k == 1 ? "" : "s") +
         " (" + what + " needs " + std::to_string(need) + ")";
}

LawSetup BaseSetup(const std::string& law, const CoefficientSet& start,
                   const LawFitOptions& options) {
  LawSetup s;
  s.law = law;
  s.include_doubtful = options.include_doubtful;
  const auto& names = LawNames();
  s.law_index = static_cast<int>(std::find(names.begin(), names.end(), law) - names.begin());
  s.coefs = LawCoefficients(law);
  s.num_parameters = static_cast<int>(s.coefs.size());
  for (std::size_t i = 0; i < s.coefs.size(); ++i) s.start[i] = start[s.coefs[i]];
  return s;
}

// Generic distinct-value checks for the full sample and for resamples.
using DistinctRule = std::function<std::string(const std::vector<LawObservation>&)>;

void ApplyDistinctRule(LawSetup* setup, const DistinctRule& rule) {
  if (setup->law_reason.empty()) setup->law_reason = rule(RawObservations(*setup));
  setup->prepare_resample = [rule](const std::vector<LawObservation>& obs, Params*) {
    return rule(obs).empty();
  };
}

// ---- kres: profile over the breakpoint -------------------------------------

struct BreakProfile {
  double kres_break = kNaN;
  bool flat = true;  // no case below the best breakpoint: the cost is flat in it
  std::string interval;
};

// Exhaustive profile of the breakpoint over the intervals between distinct
// Fr0 <= 1 (law_fits.h). Uses the whitened, weighted observations.
BreakProfile ProfileBreak(const std::vector<LawObservation>& obs, double k_p) {
  std::vector<double> edges;
  for (const auto& o : obs)
    if (o.fr0 <= 1.0) edges.push_back(o.fr0);
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  BreakProfile best;
  if (edges.empty()) return best;
  // Interval 0: (0, edges[0]], no case below the breakpoint.
  double best_ssr = 0;
  for (const auto& o : obs)
    if (o.fr0 <= 1.0) best_ssr += std::pow(o.factor * (o.y - k_p), 2);
  best.kres_break = edges[0];
  best.interval = "(0, " + FormatNumber(edges[0], 4) + "]";
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const double lo = edges[k];
    const double hi = k + 1 < edges.size() ? edges[k + 1] : 1.0;
    if (!(hi > lo)) continue;
    // Cases with Fr0 <= lo are on the linear branch, model k_p Fr0 u, u = 1/break.
    double sxy = 0, sxx = 0, plateau = 0;
    for (const auto& o : obs) {
      if (o.fr0 > 1.0) continue;
      const double f2 = o.factor * o.factor;
      if (o.fr0 <= lo) {
        const double xk = k_p * o.fr0;
        sxy += f2 * xk * o.y;
        sxx += f2 * xk * xk;
      } else {
        plateau += f2 * (o.y - k_p) * (o.y - k_p);
      }
    }
    double u = sxx > 0 ? sxy / sxx : 1.0 / hi;
    u = std::clamp(u, 1.0 / hi, 1.0 / lo);
    double ssr = plateau;
    for (const auto& o : obs)
      if (o.fr0 <= lo) ssr += std::pow(o.factor * (o.y - k_p * o.fr0 * u), 2);
    if (ssr < best_ssr) {
      best_ssr = ssr;
      best.kres_break = 1.0 / u;
      best.flat = false;
      best.interval = "(" + FormatNumber(lo, 4) + ", " + FormatNumber(hi, 4) + "]";
    }
  }
  return best;
}

// ---- the seven laws --------------------------------------------------------

LawFitResult FitA1(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                   const LawFitOptions& options) {
  LawSetup s = BaseSetup("a1", start, options);
  SelectCases(cases, start, "h_res*", [](const CaseFeatures& c) -> const Measured& { return c.h_res_star; },
              &s);
  ApplyDistinctRule(&s, [](const std::vector<LawObservation>& obs) {
    return NeedDistinct(obs, &LawObservation::alpha0_deg, "alpha0", 2, "a1 = a1_slope*alpha0 + a1_intercept");
  });
  if (s.law_reason.empty()) {
    // Where the start leaves Fr0^2 + a1 <= 0 for some case (the law is then
    // undefined and Ceres could not evaluate the start), start instead from
    // the linear least-squares fit of h_res*^2 - Fr0^2 = a1_slope*alpha0 +
    // a1_intercept, nudged up so every case is defined.
    bool defined = true;
    for (const auto& c : s.cases)
      if (!(HresStarSquared(c.obs.fr0, c.obs.alpha0_deg, s.start[0], s.start[1]) > 0.0)) defined = false;
    if (!defined) {
      double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (const auto& c : s.cases) {
        const double x = c.obs.alpha0_deg, y = c.obs.y * c.obs.y - c.obs.fr0 * c.obs.fr0;
        sw += 1;
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
      }
      const double slope = (sw * sxy - sx * sy) / (sw * sxx - sx * sx);
      double intercept = (sy - slope * sx) / sw;
      double worst = std::numeric_limits<double>::infinity();
      for (const auto& c : s.cases)
        worst = std::min(worst, HresStarSquared(c.obs.fr0, c.obs.alpha0_deg, slope, intercept));
      if (worst <= 0) intercept += 1e-3 - worst;
      s.start = {slope, intercept, 0, 0};
      s.note = "start from linear least squares on h_res*^2 (the given start leaves a case undefined)";
    }
  }
  return RunLaw(s, A1Model{}, options);
}

LawFitResult FitKres(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                     const LawFitOptions& options) {
  LawSetup s = BaseSetup("kres", start, options);
  SelectCases(cases, start, "k_res*", [](const CaseFeatures& c) -> const Measured& { return c.k_res_star; },
              &s);
  const double k_p = start.material.k_p;
  s.lower[0] = 1e-3;
  s.upper[0] = 1.0;
  if (s.law_reason.empty()) {
    bool whitened = true;
    for (const auto& c : s.cases)
      if (!(std::isfinite(c.std_error) && c.std_error > 0)) whitened = false;
    const std::vector<LawObservation> obs = Whiten(s.cases, whitened);
    std::set<double> high_fr0;
    for (const auto& o : obs)
      if (o.fr0 > 1.0) high_fr0.insert(o.fr0);
    if (high_fr0.size() < 2) {
      s.held[1] = true;
      s.held_reason[1] = "only " + std::to_string(high_fr0.size()) +
                         " distinct Fr0 > 1 (the exponent branch needs 2)";
    }
    const BreakProfile prof = ProfileBreak(obs, k_p);
    if (prof.flat) {
      s.held[0] = true;
      s.held_reason[0] = std::isnan(prof.kres_break)
                             ? "no case with Fr0 <= 1"
                             : "no case lies below the best breakpoint (the cost is flat in it)";
    } else {
      s.start[0] = prof.kres_break;
      s.note = "breakpoint profiled: best interval " + prof.interval;
    }
    const bool break_free = !s.held[0], exponent_free = !s.held[1];
    s.prepare_resample = [k_p, break_free, exponent_free](const std::vector<LawObservation>& o,
                                                          Params* p) {
      if (exponent_free) {
        std::set<double> hi;
        for (const auto& x : o)
          if (x.fr0 > 1.0) hi.insert(x.fr0);
        if (hi.size() < 2) return false;
      }
      if (break_free) {
        const BreakProfile b = ProfileBreak(o, k_p);
        if (b.flat) return false;
        (*p)[0] = b.kres_break;
      }
      return true;
    };
  }
  return RunLaw(s, KresModel{k_p}, options);
}

LawFitResult FitCn(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                   const LawFitOptions& options) {
  LawSetup s = BaseSetup("cn", start, options);
  SelectCases(
      cases, start, "t_p/t_bar", [](const CaseFeatures& c) -> const Measured& { return c.tp_over_tbar; },
      &s, [](const CaseFeatures& c) -> std::string {
        if (c.impact.alpha0_deg >= 90.0) return "alpha0 = 90 deg: t_bar = 0, t_p/t_bar undefined";
        return "";
      });
  ApplyDistinctRule(&s, [](const std::vector<LawObservation>& obs) {
    return NeedDistinct(obs, &LawObservation::psi0, "Psi0 (n0)", 2, "c_n = cn_slope*Psi0 + cn_intercept");
  });
  if (s.law_reason.empty()) {
    // The periodic residual (law_residuals.h) makes the cost multimodal where
    // t_bar* is large; the start is the best point of a grid over c_n at the
    // smallest and largest Psi0 (c_n in [0, 2] at both ends, 0.01 apart).
    bool whitened = true;
    for (const auto& c : s.cases)
      if (!(std::isfinite(c.std_error) && c.std_error > 0)) whitened = false;
    const std::vector<LawObservation> obs = Whiten(s.cases, whitened);
    double p_lo = obs[0].psi0, p_hi = obs[0].psi0;
    for (const auto& o : obs) p_lo = std::min(p_lo, o.psi0), p_hi = std::max(p_hi, o.psi0);
    double best = std::numeric_limits<double>::infinity();
    Params best_p = s.start;
    const auto cost = [&obs](double slope, double intercept) {
      double ssr = 0;
      for (const auto& o : obs) {
        LawResidual<CnModel> r{o, CnModel{}};
        const double p[2] = {slope, intercept};
        double res = 0;
        r(p, &res);
        ssr += res * res;
      }
      return ssr;
    };
    const double start_cost = cost(s.start[0], s.start[1]);
    if (p_hi > p_lo) {
      for (int i = 0; i <= 200; ++i) {
        for (int j = 0; j <= 200; ++j) {
          const double c_lo = 0.01 * i, c_hi = 0.01 * j;
          const double slope = (c_hi - c_lo) / (p_hi - p_lo);
          const double intercept = c_lo - slope * p_lo;
          const double v = cost(slope, intercept);
          if (v < best) {
            best = v;
            best_p[0] = slope;
            best_p[1] = intercept;
          }
        }
      }
      if (best < start_cost) {
        s.start = best_p;
        s.note = "start from a grid over c_n at Psi0 = " + FormatNumber(p_lo, 3) + " and " + FormatNumber(p_hi, 3);
      }
    }
    s.note += std::string(s.note.empty() ? "" : "; ") +
              "residual periodic in t_p* (the phase of Eq. 9's cos^2, defined modulo 1)";
  }
  return RunLaw(s, CnModel{}, options);
}

LawFitResult FitGrowth(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                       const LawFitOptions& options) {
  LawSetup s = BaseSetup("b", start, options);
  SelectCases(cases, start, "b (h(t) growth rate)",
              [](const CaseFeatures& c) -> const Measured& { return c.b; }, &s);
  GrowthModel model;
  if (s.law_reason.empty()) {
    const std::vector<LawObservation> obs = RawObservations(s);
    double lo = obs[0].alpha0_deg, hi = obs[0].alpha0_deg;
    for (const auto& o : obs) lo = std::min(lo, o.alpha0_deg), hi = std::max(hi, o.alpha0_deg);
    const double c = 0.5 * (lo + hi);
    const double sc = hi > lo ? 0.5 * (hi - lo) : 1.0;
    model.centre_deg = c;
    model.scale_deg = sc;
    // Published (b_decay, A, B, C) -> internal (b_decay, q2, q1, q0).
    const double A = start[Coef::kA2Quad], B = start[Coef::kA2Lin], C = start[Coef::kA2Const];
    s.start = {start[Coef::kBDecay], A * sc * sc, (2 * A * c + B) * sc, (A * c + B) * c + C};
    s.to_published = [c, sc](const double* q, double* pub, double* jac) {
      pub[0] = q[0];
      pub[1] = q[1] / (sc * sc);
      pub[2] = q[2] / sc - 2 * q[1] * c / (sc * sc);
      pub[3] = q[3] - q[2] * c / sc + q[1] * c * c / (sc * sc);
      std::fill(jac, jac + 16, 0.0);
      jac[0] = 1;
      jac[1 * 4 + 1] = 1 / (sc * sc);
      jac[2 * 4 + 1] = -2 * c / (sc * sc);
      jac[2 * 4 + 2] = 1 / sc;
      jac[3 * 4 + 1] = c * c / (sc * sc);
      jac[3 * 4 + 2] = -c / sc;
      jac[3 * 4 + 3] = 1;
    };
    s.note = "a2 fitted in x = (alpha0 - " + FormatNumber(c, 4) + ")/" + FormatNumber(sc, 4) + " and mapped back";
    const std::size_t k_alpha = DistinctCount(obs, &LawObservation::alpha0_deg);
    const std::string b_rule = NeedDistinct(obs, &LawObservation::fr0, "Fr0", 2, "b_decay");
    if (!b_rule.empty()) {
      s.law_reason = b_rule;
    } else if (k_alpha < 3) {
      const std::string why = "only " + std::to_string(k_alpha) + " distinct alpha0 value" +
                              (k_alpha == 1 ? "" : "s") + " (the quadratic a2(alpha0) needs 3)";
      // a2 is fitted as a polynomial of degree k_alpha - 1 (general through
      // k_alpha points) so that b_decay stays identifiable; the published a2
      // coefficients are then reported as not identifiable (below).
      s.held[1] = true;
      s.held_reason[1] = why;
      s.start[1] = 0;
      if (k_alpha == 1) {
        s.held[2] = true;
        s.held_reason[2] = why;
        s.start[2] = 0;
      }
      s.note += "; a2 reduced to degree " + std::to_string(k_alpha - 1);
    }
    const std::size_t need_alpha = std::min<std::size_t>(k_alpha, 3);
    s.prepare_resample = [need_alpha](const std::vector<LawObservation>& o, Params*) {
      return DistinctCount(o, &LawObservation::alpha0_deg) >= need_alpha &&
             DistinctCount(o, &LawObservation::fr0) >= 2;
    };
  }
  LawFitResult r = RunLaw(s, model, options);
  // With a reduced degree the internal q's that stay free still do not
  // identify the published a2 coefficients: all three are not identifiable.
  if (s.held[1]) {
    for (std::size_t i = 1; i < 4; ++i) {
      CoefficientEstimate& e = r.coefficients[i];
      e.status = EstimateStatus::kNotIdentifiable;
      e.reason = s.held_reason[1];
      e.value.reset();
      e.std_error.reset();
      e.ci95.reset();
      e.bootstrap_ci95.reset();
      for (auto& row : r.correlation) row[i] = kNaN;
      if (!r.correlation.empty()) std::fill(r.correlation[i].begin(), r.correlation[i].end(), kNaN);
    }
  }
  return r;
}

LawFitResult FitUr(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                   const LawFitOptions& options) {
  LawSetup s = BaseSetup("ur", start, options);
  std::vector<CaseFeatures> with_um;
  with_um.reserve(cases.size());
  for (const CaseFeatures& c : cases) {
    CaseFeatures k = c;
    if (!(std::isfinite(k.u_m_m_per_s) && k.u_m_m_per_s > 0) && options.u_m_m_per_s)
      k.u_m_m_per_s = *options.u_m_m_per_s;
    with_um.push_back(std::move(k));
  }
  SelectCases(
      with_um, start, "u_r", [](const CaseFeatures& c) -> const Measured& { return c.u_r_m_per_s; }, &s,
      [](const CaseFeatures& c) -> std::string {
        if (!(std::isfinite(c.u_m_m_per_s) && c.u_m_m_per_s > 0))
          return "no u_m for this case (give the confined-test u_m or --um)";
        return "";
      });
  s.lower[0] = 1e-9;
  ApplyDistinctRule(&s, [](const std::vector<LawObservation>& obs) {
    return NeedDistinct(obs, &LawObservation::fr0, "Fr0", 2, "u_r = ur_coeff*u_m*Fr0^ur_exponent");
  });
  return RunLaw(s, UrModel{}, options);
}

DistinctRule AlphaAndFroudeRule(const char* law) {
  return [law](const std::vector<LawObservation>& obs) {
    std::string why = NeedDistinct(obs, &LawObservation::alpha0_deg, "alpha0", 2, law);
    if (why.empty()) why = NeedDistinct(obs, &LawObservation::fr0, "Fr0", 2, law);
    return why;
  };
}

LawFitResult FitC1(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                   const LawFitOptions& options) {
  LawSetup s = BaseSetup("c1", start, options);
  SelectCases(cases, start, "c1", [](const CaseFeatures& c) -> const Measured& { return c.c1; }, &s);
  ApplyDistinctRule(&s, AlphaAndFroudeRule("c1 = c1_amp*exp(-Fr0) + a3(alpha0)"));
  return RunLaw(s, C1Model{}, options);
}

LawFitResult FitC2(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                   const LawFitOptions& options) {
  LawSetup s = BaseSetup("c2", start, options);
  SelectCases(cases, start, "c2", [](const CaseFeatures& c) -> const Measured& { return c.c2; }, &s);
  ApplyDistinctRule(&s, AlphaAndFroudeRule("c2 = c2_slope*Fr0 + a4(alpha0)"));
  return RunLaw(s, C2Model{}, options);
}

void CheckInputs(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                 const LawFitOptions& options, const std::vector<std::string>& laws,
                 bool check_domain) {
  Violations v;
  v.Append(options.Validate());
  for (const auto& c : cases)
    if (!(std::isfinite(c.weight) && c.weight >= 0))
      v.Add("case " + c.id + ": weight = " + FormatNumber(c.weight, 6) + "; must be finite and >= 0");
  for (const auto& law : laws)
    for (Coef id : LawCoefficients(law))
      if (!std::isfinite(start[id]))
        v.Add("start " + std::string(CoefficientTable()[Index(id)].name) + " = " + FormatNumber(start[id], 6) +
              "; must be finite");
  auto needs = [&laws](const char* law) { return std::find(laws.begin(), laws.end(), law) != laws.end(); };
  if (needs("kres") && !(start.material.k_p > 1.0))
    v.Add("k_p = " + FormatNumber(start.material.k_p, 6) + "; must be > 1 (passive thrust coefficient)");
  if (check_domain && !options.include_outside) {
    const ValidityDomain& d = start.domain;
    const std::pair<const char*, double> limits[] = {{"fr0_max", d.fr0_max},
                                                     {"alpha0_min_deg", d.alpha0_min_deg},
                                                     {"l_over_h0_min", d.l_over_h0_min},
                                                     {"d_over_h0_max", d.d_over_h0_max}};
    for (const auto& [name, value] : limits)
      if (!std::isfinite(value))
        v.Add("start.domain." + std::string(name) + " = " + FormatNumber(value, 6) +
              "; must be finite to check the validity domain (or include_outside)");
  }
  if (needs("cn") && !std::isfinite(start.material.n_cr))
    v.Add("n_cr = " + FormatNumber(start.material.n_cr, 6) + "; must be finite");
  v.ThrowIfAny();
}

}  // namespace

const char* ToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
  }
  return "none";
}

const char* ToString(EstimateStatus s) {
  switch (s) {
    case EstimateStatus::kFitted:
      return "fitted";
    case EstimateStatus::kNotIdentifiable:
      return "not identifiable";
    case EstimateStatus::kNotConverged:
      return "not converged";
    case EstimateStatus::kNotRequested:
      return "not fitted";
  }
  return "not fitted";
}

Violations LawFitOptions::Validate() const {
  Violations v;
  const auto& names = LawNames();
  for (const auto& law : laws) {
    if (std::find(names.begin(), names.end(), law) == names.end()) {
      std::string all;
      for (const auto& n : names) all += (all.empty() ? "" : ", ") + std::string(n);
      v.Add("laws = " + law + "; must be one of " + all);
    }
  }
  if (!(std::isfinite(loss_scale) && loss_scale > 0))
    v.Add("loss_scale = " + FormatNumber(loss_scale, 6) + "; must be finite and > 0");
  if (!(std::isfinite(decay_peak_weight) && decay_peak_weight >= 0))
    v.Add("decay_peak_weight = " + FormatNumber(decay_peak_weight, 6) + "; must be finite and >= 0");
  if (bootstrap_resamples < 0 || bootstrap_resamples > 1'000'000)
    v.Add("bootstrap_resamples = " + std::to_string(bootstrap_resamples) +
                "; must be in [0, 1000000]");
  if (max_num_iterations < 1)
    v.Add("max_num_iterations = " + std::to_string(max_num_iterations) + "; must be >= 1");
  const std::pair<const char*, double> tolerances[] = {{"function_tolerance", function_tolerance},
                                                       {"gradient_tolerance", gradient_tolerance},
                                                       {"parameter_tolerance", parameter_tolerance}};
  for (const auto& [name, value] : tolerances)
    if (!(std::isfinite(value) && value > 0))
      v.Add(std::string(name) + " = " + FormatNumber(value, 6) + "; must be finite and > 0");
  if (!(min_reciprocal_condition_number > 0 && min_reciprocal_condition_number < 1))
    v.Add("min_reciprocal_condition_number = " + FormatNumber(min_reciprocal_condition_number, 6) +
                "; must be in (0, 1)");
  if (u_m_m_per_s && !(std::isfinite(*u_m_m_per_s) && *u_m_m_per_s > 0))
    v.Add("u_m_m_per_s = " + FormatNumber(*u_m_m_per_s, 6) + "; must be finite and > 0");
  return v;
}

LawFitResult FitLaw(const std::string& law, const std::vector<CaseFeatures>& cases,
                    const CoefficientSet& start, const LawFitOptions& options) {
  CheckInputs(cases, start, options, {law}, /*check_domain=*/false);
  if (law == "a1") return FitA1(cases, start, options);
  if (law == "kres") return FitKres(cases, start, options);
  if (law == "cn") return FitCn(cases, start, options);
  if (law == "b") return FitGrowth(cases, start, options);
  if (law == "ur") return FitUr(cases, start, options);
  if (law == "c1") return FitC1(cases, start, options);
  if (law == "c2") return FitC2(cases, start, options);
  throw InputError("law = " + law + "; must be one of a1, kres, cn, b, ur, c1, c2");
}

FitChainResult FitLaws(const std::vector<CaseFeatures>& cases, const CoefficientSet& start,
                       const LawFitOptions& options) {
  std::vector<std::string> laws;
  for (const auto& name : LawNames()) {
    const bool requested = options.laws.empty() ||
                           std::find(options.laws.begin(), options.laws.end(), name) != options.laws.end();
    if (requested) laws.emplace_back(name);
  }
  CheckInputs(cases, start, options, laws, /*check_domain=*/true);
  FitChainResult out;
  out.cases_in = static_cast<int>(cases.size());
  for (const auto& info : CoefficientTable()) out.coefficients.push_back(BlankEstimate(info.id, start));
  std::vector<CaseFeatures> used;
  if (options.include_outside) {
    used = cases;
  } else {
    ValidityPartition part = PartitionByValidity(cases, start.domain);
    used = std::move(part.inside);
    out.outside_domain = std::move(part.outside);
  }
  for (const auto& law : laws) {
    LawFitResult r = FitLaw(law, used, start, options);
    for (CoefficientEstimate& e : r.coefficients) {
      e.published = start[e.id];
      out.coefficients[Index(e.id)] = e;
    }
    out.laws.push_back(std::move(r));
  }
  return out;
}

std::array<double, kNumCoefficients> IntervalWidths(const FitChainResult& result) {
  std::array<double, kNumCoefficients> w;
  w.fill(std::numeric_limits<double>::quiet_NaN());
  for (std::size_t j = 0; j < kNumCoefficients && j < result.coefficients.size(); ++j) {
    const CoefficientEstimate& e = result.coefficients[j];
    if (e.status == EstimateStatus::kFitted && e.ci95) w[j] = e.ci95->second - e.ci95->first;
  }
  return w;
}

}  // namespace impactfit::fit
