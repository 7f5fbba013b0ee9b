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

struct ExtractionSettings {
  // u_m for datasets that do not record their own (config key
  // "u_m_m_per_s", written by the DEM campaign from its confined tests).
  double default_u_m_m_per_s = 0;
  std::string default_u_m_source;  // for the note, e.g. "published coefficients"
};

// Per-case features of one dataset: its record through ExtractCaseFeatures.
fit::CaseFeatures ExtractDatasetFeatures(const std::filesystem::path& h5,
                                         const ExtractionSettings& settings);

// Throws InputError naming the file that fails.
std::vector<fit::CaseFeatures> LoadFeatures(const std::vector<std::filesystem::path>& files,
                                            const ExtractionSettings& settings);

}  // namespace impactfit::apps
