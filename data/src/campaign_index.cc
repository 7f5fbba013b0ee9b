#include "impactfit/data/campaign_index.h"

#include <fstream>

#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {
namespace {

constexpr std::size_t kColumns = 12;
constexpr const char* kColumnNames[kColumns] = {
    "id", "tag", "h0_m", "alpha0_deg", "u0_m_per_s", "n0", "L_m", "status",
    "wall_s", "f_max_kN_per_m", "f_res_kN_per_m", "file"};

// Splits one line into its cells, undoing CsvText's quoting; false on an
// unterminated quote or text after a closing quote.
bool SplitQuoted(std::string_view line, std::vector<std::string>* cells) {
  cells->clear();
  std::size_t i = 0;
  for (;;) {
    std::string cell;
    if (i < line.size() && line[i] == '"') {
      ++i;
      for (;;) {
        if (i >= line.size()) return false;
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            cell += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        cell += line[i++];
      }
      if (i < line.size() && line[i] != ',') return false;
    } else {
      const std::size_t end = std::min(line.find(',', i), line.size());
      cell = std::string(line.substr(i, end - i));
      i = end;
    }
    cells->push_back(std::move(cell));
    if (i >= line.size()) return true;
    ++i;  // the comma
  }
}

}  // namespace

void WriteCampaignIndex(const std::filesystem::path& path, const std::vector<CampaignIndexRow>& rows) {
  AtomicTextFile file(path);
  auto& out = file.stream();
  out << kCampaignIndexHeader << '\n';
  for (const auto& r : rows) {
    const CampaignCase& c = r.inputs;
    out << CsvText(c.id) << ',' << CsvText(c.tag) << ',' << CsvNumber(c.h0_m) << ',' << CsvNumber(c.alpha0_deg) << ','
        << CsvNumber(c.u0_m_per_s) << ',' << CsvNumber(c.n0) << ',' << CsvNumber(c.L_m) << ',' << CsvText(r.status) << ','
        << CsvNumber(r.wall_s) << ',' << CsvNumber(r.f_max_kN_per_m) << ',' << CsvNumber(r.f_res_kN_per_m) << ','
        << CsvText(r.file) << '\n';
  }
  file.Commit();
}

std::vector<CampaignIndexRow> ReadCampaignIndex(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file + ": cannot open campaign index");
  std::vector<CampaignIndexRow> rows;
  std::vector<std::string> cells;
  std::string raw;
  std::size_t line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string_view line = TrimLine(raw, line_no == 1);
    const std::string where = file + ":" + std::to_string(line_no);
    if (line_no == 1) {
      if (line != kCampaignIndexHeader)
        throw InputError(where + ": not a campaign index header (expected " +
                         std::string(kCampaignIndexHeader) + ")");
      continue;
    }
    if (line.empty()) continue;
    if (!SplitQuoted(line, &cells))
      throw InputError(where + ": unterminated or misplaced quote");
    if (cells.size() != kColumns)
      throw InputError(where + ": " + std::to_string(cells.size()) + " cells; the header has " +
                       std::to_string(kColumns));
    auto column = [&](std::size_t k) { return where + ": column " + kColumnNames[k]; };
    auto number = [&](std::size_t k, bool optional) -> std::optional<double> {
      double v = 0;
      switch (ParseNumber(cells[k], &v)) {
        case NumberStatus::kOk:
          return v;
        case NumberStatus::kEmpty:
          if (optional) return std::nullopt;
          throw InputError(column(k) + ": empty; must be a finite number");
        default:
          throw InputError(column(k) + ": \"" + cells[k] + "\" is not a finite number" +
                           (optional ? " (or empty when unknown)" : ""));
      }
    };
    CampaignIndexRow r;
    r.inputs.id = cells[0];
    if (const std::string why = CaseIdProblem(r.inputs.id); !why.empty())
      throw InputError(column(0) + " = \"" + r.inputs.id + "\": " + why);
    r.inputs.tag = cells[1];
    r.inputs.h0_m = *number(2, false);
    r.inputs.alpha0_deg = *number(3, false);
    r.inputs.u0_m_per_s = *number(4, false);
    r.inputs.n0 = *number(5, false);
    r.inputs.L_m = *number(6, false);
    r.status = cells[7];
    bool known = false;
    for (const auto s : kCampaignIndexStatuses) known = known || s == r.status;
    if (!known) {
      std::string list;
      for (const auto s : kCampaignIndexStatuses) list += (list.empty() ? "" : ", ") + std::string(s);
      throw InputError(column(7) + " = \"" + r.status + "\": unknown status (expected one of " + list + ")");
    }
    r.wall_s = number(8, true);
    r.f_max_kN_per_m = number(9, true);
    r.f_res_kN_per_m = number(10, true);
    r.file = cells[11];
    rows.push_back(std::move(r));
  }
  if (line_no == 0) throw InputError(file + ": empty campaign index (no header row)");
  return rows;
}

}  // namespace impactfit::data
