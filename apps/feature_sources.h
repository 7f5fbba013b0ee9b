// Gathering per-case features from the command line's FILES_OR_DIRS: feature
// tables (.csv, as `impactfit extract` writes) are read as they are; datasets
// (.h5) have their features extracted; a folder contributes every .h5 and
// .csv file directly inside it (sorted by name, for reproducibility).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "impactfit/fit/features.h"

namespace impactfit::apps {

std::vector<std::filesystem::path> ExpandInputs(const std::vector<std::string>& inputs);

// Throws InputError naming the file that fails.
std::vector<fit::CaseFeatures> LoadFeatures(const std::vector<std::filesystem::path>& files);

}  // namespace impactfit::apps
