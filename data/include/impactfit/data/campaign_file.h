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

// Case ids name files (<id>.h5): 1 to 64 characters of [A-Za-z0-9_.-], not
// starting with '.' (so no path separator, no "..", no hidden file).
// ReadCampaign refuses any other id (InputError naming the file and line).
// Returns "" for a valid id, else why it is not.
std::string CaseIdProblem(const std::string& id);

std::vector<CampaignCase> ReadCampaign(const std::filesystem::path& path);

// Finds a case by row id or Table 3 tag; throws InputError listing what exists.
// `option` names the option that gave the name, for the message.
// Writes a campaign file that ReadCampaign (and so `impactfit campaign`)
// reads back: '#' comment lines first (`comments`, one per line, without the
// '#'), the header, one row per case; numbers as the shortest text that
// reads back as the same double. `extra` adds columns after the eight of a
// campaign (the reader ignores them): names, and per case one cell per name.
// Through AtomicTextFile (whole or nothing). Throws InputError for a case id
// that CaseIdProblem refuses, a duplicate id, or extra cells that do not
// match the names.
struct CampaignExtraColumns {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> cells;  // one row per case
};
void WriteCampaign(const std::filesystem::path& path, const std::vector<CampaignCase>& cases,
                   const std::vector<std::string>& comments = {},
                   const CampaignExtraColumns& extra = {});

// The shortest decimal text that reads back as `x` (std::to_chars).
std::string ShortestNumber(double x);

const CampaignCase& FindCase(const std::vector<CampaignCase>& cases, const std::string& id_or_tag,
                             const std::filesystem::path& path, const std::string& option = "--case");

}  // namespace impactfit::data
