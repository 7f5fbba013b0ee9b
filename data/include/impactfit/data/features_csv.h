// Per-case features as CSV (`impactfit extract -o features.csv`, read back by
// `impactfit fit`). One row per case. Columns:
//   id, source, h0_m, alpha0_deg, u0_m_per_s, n0, L_m, D_m, rho_s_kg_per_m3,
//   u_m_m_per_s, at_rest (0/1), weight,
// then for each feature F of fit::CaseFeatures (f_p_kN_per_m, t_p_s, period_s,
// u_r_m_per_s, f_res_kN_per_m, h_res_m, h_res_star, k_res_star, t_bar_s,
// tp_over_tbar, b, c1, c2, impulse_kNs_per_m): F, F_se, F_quality
// (good/doubtful/missing). Empty cells are missing values (NaN). Units are in
// the column names.
#pragma once

#include <filesystem>
#include <vector>

#include "impactfit/fit/features.h"

namespace impactfit::data {

void WriteFeaturesCsv(const std::filesystem::path& path,
                      const std::vector<fit::CaseFeatures>& features);
std::vector<fit::CaseFeatures> ReadFeaturesCsv(const std::filesystem::path& path);

}  // namespace impactfit::data
