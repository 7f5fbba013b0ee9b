// The index of a campaign run (DIR/index.csv), rewritten atomically after
// every finished case. Columns: id, tag, h0_m, alpha0_deg, u0_m_per_s, n0,
// L_m, status ("done", "complete" = found complete by --resume, "failed",
// "blow-up", "pending", "running"), wall_s, f_max_kN_per_m, f_res_kN_per_m,
// file (relative to DIR); numbers empty when unknown, text CSV-quoted when
// it holds a comma or a quote.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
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

void WriteCampaignIndex(const std::filesystem::path& path, const std::vector<CampaignIndexRow>& rows);

}  // namespace impactfit::data
