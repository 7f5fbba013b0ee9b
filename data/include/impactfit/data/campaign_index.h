// The index of a campaign run (DIR/index.csv), rewritten atomically after
// every finished case. Columns: id, tag, h0_m, alpha0_deg, u0_m_per_s, n0,
// L_m, status ("done", "complete" = found complete by --resume, "failed",
// "blow-up", "pending", "running"), wall_s, f_max_kN_per_m, f_res_kN_per_m,
// file (relative to DIR); numbers empty when unknown, text CSV-quoted when
// it holds a comma or a quote (a quote doubled inside).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "impactfit/data/campaign_file.h"

namespace impactfit::data {

struct CampaignIndexRow {
  CampaignCase inputs;
  std::string status;
  std::optional<double> wall_s, f_max_kN_per_m, f_res_kN_per_m;
  std::string file;
};

inline constexpr const char* kCampaignIndexHeader =
    "id,tag,h0_m,alpha0_deg,u0_m_per_s,n0,L_m,status,wall_s,f_max_kN_per_m,f_res_kN_per_m,file";

// Every status a campaign writes.
inline constexpr std::array<std::string_view, 6> kCampaignIndexStatuses = {
    "done", "complete", "failed", "blow-up", "pending", "running"};

void WriteCampaignIndex(const std::filesystem::path& path, const std::vector<CampaignIndexRow>& rows);

// Reads an index as WriteCampaignIndex writes it (rows in file order;
// inputs.group is not in the index and stays empty). Throws InputError
// "file:line: ..." naming the column and what it accepts for: a first line
// other than kCampaignIndexHeader, a row with another number of cells or an
// unterminated quote, an id that is not a case id, a number that is neither
// empty (only wall_s, f_max_kN_per_m, f_res_kN_per_m) nor finite, a status
// not in kCampaignIndexStatuses; and for an unreadable or empty file.
std::vector<CampaignIndexRow> ReadCampaignIndex(const std::filesystem::path& path);

}  // namespace impactfit::data
