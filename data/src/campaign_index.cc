#include "impactfit/data/campaign_index.h"

#include "impactfit/data/atomic_file.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {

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

}  // namespace impactfit::data
