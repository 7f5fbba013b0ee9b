#include "impactfit/data/campaign_file.h"

#include <charconv>
#include <set>

#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {

std::string CaseIdProblem(const std::string& id) {
  constexpr std::size_t kMax = 64;
  const std::string rule = "a case id is 1 to " + std::to_string(kMax) +
                           " of A-Z a-z 0-9 _ . -, not starting with '.', without \"..\" (it names the file "
                           "<id>.h5)";
  if (id.empty()) return "empty; " + rule;
  if (id.size() > kMax) return "too long; " + rule;
  for (const char ch : id) {
    const bool ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '.' || ch == '-';
    if (!ok) return "holds a character that is not allowed; " + rule;
  }
  if (id.front() == '.') return "starts with '.'; " + rule;
  if (id.find("..") != std::string::npos) return "holds \"..\"; " + rule;
  return "";
}

std::vector<CampaignCase> ReadCampaign(const std::filesystem::path& path) {
  std::vector<CampaignCase> cases;
  ReadCsvTable(path, "campaign file",
               {"id", "group", "h0_m", "alpha0_deg", "L_m", "n0", "u0_m_per_s", "tag"},
               "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag", [&cases](const CsvRow& row) {
                 CampaignCase c;
                 c.id = std::string(row.Field("id"));
                 if (const std::string why = CaseIdProblem(c.id); !why.empty())
                   throw InputError(row.where() + ": column id = \"" + c.id + "\": " + why);
                 c.group = std::string(row.Field("group"));
                 c.h0_m = row.Number("h0_m");
                 c.alpha0_deg = row.Number("alpha0_deg");
                 c.L_m = row.Number("L_m");
                 c.n0 = row.Number("n0");
                 c.u0_m_per_s = row.Number("u0_m_per_s");
                 c.tag = std::string(row.Field("tag"));
                 for (const auto& other : cases) {
                   if (other.id == c.id)
                     throw InputError(row.where() + ": duplicate case id \"" + c.id + "\"");
                   if (!c.tag.empty() && other.tag == c.tag)
                     throw InputError(row.where() + ": duplicate tag \"" + c.tag + "\"");
                 }
                 cases.push_back(std::move(c));
               });
  return cases;
}

std::string ShortestNumber(double x) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, x);
  return std::string(b, r.ptr);
}

void WriteCampaign(const std::filesystem::path& path, const std::vector<CampaignCase>& cases,
                   const std::vector<std::string>& comments, const CampaignExtraColumns& extra) {
  if (!extra.names.empty() && extra.cells.size() != cases.size())
    throw InputError("campaign file " + path.string() + ": " + std::to_string(extra.cells.size()) +
                     " rows of extra cells for " + std::to_string(cases.size()) + " cases");
  std::set<std::string> ids;
  for (const CampaignCase& c : cases) {
    if (const std::string why = CaseIdProblem(c.id); !why.empty())
      throw InputError("campaign file " + path.string() + ": case id \"" + c.id + "\": " + why);
    if (!ids.insert(c.id).second)
      throw InputError("campaign file " + path.string() + ": duplicate case id \"" + c.id + "\"");
  }
  AtomicTextFile file(path);
  std::ostream& out = file.stream();
  for (const std::string& line : comments) out << "# " << line << '\n';
  out << "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag";
  for (const std::string& n : extra.names) out << ',' << n;
  out << '\n';
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const CampaignCase& c = cases[i];
    out << c.id << ',' << c.group << ',' << ShortestNumber(c.h0_m) << ','
        << ShortestNumber(c.alpha0_deg) << ',' << ShortestNumber(c.L_m) << ','
        << ShortestNumber(c.n0) << ',' << ShortestNumber(c.u0_m_per_s) << ',' << c.tag;
    if (!extra.names.empty()) {
      if (extra.cells[i].size() != extra.names.size())
        throw InputError("campaign file " + path.string() + ": case " + c.id + " has " +
                         std::to_string(extra.cells[i].size()) + " extra cells for " +
                         std::to_string(extra.names.size()) + " columns");
      for (const std::string& cell : extra.cells[i]) out << ',' << cell;
    }
    out << '\n';
  }
  file.Commit();
}

const CampaignCase& FindCase(const std::vector<CampaignCase>& cases, const std::string& id_or_tag,
                             const std::filesystem::path& path, const std::string& option) {
  for (const auto& c : cases)
    if (c.id == id_or_tag || (!c.tag.empty() && c.tag == id_or_tag)) return c;
  std::string known;
  if (!cases.empty()) {
    known = " (ids " + cases.front().id + ".." + cases.back().id;
    std::string first_tag, last_tag;
    for (const auto& c : cases)
      if (!c.tag.empty()) {
        if (first_tag.empty()) first_tag = c.tag;
        last_tag = c.tag;
      }
    if (!first_tag.empty())
      known += first_tag == last_tag ? ", tag " + first_tag : ", tags " + first_tag + ".." + last_tag;
    known += ")";
  }
  throw InputError(option + " = " + id_or_tag + ": no such case in " + path.string() + known);
}

}  // namespace impactfit::data
