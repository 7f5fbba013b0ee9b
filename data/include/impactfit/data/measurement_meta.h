// Metadata of a measured record: the sidecar file of `impactfit ingest
// --meta FILE` (a flat JSON object, or TOML read with toml++: tables only
// group keys, multi-line strings are text), merged with command-line flags.
//
// Keys (SI; the short name in parentheses is accepted too):
//   h0_m (h0), u0_m_per_s (u0), alpha0_deg (alpha0)       required
//   n0, or bulk_density_kg_per_m3 (bulk_density)           one required
//   rho_s_kg_per_m3 (rho_s)   grain density; required with bulk_density,
//                             else 2600 (paper Table 1) and said so
//   L_m (L), width_m (width), slope_deg (slope), D_m (D),
//   sampling_rate_Hz (sampling_rate)                       optional numbers
//   material, citation, id, notes                          optional text
//   source: "flume" (default) or "field"
// Unknown keys are errors (they are usually typos). The case inputs are
// checked with fit::ImpactCase::Validate, so the rules and messages are the
// same as for `predict`.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "impactfit/data/dataset.h"
#include "impactfit/core/error.h"

namespace impactfit::data {

struct MeasurementMetadata {
  std::optional<double> h0_m, u0_m_per_s, alpha0_deg, n0;
  std::optional<double> bulk_density_kg_per_m3, rho_s_kg_per_m3;
  std::optional<double> L_m, width_m, slope_deg, D_m, sampling_rate_Hz;
  std::string material, citation, id, notes;
  std::optional<DatasetSource> source;  // flume or field; default flume
  std::string origin;                   // the sidecar file, for messages ("" for flags)

  // Every missing required field and every value out of range, each as
  // "field = value; must be ..." or "missing field (meaning)".
  Violations Validate() const;
  // The case inputs; throws InputError (one line, every violation) if invalid.
  CaseInputs ToCaseInputs() const;
  // Every field given, as "meta.<key>" entries of a dataset configuration.
  ConfigMap ToConfig() const;
};

// Reads a sidecar: JSON when the file name ends in .json, TOML for .toml.
MeasurementMetadata ReadMetadataFile(const std::filesystem::path& path);
MeasurementMetadata ParseMetadataJson(std::string_view text, const std::string& name);
MeasurementMetadata ParseMetadataToml(std::string_view text, const std::string& name);

// `flags` (given on the command line) win over `file` field by field.
MeasurementMetadata MergeMetadata(const MeasurementMetadata& file,
                                  const MeasurementMetadata& flags);

}  // namespace impactfit::data
