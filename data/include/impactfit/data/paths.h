// Where the packaged data files (coefficients, campaigns) are found, wherever
// the binary runs from: $IMPACTFIT_DATA_DIR, then <prefix>/share/impactfit
// beside an installed binary, then the source tree the build came from.
#pragma once

#include <filesystem>

namespace impactfit::data {

std::filesystem::path PackagedDataDir();
std::filesystem::path PublishedCoefficientsPath();  // coefficients/published.json
std::filesystem::path DefaultCampaignPath();        // campaigns/paper80.csv

}  // namespace impactfit::data
