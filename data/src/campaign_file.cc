#include "impactfit/data/campaign_file.h"

#include "impactfit/core/error.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {

std::vector<CampaignCase> ReadCampaign(const std::filesystem::path& path) {
  std::vector<CampaignCase> cases;
  ReadCsvTable(path, "campaign file",
               {"id", "group", "h0_m", "alpha0_deg", "L_m", "n0", "u0_m_per_s", "tag"},
               "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag", [&cases](const CsvRow& row) {
                 CampaignCase c;
                 c.id = std::string(row.Field("id"));
                 if (c.id.empty()) throw InputError(row.where() + ": column id: empty");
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

const CampaignCase& FindCase(const std::vector<CampaignCase>& cases, const std::string& id_or_tag,
                             const std::filesystem::path& path) {
  for (const auto& c : cases)
    if (c.id == id_or_tag || (!c.tag.empty() && c.tag == id_or_tag)) return c;
  std::string known;
  if (!cases.empty()) known = " (ids " + cases.front().id + ".." + cases.back().id + ", tags T01..T19)";
  throw InputError("--case = " + id_or_tag + ": no such case in " + path.string() + known);
}

}  // namespace impactfit::data
