#include "impactfit/data/case_table.h"

#include <cmath>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string_view>

#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {
namespace {

struct InputColumn {
  const char* name;
  bool required;
  const char* range;  // the accepted values, for messages
};

// Ranges as ImpactCase::Validate checks them.
constexpr InputColumn kInputColumns[] = {
    {"h0_m", true, "a number > 0 (flow height, m)"},
    {"alpha0_deg", true, "a number in (0, 90] (front inclination from the horizontal, deg)"},
    {"n0", true, "a number in (0, 1) (porosity)"},
    {"u0_m_per_s", true, "a number > 0 (impact velocity, m/s)"},
    {"L_m", false, "a number > 0 (mass length, m), or empty"},
    {"D_m", false, "a number > 0 (mean grain diameter, m), or empty"},
};
constexpr const char* kAccepted =
    "id, h0_m, alpha0_deg, L_m, D_m, n0, u0_m_per_s (group and tag are ignored)";
constexpr std::size_t kMaxMessages = 20;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class Problems {
 public:
  void Add(std::string m) {
    ++count_;
    if (count_ <= kMaxMessages) v_.Add(std::move(m));
  }
  void ThrowIfAny() {
    if (count_ > kMaxMessages)
      v_.Add(std::to_string(count_ - kMaxMessages) + " more problems in the case table not shown");
    v_.ThrowIfAny();
  }

 private:
  Violations v_;
  std::size_t count_ = 0;
};

std::string Row(const CsvRow& row, std::string_view id) {
  return id.empty() ? row.where() : row.where() + " (id " + std::string(id) + ")";
}

std::string Validity(const fit::ValidityReport& r) {
  if (r.AnyFail()) return "outside";
  return r.AnyUnknown() ? "inside_where_checked" : "inside";
}

std::string Conditions(const fit::ValidityReport& r, fit::ConditionStatus status) {
  std::string s;
  for (const auto& c : r.conditions) {
    if (c.status != status) continue;
    if (!s.empty()) s += "; ";
    s += status == fit::ConditionStatus::kFail ? c.expression : c.name;
  }
  return s;
}

}  // namespace

std::vector<CaseTableRow> ReadCaseTable(const std::filesystem::path& path) {
  std::vector<CaseTableRow> rows;
  Problems problems;
  const auto on_header = [](const std::vector<std::string>& names, const std::string& where) {
    for (const auto& n : names) {
      bool known = n == "id" || n == "group" || n == "tag";
      for (const auto& c : kInputColumns) known = known || n == c.name;
      if (!known)
        throw InputError(where + ": column \"" + n + "\" is not a case-table column (accepted: " +
                         kAccepted + ")");
    }
  };
  ReadCsvTable(
      path, "case table", {"h0_m", "alpha0_deg", "n0", "u0_m_per_s"},
      "id,h0_m,alpha0_deg,L_m,D_m,n0,u0_m_per_s; a campaign file is accepted",
      [&](const CsvRow& row) {
        CaseTableRow r;
        r.id = std::string(row.Field("id"));
        r.where = Row(row, r.id);
        std::optional<double> values[std::size(kInputColumns)];
        for (std::size_t i = 0; i < std::size(kInputColumns); ++i) {
          const InputColumn& c = kInputColumns[i];
          const std::string_view text = row.Field(c.name);
          double v = 0;
          switch (ParseNumber(text, &v)) {
            case NumberStatus::kOk:
              values[i] = v;
              break;
            case NumberStatus::kEmpty:
              if (c.required)
                problems.Add(r.where + ": column " + c.name + ": empty; must be " + c.range);
              break;
            case NumberStatus::kNotANumber:
            case NumberStatus::kNotFinite:
              problems.Add(r.where + ": column " + c.name + " = '" + std::string(text) +
                           "': not a finite number; must be " + c.range);
              break;
          }
        }
        r.h0_m = values[0].value_or(kNaN);
        r.alpha0_deg = values[1].value_or(kNaN);
        r.n0 = values[2].value_or(kNaN);
        r.u0_m_per_s = values[3].value_or(kNaN);
        r.L_m = values[4];
        r.D_m = values[5];
        rows.push_back(std::move(r));
      },
      on_header);
  problems.ThrowIfAny();
  if (rows.empty()) throw InputError(path.string() + ": case table without a row (only a header)");
  return rows;
}

std::vector<std::string> PredictionTableColumns(bool with_band) {
  std::vector<std::string> c = {
      "id",          "h0_m",          "alpha0_deg",     "L_m",        "D_m",
      "n0",          "u0_m_per_s",    "rho_kg_per_m3",  "u_m_m_per_s", "Fr0",
      "t_bar_s",     "T_s",           "t_p_s",          "f_p_kN_per_m", "t_p_first_s",
      "f_res_kN_per_m", "h_res_m",    "h_res_star",     "k_res_star", "u_r_m_per_s",
      "c_n",         "b",             "c1",             "c2",         "impulse_kNs_per_m",
      "t_end_s",     "dt_s"};
  if (with_band)
    for (const char* k : {"band_level_percent", "f_p_kN_per_m_lo", "f_p_kN_per_m_hi",
                          "impulse_kNs_per_m_lo", "impulse_kNs_per_m_hi", "f_res_kN_per_m_lo",
                          "f_res_kN_per_m_hi", "band_note"})
      c.emplace_back(k);
  for (const char* k : {"validity", "validity_failed", "validity_unknown", "note"})
    c.emplace_back(k);
  return c;
}

namespace {

void Table(std::ostream& out, const std::vector<CaseTableRow>& cases,
           const std::vector<fit::CasePrediction>& predictions, bool with_band) {
  const auto columns = PredictionTableColumns(with_band);
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << '\n';
  for (std::size_t r = 0; r < predictions.size(); ++r) {
    const fit::CasePrediction& p = predictions[r];
    const fit::ImpactCase& c = p.impact;
    std::vector<std::string> cells = {CsvText(cases.at(r).id),
                                      CsvNumber(c.h0_m),
                                      CsvNumber(c.alpha0_deg),
                                      CsvNumber(c.L_m),
                                      CsvNumber(c.D_m),
                                      CsvNumber(c.n0),
                                      CsvNumber(c.u0_m_per_s),
                                      CsvNumber(c.BulkDensity()),
                                      CsvNumber(p.u_m_m_per_s),
                                      CsvNumber(c.Froude())};
    const auto& s = p.summary;
    const auto val = [&s](double fit::PredictionSummary::*m) {
      return s ? CsvNumber((*s).*m) : std::string();
    };
    for (auto m : {&fit::PredictionSummary::t_bar_s, &fit::PredictionSummary::period_s,
                   &fit::PredictionSummary::t_p_s, &fit::PredictionSummary::f_p_kN_per_m,
                   &fit::PredictionSummary::t_p_first_s, &fit::PredictionSummary::f_res_kN_per_m,
                   &fit::PredictionSummary::h_res_m, &fit::PredictionSummary::h_res_star,
                   &fit::PredictionSummary::k_res_star, &fit::PredictionSummary::u_r_m_per_s,
                   &fit::PredictionSummary::c_n, &fit::PredictionSummary::b,
                   &fit::PredictionSummary::c1, &fit::PredictionSummary::c2,
                   &fit::PredictionSummary::impulse_kNs_per_m, &fit::PredictionSummary::t_end_s})
      cells.push_back(val(m));
    cells.push_back(CsvNumber(p.dt_s));
    if (with_band) {
      const auto& b = p.band;
      const auto bv = [&b](double fit::PredictionBand::*m) {
        return b ? CsvNumber((*b).*m) : std::string();
      };
      cells.push_back(b ? CsvNumber(b->level * 100.0) : std::string());
      for (auto m : {&fit::PredictionBand::f_p_lo, &fit::PredictionBand::f_p_hi,
                     &fit::PredictionBand::impulse_lo, &fit::PredictionBand::impulse_hi,
                     &fit::PredictionBand::f_res_lo, &fit::PredictionBand::f_res_hi})
        cells.push_back(bv(m));
      cells.push_back(b ? CsvText(b->note) : std::string());
    }
    cells.push_back(Validity(p.validity));
    cells.push_back(CsvText(Conditions(p.validity, fit::ConditionStatus::kFail)));
    cells.push_back(CsvText(Conditions(p.validity, fit::ConditionStatus::kUnknown)));
    cells.push_back(CsvText(p.undefined));
    for (std::size_t i = 0; i < cells.size(); ++i) out << (i ? "," : "") << cells[i];
    out << '\n';
  }
}

}  // namespace

void WritePredictionTable(const std::filesystem::path& path, const std::vector<CaseTableRow>& cases,
                          const std::vector<fit::CasePrediction>& predictions, bool with_band) {
  if (cases.size() != predictions.size())
    throw std::logic_error("WritePredictionTable: one prediction per case row");
  if (path == "-") {
    Table(std::cout, cases, predictions, with_band);
    std::cout.flush();
    return;
  }
  AtomicTextFile file(path);
  Table(file.stream(), cases, predictions, with_band);
  file.Commit();
}

}  // namespace impactfit::data
