#include "resolution_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "impactfit/core/format.h"

namespace impactfit::bench {
namespace {

constexpr std::array<QuantityInfo, kQuantityCount> kInfo{{
    {"f_max", "kN/m", "kN_per_m"},
    {"t_p", "s", "s"},
    {"T", "s", "s"},
    {"f_res", "kN/m", "kN_per_m"},
    {"h_res", "m", "m"},
    {"impulse", "kN s/m", "kNs_per_m"},
}};

// Mean and sample sd of the values present.
void Moments(const std::vector<double>& x, QuantityStats* s) {
  s->n = static_cast<int>(x.size());
  if (x.empty()) return;
  double sum = 0;
  for (double v : x) sum += v;
  const double m = sum / static_cast<double>(x.size());
  s->mean = m;
  if (x.size() < 2) return;
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  s->sd = std::sqrt(ss / static_cast<double>(x.size() - 1));
}

std::string PresetSuffix(const std::string& preset) {
  return preset == "paper" ? std::string() : " (" + preset + ")";
}

std::string RowLabel(const RunRecord& r) {
  return "D/h0 " + SettingLabel(r.d_over_h0) + PresetSuffix(r.preset) + " safety " + SettingLabel(r.time_step_safety) +
         " seed " + std::to_string(r.seed);
}

// Compares row `s` against the reference statistics `ref`.
void Judge(const QuantityStats& ref, bool is_reference, QuantityStats* s) {
  if (is_reference) {
    s->verdict = Verdict::kReference;
    if (s->mean) s->error_rel = 0.0;
    if (s->sd && s->mean && *s->mean != 0) s->sd_rel = *s->sd / std::abs(*s->mean);
    if (!s->mean) s->note = "no seed gave a value";
    return;
  }
  s->verdict = Verdict::kUnknown;
  if (!s->mean) {
    s->note = "no seed gave a value";
    return;
  }
  if (!ref.mean) {
    s->note = "the reference has no value";
    return;
  }
  if (*ref.mean == 0) {
    s->note = "the reference value is 0: no relative error";
    return;
  }
  const double scale = std::abs(*ref.mean);
  s->error_rel = (*s->mean - *ref.mean) / scale;
  if (s->sd) s->sd_rel = *s->sd / scale;
  if (!s->sd || !ref.sd) {
    s->note = !s->sd ? "one seed: scatter unknown" : "reference has one seed: scatter unknown";
    return;
  }
  const double se = std::sqrt(*s->sd * *s->sd / s->n + *ref.sd * *ref.sd / ref.n);
  s->combined_se = se;
  s->verdict = std::abs(*s->mean - *ref.mean) > 2.0 * se ? Verdict::kError : Verdict::kWithinScatter;
}

}  // namespace

const QuantityInfo& Info(Quantity q) { return kInfo[static_cast<std::size_t>(q)]; }
Quantity QuantityAt(std::size_t index) { return static_cast<Quantity>(index); }

const char* ToString(Verdict v) {
  switch (v) {
    case Verdict::kReference: return "reference";
    case Verdict::kWithinScatter: return "within scatter";
    case Verdict::kError: return "error";
    case Verdict::kUnknown: return "n/a";
  }
  return "n/a";
}

bool SameSetting(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

std::string SettingLabel(double x) {
  std::string s = Printf("%.3f", x);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

double SnapToFraction(double x) {
  if (!(std::isfinite(x) && x > 0)) return x;
  for (int q = 1; q <= 30; ++q) {
    const double p = std::round(x * q);
    if (p >= 1 && std::abs(x - p / q) <= 5e-4) return p / q;
  }
  return x;
}

std::vector<CaseTable> BuildTables(const std::vector<RunRecord>& runs, const StudyGrid& grid) {
  std::vector<CaseTable> tables;
  const double finest = grid.d_over_h0.empty()
                            ? 0.0
                            : *std::min_element(grid.d_over_h0.begin(), grid.d_over_h0.end());
  for (const std::string& name : grid.cases) {
    CaseTable t;
    t.case_name = name;
    t.reference_d_over_h0 = finest;
    t.reference_safety = grid.default_safety;
    // Group the runs of this case by (D/h0, safety).
    std::vector<std::vector<const RunRecord*>> groups;
    for (const RunRecord& r : runs) {
      if (r.case_name != name) continue;
      auto it = std::find_if(groups.begin(), groups.end(), [&r](const auto& g) {
        return g.front()->preset == r.preset && SameSetting(g.front()->d_over_h0, r.d_over_h0) &&
               SameSetting(g.front()->time_step_safety, r.time_step_safety);
      });
      if (it == groups.end()) groups.push_back({&r});
      else it->push_back(&r);
      for (std::size_t k = 0; k < kQuantityCount; ++k) {
        if (!r.notes[k].empty())
          t.notes.push_back(RowLabel(r) + ": " + Info(QuantityAt(k)).label + ": " + r.notes[k]);
        if (r.doubtful[k] && r.values[k]) ++t.doubtful_runs[k];
      }
    }
    for (const auto& g : groups) {
      TableRow row;
      const RunRecord& first = *g.front();
      row.preset = first.preset;
      row.d_over_h0 = first.d_over_h0;
      row.D_m = first.D_m;
      row.time_step_safety = first.time_step_safety;
      row.seeds = static_cast<int>(g.size());
      row.is_reference = row.preset == "paper" && SameSetting(row.d_over_h0, finest) &&
                         SameSetting(row.time_step_safety, grid.default_safety);
      const double n = static_cast<double>(g.size());
      for (const RunRecord* r : g) {
        row.particles += r->particles / n;
        row.steps += r->steps / n;
        row.wall_s += r->wall_s / n;
        row.ns_per_particle_step += r->ns_per_particle_step / n;
      }
      for (std::size_t k = 0; k < kQuantityCount; ++k) {
        std::vector<double> x;
        for (const RunRecord* r : g)
          if (r->values[k]) x.push_back(*r->values[k]);
        Moments(x, &row.q[k]);
      }
      t.rows.push_back(std::move(row));
    }
    std::sort(t.rows.begin(), t.rows.end(), [](const TableRow& a, const TableRow& b) {
      if (!SameSetting(a.d_over_h0, b.d_over_h0)) return a.d_over_h0 > b.d_over_h0;
      if (!SameSetting(a.time_step_safety, b.time_step_safety)) return a.time_step_safety < b.time_step_safety;
      return a.preset < b.preset;  // "paper" before "quick"
    });
    const auto ref = std::find_if(t.rows.begin(), t.rows.end(),
                                  [](const TableRow& r) { return r.is_reference; });
    t.has_reference = ref != t.rows.end();
    if (t.rows.empty()) {
      t.problem = "case " + name + ": no run finished; nothing to compare";
    } else if (!t.has_reference) {
      t.problem = "case " + name + ": the reference run (finest D/h0 = " + SettingLabel(finest) +
                  " at safety " + SettingLabel(grid.default_safety) +
                  ") is missing: no error is computed; run it (rerun the study, it resumes)";
    }
    for (TableRow& row : t.rows)
      for (std::size_t k = 0; k < kQuantityCount; ++k) {
        if (!t.has_reference) {
          row.q[k].verdict = Verdict::kUnknown;
          row.q[k].note = "no reference run";
          continue;
        }
        Judge(ref->q[k], row.is_reference, &row.q[k]);
      }
    tables.push_back(std::move(t));
  }
  return tables;
}

std::string FormatMarkdown(const CaseTable& t) {
  std::string out;
  out += "| D/h0 | D [m] | safety | seeds | particles | steps | wall s | ns/p-s |";
  for (std::size_t k = 0; k < kQuantityCount; ++k)
    out += std::string(" ") + Info(QuantityAt(k)).label + " err % (sd %) |";
  out += "\n|---:|---:|---:|---:|---:|---:|---:|---:|";
  for (std::size_t k = 0; k < kQuantityCount; ++k) out += "---|";
  out += '\n';
  for (const TableRow& r : t.rows) {
    out += "| " + SettingLabel(r.d_over_h0) + PresetSuffix(r.preset) + " | " + Printf("%.4g", r.D_m) + " | " +
           SettingLabel(r.time_step_safety) + " | " + std::to_string(r.seeds) + " | " +
           Printf("%.0f", r.particles) + " | " + Printf("%.0f", r.steps) + " | " +
           Printf("%.1f", r.wall_s) + " | " + Printf("%.1f", r.ns_per_particle_step) + " |";
    for (const QuantityStats& s : r.q) {
      std::string cell;
      if (s.mean) {
        cell = s.error_rel ? Printf("%+.2f", 100.0 * *s.error_rel) : std::string("?");
        cell += s.sd_rel ? " (" + Printf("%.2f", 100.0 * *s.sd_rel) + ")" : std::string(" (n/a)");
        switch (s.verdict) {
          case Verdict::kReference: cell += " ref"; break;
          case Verdict::kWithinScatter: cell += " ok"; break;
          case Verdict::kError: cell += " ERR"; break;
          case Verdict::kUnknown: cell += " n/a"; break;
        }
      }
      out += " " + cell + " |";
    }
    out += '\n';
  }
  out += "\nmarks: ok = within scatter, ERR = |mean - ref| > 2 x combined standard error of the "
         "two seed means, n/a = scatter unknown (one seed) or no reference; sd % = seed sd / "
         "|ref|; empty = not extracted\n";
  if (t.has_reference) {
    const auto ref = std::find_if(t.rows.begin(), t.rows.end(),
                                  [](const TableRow& r) { return r.is_reference; });
    out += "reference (D/h0 " + SettingLabel(ref->d_over_h0) + ", safety " +
           SettingLabel(ref->time_step_safety) + ", " + std::to_string(ref->seeds) + " seed(s)):";
    for (std::size_t k = 0; k < kQuantityCount; ++k) {
      const QuantityStats& s = ref->q[k];
      out += std::string(k ? "," : "") + " " + Info(QuantityAt(k)).label + " = ";
      out += s.mean ? Printf("%.5g", *s.mean) : std::string("-");
      if (s.sd) out += " +- " + Printf("%.2g", *s.sd);
      out += std::string(" ") + Info(QuantityAt(k)).unit;
    }
    out += '\n';
  }
  if (!t.problem.empty()) out += "problem: " + t.problem + '\n';
  std::string doubtful;
  for (std::size_t k = 0; k < kQuantityCount; ++k)
    if (t.doubtful_runs[k] > 0)
      doubtful += std::string(doubtful.empty() ? "" : ", ") + Info(QuantityAt(k)).label + " in " +
                  std::to_string(t.doubtful_runs[k]) + " run(s)";
  if (!doubtful.empty())
    out += "doubtful extractions (values used; the reasons are in runs.csv): " + doubtful + '\n';
  for (const std::string& n : t.notes) out += "note: " + n + '\n';
  return out;
}

}  // namespace impactfit::bench
