// Campaign files: one DEM case per row (data/campaigns/paper80.csv).
// Columns (header row, any order): id, group, h0_m, alpha0_deg, L_m, n0,
// u0_m_per_s, tag (Table 3 test T01-T19 or empty). '#' lines are comments.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace impactfit::data {

struct CampaignCase {
  std::string id;     // e.g. "C22"
  std::string group;  // A, B, C, D (docs/model.md §8)
  double h0_m = 0, alpha0_deg = 0, L_m = 0, n0 = 0, u0_m_per_s = 0;
  std::string tag;    // "T01".."T19" or empty
};

std::vector<CampaignCase> ReadCampaign(const std::filesystem::path& path);

// Finds a case by row id or Table 3 tag; throws InputError listing what exists.
const CampaignCase& FindCase(const std::vector<CampaignCase>& cases, const std::string& id_or_tag,
                             const std::filesystem::path& path);

}  // namespace impactfit::data
