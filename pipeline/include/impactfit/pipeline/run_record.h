// The run -> record contract: what a DEM run writes into its dataset beside
// the time series, and how the pipeline reads it back, in one place. The
// text in the files is the public format (docs/dataset-format.md):
//   /stop_reason        "time limit", "at rest" or "blow-up" (dem::ToString)
//   /config t_rest_s    the time from which the mass was at rest (at rest only)
//   /config u_m_m_per_s the compression-wave velocity the run was given
//   /config u_m_source  where that u_m comes from ("--um", "confined test ...")
// and a dataset's record for the fits (fit::ImpactRecord) is made here too.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "impactfit/data/dataset.h"
#include "impactfit/dem/engine.h"
#include "impactfit/fit/features_extract.h"

namespace impactfit::pipeline {

// The inverse of dem::ToString(StopReason); nullopt for any other text (a
// measured record has none).
std::optional<dem::StopReason> StopReasonFromString(std::string_view text);

struct RunRecord {
  std::optional<dem::StopReason> stop_reason;  // nullopt: not a DEM run
  std::optional<double> t_rest_s;
  std::optional<double> u_m_m_per_s;
  std::string u_m_source;  // recorded only with u_m

  bool BlewUp() const { return stop_reason == dem::StopReason::kBlowUp; }
};

// Writes the record's fields into the dataset (stop_reason and the config keys).
void WriteRunRecord(const RunRecord& record, data::Dataset* ds);
RunRecord ReadRunRecord(const data::Dataset& ds);

// The dataset's force-time record as the fits take it: inputs, t, f, h (when
// recorded), came to rest, t_rest and u_m (the dataset's own, else
// `default_u_m_m_per_s`). Throws InputError naming `file` without a scalar
// force channel.
fit::ImpactRecord ImpactRecordOf(const data::Dataset& ds, const std::filesystem::path& file,
                                 double default_u_m_m_per_s);

}  // namespace impactfit::pipeline
