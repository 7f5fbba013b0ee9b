#include "impactfit/fit/cross_validation.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "impactfit/core/error.h"
#include "impactfit/core/parallel_for.h"
#include "impactfit/fit/decay_law_fit.h"
#include "impactfit/fit/student_t.h"

namespace impactfit::fit {
namespace {

std::optional<CurveComparison> Compare(const CaseFeatures& c, const CaseRecord& rec,
                                       const CoefficientSet& set, std::string* note) {
  try {
    CoefficientSet case_set = set;
    if (std::isfinite(c.u_m_m_per_s) && c.u_m_m_per_s > 0)
      case_set.material.SetCaseUm(c.u_m_m_per_s);
    const LoadingFunction lf(c.impact, case_set);
    std::optional<double> f_res;
    if (c.f_res_kN_per_m.usable()) f_res = c.f_res_kN_per_m.value;
    return CompareWithRecord(lf, rec.t_s, rec.f_kN_per_m, f_res);
  } catch (const InputError& e) {
    if (note->find(e.what()) == std::string::npos)  // the same reason once, not per set
      *note += (note->empty() ? "" : "; ") + std::string(e.what());
    return std::nullopt;
  }
}

// Fold i: the laws (and with `global_curves` the global fit) refitted
// without case i, both sets scored on case i's record.
FoldResult RunFold(std::size_t i, const std::vector<CaseFeatures>& cases,
                   const std::vector<CaseRecord>& records, const CoefficientSet& start,
                   const LawFitOptions& options, const std::vector<GlobalFitCase>* global_curves) {
  FoldResult fold;
  fold.id = cases[i].id;
  std::vector<CaseFeatures> others;
  std::vector<CaseRecord> other_records;
  std::vector<GlobalFitCase> other_curves;
  others.reserve(cases.size() - 1);
  other_records.reserve(cases.size() - 1);
  for (std::size_t j = 0; j < cases.size(); ++j) {
    if (j == i) continue;
    others.push_back(cases[j]);
    other_records.push_back(records[j]);
    if (global_curves) other_curves.push_back((*global_curves)[j]);
  }
  const FitChainResult fit = FitLawsToRecords(others, other_records, start, options);
  std::string fallback;
  for (const auto& c : fit.coefficients)
    if (c.status == EstimateStatus::kNotIdentifiable || c.status == EstimateStatus::kNotConverged)
      fallback += (fallback.empty() ? "" : ", ") + c.name;
  if (!fallback.empty()) fold.note = "start value kept for " + fallback;
  CoefficientSet refit = FittedCoefficientSet(fit, start, others, "leave-one-out");
  if (global_curves) {
    GlobalFitOptions g = GlobalOptionsFor(fit);
    g.compute_covariance = false;
    const GlobalFitResult global = FitGlobal(other_curves, refit, g);
    if (global.converged) refit.values = global.values;
    else fold.note += (fold.note.empty() ? "" : "; ") + std::string("global fit did not converge (") +
                      global.termination + "), staged values kept";
  }
  fold.published = Compare(cases[i], records[i], start, &fold.note);
  fold.refitted = Compare(cases[i], records[i], refit, &fold.note);
  return fold;
}

}  // namespace

CrossValidationResult LeaveOneOut(const std::vector<CaseFeatures>& cases,
                                  const std::vector<CaseRecord>& records,
                                  const CoefficientSet& start, LawFitOptions options,
                                  const std::vector<bool>* evaluate,
                                  const std::vector<GlobalFitCase>* global_curves, int threads) {
  if (evaluate && evaluate->size() != cases.size())
    throw InputError("cross-validation: the evaluation mask has " + std::to_string(evaluate->size()) +
                     " entries for " + std::to_string(cases.size()) + " cases");
  if (cases.size() != records.size())
    throw InputError("cross-validation: " + std::to_string(cases.size()) + " cases but " +
                     std::to_string(records.size()) + " records");
  if (cases.size() < 3) throw InputError("cross-validation: needs at least 3 cases");
  if (global_curves && global_curves->size() != cases.size())
    throw InputError("cross-validation: " + std::to_string(cases.size()) + " cases but " +
                     std::to_string(global_curves->size()) + " curves for the global fit");
  if (threads < 1)
    throw InputError("cross-validation: threads = " + std::to_string(threads) + "; must be >= 1");
  options.bootstrap_resamples = 0;
  std::vector<std::size_t> held_out;
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (!evaluate || (*evaluate)[i]) held_out.push_back(i);  // the others train every fold
  // Each fold is one thread's from start to end, so the folds, and the means
  // summed below in case order, do not depend on the thread count.
  std::vector<FoldResult> folds(held_out.size());
  ParallelFor(held_out.size(), threads, [&](std::size_t k) {
    folds[k] = RunFold(held_out[k], cases, records, start, options, global_curves);
  });
  CrossValidationResult out;
  for (auto& fold : folds) {
    if (fold.published && fold.refitted) {
      ++out.compared;
      out.mean_nrmse_published += fold.published->nrmse;
      out.mean_nrmse_refitted += fold.refitted->nrmse;
      out.mean_abs_peak_error_published += std::abs(fold.published->peak_error);
      out.mean_abs_peak_error_refitted += std::abs(fold.refitted->peak_error);
      out.mean_abs_impulse_error_published += std::abs(fold.published->impulse_error);
      out.mean_abs_impulse_error_refitted += std::abs(fold.refitted->impulse_error);
      out.mean_abs_residual_error_published += std::abs(fold.published->residual_error.value_or(0));
      out.mean_abs_residual_error_refitted += std::abs(fold.refitted->residual_error.value_or(0));
    }
    out.folds.push_back(std::move(fold));
  }
  if (out.compared > 0) {
    const double n = out.compared;
    for (double* m : {&out.mean_nrmse_published, &out.mean_nrmse_refitted,
                      &out.mean_abs_peak_error_published, &out.mean_abs_peak_error_refitted,
                      &out.mean_abs_impulse_error_published, &out.mean_abs_impulse_error_refitted,
                      &out.mean_abs_residual_error_published,
                      &out.mean_abs_residual_error_refitted})
      *m /= n;
  }
  return out;
}

std::string FormatCrossValidation(const CrossValidationResult& r) {
  std::string s =
      "leave-one-case-out cross-validation (pub = published coefficients, cv = refitted "
      "without the case)\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %9s %9s %9s %9s %9s %9s %9s %9s  %s\n", "case",
                "nrmse_pub", "nrmse_cv", "peak_pub", "peak_cv", "imp_pub", "imp_cv", "res_pub",
                "res_cv", "note");
  s += line;
  auto num = [](const std::optional<CurveComparison>& c, int which) -> std::string {
    if (!c) return "-";
    double v = 0;
    switch (which) {
      case 0: v = c->nrmse; break;
      case 1: v = c->peak_error; break;
      case 2: v = c->impulse_error; break;
      default:
        if (!c->residual_error) return "-";
        v = *c->residual_error;
    }
    char b[32];
    std::snprintf(b, sizeof b, which == 0 ? "%.4f" : "%+.4f", v);
    return b;
  };
  for (const auto& f : r.folds) {
    std::snprintf(line, sizeof line, "%-12s %9s %9s %9s %9s %9s %9s %9s %9s  %s\n", f.id.c_str(),
                  num(f.published, 0).c_str(), num(f.refitted, 0).c_str(),
                  num(f.published, 1).c_str(), num(f.refitted, 1).c_str(),
                  num(f.published, 2).c_str(), num(f.refitted, 2).c_str(),
                  num(f.published, 3).c_str(), num(f.refitted, 3).c_str(), f.note.c_str());
    s += line;
  }
  std::snprintf(line, sizeof line,
                "mean over %d cases: nrmse %.4f (pub) %.4f (cv); |peak| %.4f %.4f; |impulse| "
                "%.4f %.4f; |residual| %.4f %.4f\n",
                r.compared, r.mean_nrmse_published, r.mean_nrmse_refitted,
                r.mean_abs_peak_error_published, r.mean_abs_peak_error_refitted,
                r.mean_abs_impulse_error_published, r.mean_abs_impulse_error_refitted,
                r.mean_abs_residual_error_published, r.mean_abs_residual_error_refitted);
  s += line;
  return s;
}

namespace {

struct LogErrors {
  std::vector<double> f_p, impulse, f_res, nrmse;
};

LogErrors LogErrorsOf(const CrossValidationResult& r) {
  LogErrors e;
  for (const auto& f : r.folds) {
    if (!f.refitted) continue;
    const auto& c = *f.refitted;
    if (1.0 + c.peak_error > 0 && 1.0 + c.impulse_error > 0) {
      e.f_p.push_back(std::log1p(c.peak_error));
      e.impulse.push_back(std::log1p(c.impulse_error));
      e.nrmse.push_back(c.nrmse);
      e.f_res.push_back(c.residual_error && 1.0 + *c.residual_error > 0
                            ? std::log1p(*c.residual_error)
                            : std::numeric_limits<double>::quiet_NaN());
    }
  }
  return e;
}

double Rms(const std::vector<double>& x, std::size_t skip = static_cast<std::size_t>(-1)) {
  double s = 0;
  int n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i == skip || !std::isfinite(x[i])) continue;
    s += x[i] * x[i];
    ++n;
  }
  return n > 0 ? std::sqrt(s / n) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

CoefficientSet::Scatter ScatterOfFolds(const CrossValidationResult& r) {
  const LogErrors e = LogErrorsOf(r);
  CoefficientSet::Scatter s;
  s.cases = static_cast<int>(e.f_p.size());
  if (s.cases == 0) return s;
  s.log_f_p = Rms(e.f_p);
  s.log_impulse = Rms(e.impulse);
  s.log_f_res = Rms(e.f_res);
  s.nrmse = Rms(e.nrmse);
  return s;
}

Coverage LeaveOneOutCoverage(const CrossValidationResult& r, double level) {
  const LogErrors e = LogErrorsOf(r);
  Coverage c;
  const std::size_t n = e.f_p.size();
  if (n < 4) return c;
  const double t = StudentTQuantile(0.5 * (1.0 + level), static_cast<double>(n - 2));
  int fp = 0, imp = 0, fres = 0;
  for (std::size_t i = 0; i < n; ++i) {
    fp += std::abs(e.f_p[i]) <= t * Rms(e.f_p, i);
    imp += std::abs(e.impulse[i]) <= t * Rms(e.impulse, i);
    if (std::isfinite(e.f_res[i])) {
      fres += std::abs(e.f_res[i]) <= t * Rms(e.f_res, i);
      ++c.folds_f_res;
    }
  }
  c.folds = static_cast<int>(n);
  c.f_p = static_cast<double>(fp) / static_cast<double>(n);
  c.impulse = static_cast<double>(imp) / static_cast<double>(n);
  c.f_res = c.folds_f_res > 0 ? static_cast<double>(fres) / c.folds_f_res : 0.0;
  return c;
}

}  // namespace impactfit::fit
