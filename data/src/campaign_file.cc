#include "impactfit/data/campaign_file.h"

#include <array>
#include <fstream>
#include <map>

#include "impactfit/core/error.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {

std::vector<CampaignCase> ReadCampaign(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file + ": cannot open campaign file");
  static constexpr std::array<const char*, 8> kColumns = {
      "id", "group", "h0_m", "alpha0_deg", "L_m", "n0", "u0_m_per_s", "tag"};
  std::map<std::string, std::size_t, std::less<>> col;
  std::vector<CampaignCase> cases;
  std::string raw;
  std::size_t line_no = 0;
  bool have_header = false;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string_view line = TrimLine(raw, line_no == 1);
    if (line.empty() || line.front() == '#') continue;
    const auto fields = SplitFields(line, ',');
    const std::string where = file + ":" + std::to_string(line_no);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) col[std::string(fields[i])] = i;
      for (const char* c : kColumns) {
        if (!col.contains(c))
          throw InputError(where + ": missing column \"" + c +
                           "\" (expected id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag)");
      }
      have_header = true;
      continue;
    }
    auto field = [&](const char* name) -> std::string_view {
      const std::size_t i = col.find(name)->second;
      return i < fields.size() ? fields[i] : std::string_view();
    };
    auto number = [&](const char* name) {
      const auto v = ParseFiniteDouble(field(name));
      if (!v)
        throw InputError(where + ": column " + name + ": \"" + std::string(field(name)) +
                         "\" is not a finite number");
      return *v;
    };
    CampaignCase c;
    c.id = std::string(field("id"));
    if (c.id.empty()) throw InputError(where + ": column id: empty");
    c.group = std::string(field("group"));
    c.h0_m = number("h0_m");
    c.alpha0_deg = number("alpha0_deg");
    c.L_m = number("L_m");
    c.n0 = number("n0");
    c.u0_m_per_s = number("u0_m_per_s");
    c.tag = std::string(field("tag"));
    for (const auto& other : cases) {
      if (other.id == c.id) throw InputError(where + ": duplicate case id \"" + c.id + "\"");
      if (!c.tag.empty() && other.tag == c.tag)
        throw InputError(where + ": duplicate tag \"" + c.tag + "\"");
    }
    cases.push_back(std::move(c));
  }
  if (!have_header) throw InputError(file + ": empty campaign file (no header row)");
  return cases;
}

const CampaignCase& FindCase(const std::vector<CampaignCase>& cases, const std::string& id_or_tag,
                             const std::filesystem::path& path) {
  for (const auto& c : cases)
    if (c.id == id_or_tag || (!c.tag.empty() && c.tag == id_or_tag)) return c;
  std::string known;
  if (!cases.empty()) known = " (ids " + cases.front().id + ".." + cases.back().id + ", tags T01..T19)";
  throw InputError("--case = " + id_or_tag + ": no such case in " + path.string() + known);
}

}  // namespace impactfit::data
