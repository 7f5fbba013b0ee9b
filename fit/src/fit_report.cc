// The parts of law_fits.h that need no Ceres: the validity partition, the
// printed table and the coefficient set for prediction.
#include <algorithm>
#include <map>
#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "impactfit/core/format.h"
#include "impactfit/fit/law_fits.h"

namespace impactfit::fit {
namespace {

std::string Interval(const std::optional<std::pair<double, double>>& ci) {
  if (!ci) return "-";
  return "[" + FormatNumber(ci->first, 5) + ", " + FormatNumber(ci->second, 5) + "]";
}

}  // namespace

ValidityPartition PartitionByValidity(const std::vector<CaseFeatures>& cases,
                                      const ValidityDomain& domain) {
  ValidityPartition out;
  for (const CaseFeatures& c : cases) {
    const ValidityReport report = CheckValidity(c.impact, domain);
    if (!report.AnyFail()) {
      out.inside.push_back(c);
      continue;
    }
    std::string why;
    for (const ValidityCondition& cond : report.conditions) {
      if (cond.status != ConditionStatus::kFail) continue;
      if (!why.empty()) why += "; ";
      why += cond.name + " = " + FormatNumber(cond.value, 5) + " (must be " + cond.limit + ")";
    }
    out.outside.push_back({c.id, "outside the validity domain: " + why});
  }
  return out;
}

std::string FormatFitTable(const FitChainResult& result) {
  struct Row {
    std::string name, law, published, fitted, se, ci, bci, cases;
  };
  std::vector<Row> rows;
  rows.push_back({"name", "law", "published", "fitted", "std. error", "95 % CI", "bootstrap 95 % CI",
                  "cases"});
  for (const CoefficientEstimate& e : result.coefficients) {
    Row r{e.name, e.law, FormatNumber(e.published, 5), "", "-", "-", "-", "-"};
    switch (e.status) {
      case EstimateStatus::kFitted:
        r.fitted = FormatNumber(*e.value, 5);
        r.se = FormatNumber(*e.std_error, 3);
        r.ci = Interval(e.ci95);
        r.bci = Interval(e.bootstrap_ci95);
        r.cases = std::to_string(e.cases);
        break;
      case EstimateStatus::kNotIdentifiable:
        r.fitted = "not identifiable: " + e.reason;
        r.cases = std::to_string(e.cases);
        break;
      case EstimateStatus::kNotConverged:
        r.fitted = "not converged (" + e.termination + ")";
        r.cases = std::to_string(e.cases);
        break;
      case EstimateStatus::kNotRequested:
        r.fitted = "not fitted";
        break;
    }
    rows.push_back(r);
  }
  // Column widths; the "fitted" column of a not-identifiable row may be long,
  // so it is left unpadded when it is the widest.
  std::array<std::size_t, 8> w{};
  for (const Row& r : rows) {
    const std::array<const std::string*, 8> f = {&r.name, &r.law, &r.published, &r.fitted,
                                                 &r.se,   &r.ci,  &r.bci,       &r.cases};
    for (std::size_t i = 0; i < 8; ++i)
      if (i != 3 || f[i]->size() <= 12) w[i] = std::max(w[i], f[i]->size());
  }
  std::ostringstream os;
  for (const Row& r : rows) {
    const std::array<const std::string*, 8> f = {&r.name, &r.law, &r.published, &r.fitted,
                                                 &r.se,   &r.ci,  &r.bci,       &r.cases};
    if (r.fitted.size() > 12 && r.fitted.rfind("not ", 0) == 0) {
      os << std::left << std::setw(static_cast<int>(w[0])) << r.name << "  "
         << std::setw(static_cast<int>(w[1])) << r.law << "  " << std::setw(static_cast<int>(w[2]))
         << r.published << "  " << r.fitted << "  (cases " << r.cases << ")\n";
      continue;
    }
    for (std::size_t i = 0; i < 8; ++i) {
      os << std::left << std::setw(static_cast<int>(w[i])) << *f[i];
      os << (i + 1 < 8 ? "  " : "\n");
    }
  }
  os << "\n";
  for (const LawFitResult& law : result.laws) {
    os << "law " << law.law << ": " << law.termination;
    if (law.converged) {
      os << ", " << law.iterations << " iterations, sigma = " << FormatNumber(law.sigma, 4) << " ("
         << (law.whitened ? "whitened by per-case standard errors" : "unit weights") << "), "
         << law.cases_used.size() << " cases, dof " << law.dof;
    } else if (!law.message.empty()) {
      os << ": " << law.message;
    }
    if (!law.excluded.empty()) os << "; " << law.excluded.size() << " cases excluded";
    if (!law.note.empty()) os << "; " << law.note;
    os << "\n";
  }
  if (!result.outside_domain.empty()) {
    os << result.outside_domain.size() << " of " << result.cases_in
       << " cases left out (outside the validity domain):\n";
    for (const ExcludedCase& c : result.outside_domain) os << "  " << c.id << ": " << c.reason << "\n";
  }
  return os.str();
}

CoefficientSet FittedCoefficientSet(const FitChainResult& result, const CoefficientSet& start,
                                    const std::vector<CaseFeatures>& cases,
                                    const std::string& source) {
  // A copy of the start set: its material constants, its domain (widened
  // below) and its contact_height_shape, the Eq. 17 form the fitted b law is
  // a rate for (the features' b were made for it).
  CoefficientSet out = start;
  for (const CoefficientEstimate& e : result.coefficients)
    if (e.status == EstimateStatus::kFitted && e.value) out[e.id] = *e.value;
  out.source = source;
  // Envelope of the cases any law used.
  std::vector<std::string> used;
  for (const LawFitResult& law : result.laws)
    used.insert(used.end(), law.cases_used.begin(), law.cases_used.end());
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  bool first = true, all_have_l = true;
  auto widen = [](Range* r, double v, bool init) {
    if (init) {
      r->lo = r->hi = v;
    } else {
      r->lo = std::min(r->lo, v);
      r->hi = std::max(r->hi, v);
    }
  };
  bool first_l = true;
  for (const CaseFeatures& c : cases) {
    if (!std::binary_search(used.begin(), used.end(), c.id)) continue;
    widen(&out.domain.h0_m, c.impact.h0_m, first);
    widen(&out.domain.alpha0_deg, c.impact.alpha0_deg, first);
    widen(&out.domain.n0, c.impact.n0, first);
    widen(&out.domain.u0_m_per_s, c.impact.u0_m_per_s, first);
    first = false;
    if (c.impact.L_m) {
      widen(&out.domain.L_m, *c.impact.L_m, first_l);
      first_l = false;
    } else {
      all_have_l = false;
    }
  }
  if (!all_have_l || first_l) out.domain.L_m = start.domain.L_m;
  if (first) {  // no case used: keep the start envelope
    out.domain = start.domain;
  }
  // Covariance, block-diagonal per law, from each law's correlation and the
  // coefficients' standard errors.
  out.covariance.assign(kNumCoefficients * kNumCoefficients, 0.0);
  bool any = false;
  for (const LawFitResult& law : result.laws) {
    const auto& cs = law.coefficients;
    if (law.correlation.size() != cs.size()) continue;
    for (std::size_t a = 0; a < cs.size(); ++a)
      for (std::size_t b = 0; b < cs.size(); ++b) {
        if (!cs[a].std_error || !cs[b].std_error) continue;
        const double r = law.correlation[a][b];
        if (!std::isfinite(r)) continue;
        out.covariance[Index(cs[a].id) * kNumCoefficients + Index(cs[b].id)] =
            r * *cs[a].std_error * *cs[b].std_error;
        any = true;
      }
  }
  for (const auto& x : result.cross_covariance) {
    if (result.coefficients[Index(x.a)].status != EstimateStatus::kFitted ||
        result.coefficients[Index(x.b)].status != EstimateStatus::kFitted)
      continue;
    out.covariance[Index(x.a) * kNumCoefficients + Index(x.b)] = x.value;
    out.covariance[Index(x.b) * kNumCoefficients + Index(x.a)] = x.value;
  }
  if (!any) out.covariance.clear();
  // The u_m the fit used, per porosity (the mean of the cases' own u_m at
  // each n0), so that predictions use what the fit saw.
  std::map<double, std::pair<double, int>> um;
  for (const CaseFeatures& c : cases) {
    if (!std::binary_search(used.begin(), used.end(), c.id)) continue;
    if (!(std::isfinite(c.u_m_m_per_s) && c.u_m_m_per_s > 0)) continue;
    auto& [sum, n] = um[c.impact.n0];
    sum += c.u_m_m_per_s;
    ++n;
  }
  if (!um.empty()) {
    out.material.u_m_by_n0.clear();
    for (const auto& [n0, acc] : um) out.material.u_m_by_n0.emplace_back(n0, acc.first / acc.second);
    out.material.u_m_m_per_s = out.material.UmAt(0.45);
  }
  return out;
}

}  // namespace impactfit::fit
