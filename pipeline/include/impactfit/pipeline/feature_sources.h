// Gathering per-case features from the command line's FILES_OR_DIRS: feature
// tables (.csv, as `impactfit extract` writes) are read as they are; datasets
// (.h5) have their features extracted; a folder contributes every .h5 and
// .csv file directly inside it (sorted by name, for reproducibility), except
// a campaign's index.csv.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "impactfit/fit/cross_validation.h"
#include "impactfit/fit/features.h"
#include "impactfit/fit/global_fit.h"
#include "impactfit/fit/law_fits.h"

namespace impactfit::pipeline {

std::vector<std::filesystem::path> ExpandInputs(const std::vector<std::string>& inputs);

struct ExtractionSettings {
  // u_m for datasets that do not record their own (config key
  // "u_m_m_per_s", written by the DEM campaign from its confined tests).
  double default_u_m_m_per_s = 0;
  std::string default_u_m_source;  // for the note, e.g. "published coefficients"
  // Throw InputError for a dataset whose run blew up (stop_reason "blow-up")
  // instead of extracting its record.
  bool refuse_blow_up = false;
  // Coefficients whose law values start each case's model fit (c1, c2, and T
  // where the post-peak window finds none); null: c1 = c2 = 1.
  const fit::CoefficientSet* law_start = nullptr;
  // The Eq. 17 form the per-case b is a rate for (--contact-height): b =
  // beta T (exponential) or beta t_bar (tbar).
  fit::ContactHeightShape contact_height_shape = fit::ContactHeightShape::kExponential;
};

// Per-case features of one dataset: its record through ExtractCaseFeatures.
fit::CaseFeatures ExtractDatasetFeatures(const std::filesystem::path& h5,
                                         const ExtractionSettings& settings);

// Throws InputError naming the file that fails.
std::vector<fit::CaseFeatures> LoadFeatures(const std::vector<std::filesystem::path>& files,
                                            const ExtractionSettings& settings);

// The force-time records behind `cases` (cases[i] from files[i], as
// LoadFeatures gives them), for cross-validation and the global fit. Every
// file must be a dataset (.h5) with a force channel; throws InputError naming
// the file otherwise. `default_u_m_m_per_s` stands in for cases without u_m.
struct CaseCurves {
  std::vector<fit::CaseRecord> records;
  std::vector<fit::GlobalFitCase> curves;
};
CaseCurves LoadCurves(const std::vector<std::filesystem::path>& files,
                      const std::vector<fit::CaseFeatures>& cases, double default_u_m_m_per_s,
                      const std::string& needed_by);

// The exit code of `fit` and `recalibrate`: 1 when a law's fit did not
// converge or when no coefficient at all could be fitted (printing the
// reason on stderr), else 0. A law the data cannot identify is a result.
int FitExitCode(const fit::FitChainResult& result);

}  // namespace impactfit::pipeline
