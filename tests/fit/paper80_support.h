// Test support: the 80-case design (data/campaigns/paper80.csv) as impact
// cases and the published coefficient set, both read through data/.
#pragma once

#include <vector>

#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/loading_function.h"

namespace impactfit::fit::testing {

inline std::vector<ImpactCase> Paper80Cases() {
  std::vector<ImpactCase> out;
  for (const data::CampaignCase& c : data::ReadCampaign(data::DefaultCampaignPath())) {
    ImpactCase k;
    k.h0_m = c.h0_m;
    k.alpha0_deg = c.alpha0_deg;
    k.u0_m_per_s = c.u0_m_per_s;
    k.n0 = c.n0;
    k.L_m = c.L_m;
    out.push_back(k);
  }
  return out;
}

inline const CoefficientSet& Published() {
  static const CoefficientSet set = data::ReadCoefficientFile(data::PublishedCoefficientsPath()).set;
  return set;
}

}  // namespace impactfit::fit::testing
