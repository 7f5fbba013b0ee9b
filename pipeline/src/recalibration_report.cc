#include "impactfit/pipeline/recalibration_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "impactfit/core/format.h"
#include "impactfit/core/version.h"

namespace impactfit::pipeline {
namespace {

// A table cell: the number, or "-" when there is none.
std::string Cell(double v, int digits = 4) { return std::isfinite(v) ? FormatNumber(v, digits) : "-"; }

std::string Signed(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%+.1f %%", 100 * v);
  return b;
}

std::string Interval(const std::optional<std::pair<double, double>>& ci) {
  if (!ci) return "-";
  return "[" + Cell(ci->first) + ", " + Cell(ci->second) + "]";
}

// Markdown table cells must not hold '|'.
std::string Cell(std::string s) {
  std::replace(s.begin(), s.end(), '|', '/');
  return s;
}

std::string Median(std::vector<double> v) {
  if (v.empty()) return "-";
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return Cell(n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]), 3);
}

void CoefficientTable(const fit::FitChainResult& fit, std::string* s) {
  *s += "| coefficient | law | published | refitted | std. error | 95 % CI (Student t) | "
        "bootstrap 95 % CI | published inside CI | cases |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : fit.coefficients) {
    std::string fitted, se, inside;
    switch (c.status) {
      case fit::EstimateStatus::kFitted:
        fitted = Cell(*c.value);
        se = c.std_error ? Cell(*c.std_error, 2) : "-";
        inside = !c.ci95 ? "-"
                 : (c.published >= c.ci95->first && c.published <= c.ci95->second) ? "yes"
                                                                                     : "**no**";
        break;
      case fit::EstimateStatus::kNotIdentifiable:
        fitted = "not identifiable: " + c.reason;
        break;
      case fit::EstimateStatus::kNotConverged:
        fitted = "not converged: " + c.reason;
        break;
      case fit::EstimateStatus::kNotRequested:
        fitted = "not fitted";
        break;
    }
    *s += "| `" + c.name + "` | " + c.law + " (" + c.equation + ") | " + Cell(c.published) + " | " +
          Cell(fitted) + " | " + (se.empty() ? "-" : se) + " | " + Interval(c.ci95) + " | " +
          Interval(c.bootstrap_ci95) + " | " + (inside.empty() ? "-" : inside) + " | " +
          std::to_string(c.cases) + " |\n";
  }
}

void LawTable(const fit::FitChainResult& fit, std::string* s) {
  *s += "| law | cases | termination | sigma | weights | bootstrap failures | excluded | note |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto& law : fit.laws) {
    // Reasons grouped by their text up to the first measured number, with
    // the cases named: "no t_bar: h(t) never reaches h0 ...: C01, C05".
    std::string excluded;
    std::map<std::string, std::vector<std::string>> reasons;
    for (const auto& e : law.excluded) {
      std::string key = e.reason;
      if (const auto cut = key.find(" = "); cut != std::string::npos) key = key.substr(0, cut) + " ...";
      reasons[key].push_back(e.id);
    }
    for (const auto& [why, ids] : reasons) {
      std::string list;
      for (const auto& id : ids) list += (list.empty() ? "" : ", ") + id;
      excluded += (excluded.empty() ? "" : "; ") + std::to_string(ids.size()) + " (" + why + ": " +
                  list + ")";
    }
    *s += "| " + law.law + " | " + std::to_string(law.cases_used.size()) + " | " +
          law.termination + (law.converged ? "" : " (**not converged**: " + Cell(law.message) + ")") +
          " | " + Cell(law.sigma, 3) + " | " +
          (law.whitened ? "per-case std. errors" : "unit (noise from scatter)") + " | " +
          std::to_string(law.bootstrap_failures) + "/" + std::to_string(law.bootstrap_resamples) +
          " | " + Cell(excluded.empty() ? "-" : excluded) + " | " + Cell(law.note) + " |\n";
  }
}

// Per law, the correlation matrix of its coefficients (from the covariance
// scaled by SSR/(n - p)); "-" where a coefficient has no estimate.
void CorrelationTables(const fit::FitChainResult& fit, std::string* s) {
  for (const auto& law : fit.laws) {
    const std::size_t n = law.coefficients.size();
    if (law.correlation.size() != n || n < 2) continue;
    *s += "\n" + law.law + ":\n\n|  |";
    for (const auto& c : law.coefficients) *s += " `" + c.name + "` |";
    *s += "\n|---|";
    for (std::size_t j = 0; j < n; ++j) *s += "---|";
    *s += "\n";
    for (std::size_t i = 0; i < n; ++i) {
      *s += "| `" + law.coefficients[i].name + "` |";
      for (std::size_t j = 0; j < n; ++j) {
        const double r = law.correlation[i][j];
        char b[16];
        std::snprintf(b, sizeof b, "%+.2f", r);
        *s += std::string(" ") + (std::isfinite(r) ? b : "-") + " |";
      }
      *s += "\n";
    }
  }
}

void CrossValidationSection(const fit::CrossValidationResult& cv, std::string* s) {
  std::vector<double> np, nc;
  int better = 0, both = 0;
  for (const auto& f : cv.folds)
    if (f.published && f.refitted) {
      np.push_back(f.published->nrmse);
      nc.push_back(f.refitted->nrmse);
      ++both;
      if (f.refitted->nrmse < f.published->nrmse) ++better;
    }
  *s += "Each case is predicted by the coefficients refitted **without it** (cv) and by the "
        "published ones (pub); errors are signed and relative (predicted/DEM - 1); NRMSE is the "
        "RMS error over the record divided by the DEM peak force.\n\n"
        "| over " + std::to_string(cv.compared) + " cases | published | refitted (leave-one-out) |\n"
        "|---|---|---|\n"
        "| mean NRMSE of f(t) | " + Cell(cv.mean_nrmse_published, 3) + " | " +
        Cell(cv.mean_nrmse_refitted, 3) + " |\n"
        "| median NRMSE of f(t) | " + Median(np) + " | " + Median(nc) + " |\n"
        "| mean abs. error on f_max | " + Signed(cv.mean_abs_peak_error_published) + " | " +
        Signed(cv.mean_abs_peak_error_refitted) + " |\n"
        "| mean abs. error on impulse | " + Signed(cv.mean_abs_impulse_error_published) + " | " +
        Signed(cv.mean_abs_impulse_error_refitted) + " |\n"
        "| mean abs. error on f_res | " + Signed(cv.mean_abs_residual_error_published) + " | " +
        Signed(cv.mean_abs_residual_error_refitted) + " |\n\n";
  *s += "The refit predicts " + std::to_string(better) + " of " + std::to_string(both) +
        " held-out cases with a lower NRMSE than the published coefficients.\n\n";
  *s += "| case | NRMSE pub | NRMSE cv | f_max pub | f_max cv | impulse pub | impulse cv | "
        "f_res pub | f_res cv | note |\n|---|---|---|---|---|---|---|---|---|---|\n";
  auto m = [](const std::optional<fit::CurveComparison>& c, int which) -> std::string {
    if (!c) return "-";
    switch (which) {
      case 0: return Cell(c->nrmse, 3);
      case 1: return Signed(c->peak_error);
      case 2: return Signed(c->impulse_error);
      default: return c->residual_error ? Signed(*c->residual_error) : "-";
    }
  };
  for (const auto& f : cv.folds)
    *s += "| " + f.id + " | " + m(f.published, 0) + " | " + m(f.refitted, 0) + " | " +
          m(f.published, 1) + " | " + m(f.refitted, 1) + " | " + m(f.published, 2) + " | " +
          m(f.refitted, 2) + " | " + m(f.published, 3) + " | " + m(f.refitted, 3) + " | " +
          Cell(f.note.empty() ? "" : f.note) + " |\n";
}

}  // namespace

std::string PlainVerdict(const Verdict& v) {
  std::string plain = v.use;
  for (std::size_t k; (k = plain.find("**")) != std::string::npos;) plain.erase(k, 2);
  return plain;
}

Verdict JudgeRecalibration(const RecalibrationReport& r) {
  Verdict v;
  int fitted = 0, not_identifiable = 0, not_converged = 0, with_ci = 0, inside = 0;
  for (const auto& c : r.fit.coefficients) {
    if (c.status == fit::EstimateStatus::kFitted) ++fitted;
    if (c.status == fit::EstimateStatus::kNotIdentifiable) ++not_identifiable;
    if (c.status == fit::EstimateStatus::kNotConverged) ++not_converged;
    if (c.status == fit::EstimateStatus::kFitted && c.ci95) {
      ++with_ci;
      if (c.published >= c.ci95->first && c.published <= c.ci95->second) ++inside;
    }
  }
  int laws_ok = 0;
  std::string laws_short;
  for (const auto& law : r.fit.laws) {
    bool all = true;
    for (const auto& c : law.coefficients) all = all && c.status == fit::EstimateStatus::kFitted;
    if (all && law.converged) ++laws_ok;
    else laws_short += (laws_short.empty() ? "" : ", ") + law.law;
  }
  v.findings.push_back(std::to_string(laws_ok) + " of " + std::to_string(r.fit.laws.size()) +
                       " laws fitted in full" + (laws_short.empty() ? "" : " (not: " + laws_short + ")") +
                       "; " + std::to_string(fitted) + " of 18 coefficients fitted, " +
                       std::to_string(not_identifiable) + " not identifiable, " +
                       std::to_string(not_converged) + " not converged.");
  v.findings.push_back(std::to_string(inside) + " of " + std::to_string(with_ci) +
                       " published values lie inside the refit's 95 % intervals.");
  bool loo_ok = false;
  if (r.cross_validation && r.cross_validation->compared > 0) {
    const auto& cv = *r.cross_validation;
    struct M {
      const char* name;
      double pub, refit;
    } metrics[] = {{"mean NRMSE", cv.mean_nrmse_published, cv.mean_nrmse_refitted},
                   {"mean |error| on f_max", cv.mean_abs_peak_error_published, cv.mean_abs_peak_error_refitted},
                   {"mean |error| on the impulse", cv.mean_abs_impulse_error_published,
                    cv.mean_abs_impulse_error_refitted},
                   {"mean |error| on f_res", cv.mean_abs_residual_error_published,
                    cv.mean_abs_residual_error_refitted}};
    int no_worse = 0;
    std::string line = "Leave-one-out over " + std::to_string(cv.compared) + " cases, refit against published:";
    for (const auto& m : metrics) {
      const bool ok = m.refit <= m.pub;
      no_worse += ok;
      line += std::string(" ") + m.name + " " + Cell(m.refit, 3) + " vs " + Cell(m.pub, 3) +
              (ok ? " (no worse);" : " (**worse**);");
    }
    loo_ok = no_worse == 4;
    v.findings.push_back(line);
  } else {
    v.findings.push_back("No leave-one-out validation: the refit's predictive error is unknown.");
  }
  if (!r.paper_resolution)
    v.findings.push_back("The runs are coarser than the paper's resolution requirement D/h0 <= 0.067 "
                         "(waived for the fit).");
  if (!r.verification.empty())
    v.findings.push_back(r.verification_exact
                             ? "Every re-simulated record came out bit for bit."
                             : "A re-simulated record differs from the bundled one (see Records).");
  v.for_design = r.paper_resolution && fitted == 18 && not_converged == 0 && loo_ok &&
                 r.verification_exact && r.failed_runs.empty();
  char domain[200];
  const auto& d = r.refit_domain;
  std::snprintf(domain, sizeof domain,
                "h0 %.3g-%.3g m, alpha0 %.3g-%.3g deg, n0 %.3g-%.3g, u0 %.3g-%.3g m/s, and the "
                "general conditions (Fr0 < %.3g, L/h0 >= %.3g, D/h0 <= %.3g)",
                d.h0_m.lo, d.h0_m.hi, d.alpha0_deg.lo, d.alpha0_deg.hi, d.n0.lo, d.n0.hi,
                d.u0_m_per_s.lo, d.u0_m_per_s.hi, d.fr0_max, d.l_over_h0_min, d.d_over_h0_max);
  v.use = v.for_design
              ? std::string("**Use for design inside the validity domain**: ") + domain +
                    "; `predict --band 95` gives the prediction intervals."
              : "**Check of the chain only, not for design**: the conditions for design (paper "
                "resolution, every coefficient fitted, leave-one-out no worse than the published "
                "set on all four measures, records reproduced) do not all hold; use the published "
                "coefficients for design.";
  return v;
}

std::string FormatRecalibrationReport(const RecalibrationReport& r,
                                      const fit::CoefficientSet& published) {
  std::string s = "# ImpactFit recalibration report\n\n";
  s += "Created " + r.created_utc + " by impactfit " + kVersion + " (" + kGitRevision +
       "). Preset `" + r.preset + "`, campaign `" + r.campaign_file + "`, published coefficients `" +
       r.published_file + "`. SI units; forces per unit width in kN/m.\n\n";
  const Verdict verdict = JudgeRecalibration(r);
  s += "## Verdict\n\n" + verdict.use + "\n\n";
  for (const auto& f : verdict.findings) s += "- " + f + "\n";
  s += "\n";
  for (const auto& png : r.figures) s += "![" + png + "](" + png + ")\n\n";
  if (!r.records_dir.empty()) {
    s += "## Records\n\nFitted the bundled records in `" + r.records_dir +
         "` (no campaign run). The DEM re-simulated some of them with their own settings:\n\n";
    if (r.verification.empty()) s += "- none (`--verify 0`)\n";
    for (const auto& line : r.verification) s += "- " + line + "\n";
    s += "\n";
  }
  s += "Files in `" + r.output_dir + "`: " +
       std::string(r.records_dir.empty()
                       ? "`runs/` (one HDF5 dataset per case and `index.csv`), "
                       : "`verify/` (the re-simulated records), ") +
       "`features.csv` (per-case features), `coefficients.json` (the refit; "
       "`impactfit predict --coeffs coefficients.json ...` uses it), " +
       std::string(r.staged_fit ? "`coefficients_staged.json` (the staged fit it started from), " : "") +
       "`cross_validation.csv`, this report.\n\n";
  s += "## Settings\n\n| setting | value |\n|---|---|\n";
  for (const auto& [k, v] : r.settings) s += "| " + k + " | " + Cell(v) + " |\n";
  s += "\n## Run time (wall)\n\n| stage | s |\n|---|---|\n";
  s += std::string("| ") + (r.records_dir.empty() ? "campaign (DEM runs; reused runs take no time here)"
                                                  : "re-simulation of the verified records") +
       " | " + Cell(r.campaign_wall_s, 4) + " |\n";
  s += "| the runs' own cost, as each dataset records it (" + std::to_string(r.runs_with_recorded_wall) +
       " of " + std::to_string(r.runs_total) + " runs) | " + Cell(r.runs_recorded_wall_s, 5) + " |\n";
  s += "| feature extraction | " + Cell(r.extraction_wall_s, 3) + " |\n";
  s += "| law fits (" + std::to_string(r.bootstrap_resamples) + " bootstrap resamples) | " +
       Cell(r.fit_wall_s, 3) + " |\n";
  s += "| validation (leave-one-out" + std::string(r.global ? ", global fit" : "") + ") | " +
       Cell(r.validation_wall_s, 3) + " |\n";
  s += "| total | " + Cell(r.total_wall_s, 4) + " |\n\n";

  s += "## Cases\n\n" + std::to_string(r.cases_selected) + " cases selected, " +
       std::to_string(r.fit.cases_in) + " with usable features";
  if (!r.failed_runs.empty()) {
    s += "; **" + std::to_string(r.failed_runs.size()) + " could not be used**:\n\n";
    for (const auto& f : r.failed_runs) s += "- " + f + "\n";
    s += "\n";
  } else {
    s += ".\n\n";
  }
  std::map<double, std::set<double>> um;
  for (const auto& c : r.u_m_by_case) um[c.n0].insert(c.u_m_m_per_s);
  s += "Compression-wave velocity u_m used by the u_r law, per porosity:";
  for (const auto& [n0, values] : um) {
    s += " n0 = " + Cell(n0, 3) + ":";
    for (double v : values) s += " " + Cell(v, 4);
    s += " m/s;";
  }
  s += " (published: " + Cell(published.material.u_m_m_per_s, 4) + " m/s).\n\n";
  if (!r.fit.outside_domain.empty()) {
    s += std::to_string(r.fit.outside_domain.size()) + " cases lie outside the validity domain " +
         (r.include_outside ? "and were **kept** (--include-outside)" : "and were **left out** of "
                                                                         "the fits and the validation "
                                                                         "(--include-outside keeps "
                                                                         "them)") +
         ":\n\n| case | failed conditions |\n|---|---|\n";
    for (const auto& e : r.fit.outside_domain) s += "| " + e.id + " | " + Cell(e.reason) + " |\n";
    s += "\n";
  }

  s += "## Coefficients: refitted against published\n\n";
  CoefficientTable(r.fit, &s);
  s += "\nA coefficient the data cannot identify is reported with its reason, never as a "
       "number; its published value stays in `coefficients.json` (marked not fitted).\n\n";
  s += "### Per law\n\n";
  LawTable(r.fit, &s);
  s += "\n### Correlation matrices of the coefficients, per law\n";
  CorrelationTables(r.fit, &s);

  s += "\n## Validation: leave-one-case-out\n\n";
  if (r.cross_validation) CrossValidationSection(*r.cross_validation, &s);
  else s += "Not run.\n";
  if (r.coverage && r.coverage->folds > 0) {
    const auto& c = *r.coverage;
    s += "\n### Coverage of the 95 % prediction intervals (leave-one-out)\n\n"
         "Each held-out case against the interval built from the scatter of the other cases "
         "about their refits (the coefficients' part, which only widens `predict --band`, left "
         "out):\n\n| quantity | covered | cases |\n|---|---|---|\n";
    s += "| f_p | " + Cell(100 * c.f_p, 3) + " % | " + std::to_string(c.folds) + " |\n";
    s += "| impulse | " + Cell(100 * c.impulse, 3) + " % | " + std::to_string(c.folds) + " |\n";
    s += "| f_res | " + Cell(100 * c.f_res, 3) + " % | " + std::to_string(c.folds_f_res) + " |\n";
  }

  if (r.global) {
    const auto& g = *r.global;
    s += "\n## Global fit (all 18 coefficients jointly against the whole curves)\n\n";
    s += r.staged_fit ? "The result (`coefficients.json`): the staged law fits (`coefficients_staged.json`) "
                        "refined by one fit of the coefficients to every training case's force "
                        "record, contact height h(t), averaged peak and residual force together "
                        "(the k_res* breakpoint, and any coefficient the staged fit could not estimate, held at its staged value). "
                      : "Not the result: " + Cell(r.global_note) + ". ";
    s += "Termination " + g.termination + " after " + std::to_string(g.iterations) +
         " iterations over " + std::to_string(g.cases) + " cases; RMS of the per-case NRMSE " +
         Cell(g.rms_nrmse_start, 3) + " (staged) -> " + Cell(g.rms_nrmse_final, 3) + " (global)";
    if (g.rms_nrmse_start > 0)
      s += ", " + Signed(g.rms_nrmse_final / g.rms_nrmse_start - 1) + ".\n\n";
    else
      s += ".\n\n";
    if (!g.std_errors) s += "Standard errors not available: " + Cell(g.covariance_error) + "\n\n";
    s += "| coefficient | published | staged | global | std. error (case-clustered) |\n"
         "|---|---|---|---|---|\n";
    const auto& table = fit::CoefficientTable();
    for (std::size_t i = 0; i < fit::kNumCoefficients; ++i) {
      const auto id = static_cast<fit::Coef>(i);
      const bool held = std::find(g.held.begin(), g.held.end(), id) != g.held.end();
      const auto& st = r.staged_fit ? r.staged_fit->coefficients[i] : r.fit.coefficients[i];
      s += "| `" + std::string(table[i].name) + "` | " + Cell(published.values[i]) + " | " +
           (st.value ? Cell(*st.value) : "-") + " | " + (held ? "held" : Cell(g.values[i])) + " | " +
           (held ? "-" : g.std_errors ? Cell((*g.std_errors)[i], 2) : "-") + " |\n";
    }
    if (r.staged_cross_validation && r.cross_validation) {
      const auto& gv = *r.cross_validation;
      const auto& st = *r.staged_cross_validation;
      s += "\nLeave-one-out, side by side (each fold refits without the held-out case: the "
           "staged fit, then the global fit from it), over " + std::to_string(gv.compared) +
           " cases (staged: " + std::to_string(st.compared) + "):\n\n"
           "| mean over the held-out cases | published | staged | global (the result) |\n"
           "|---|---|---|---|\n";
      const auto row = [&](const char* name, double pub, double staged, double glob) {
        s += std::string("| ") + name + " | " + Cell(pub, 3) + " | " + Cell(staged, 3) + " | " +
             Cell(glob, 3) + " |\n";
      };
      row("NRMSE of f(t)", gv.mean_nrmse_published, st.mean_nrmse_refitted, gv.mean_nrmse_refitted);
      row("abs. error on f_max", gv.mean_abs_peak_error_published, st.mean_abs_peak_error_refitted,
          gv.mean_abs_peak_error_refitted);
      row("abs. error on the impulse", gv.mean_abs_impulse_error_published,
          st.mean_abs_impulse_error_refitted, gv.mean_abs_impulse_error_refitted);
      row("abs. error on f_res", gv.mean_abs_residual_error_published,
          st.mean_abs_residual_error_refitted, gv.mean_abs_residual_error_refitted);
    }
  }
  return s;
}

}  // namespace impactfit::pipeline
