// From a measured record to a dataset (`impactfit ingest`): the CSV table,
// its metadata and the optional pre-processing steps, each recorded as a
// provenance entry with its parameters. The processed signal is
// /time_series (what every later command reads); the signal as read (units
// already converted) is kept in /raw_time_series whenever a step changed it,
// so every step can be undone or redone differently.
//
// Steps, in this order, each optional (signal maths in fit/signal.h):
//   baseline_removal  tare: subtract the mean of the samples with
//                     t < baseline_end_s from every force channel
//   onset             t = 0 at the first sustained crossing of k sigma of
//                     that baseline (needs baseline_end_s); samples before
//                     the onset are dropped from the processed series
//   lowpass           zero-phase Butterworth of the force channels; needs a
//                     uniform step: a non-uniform record is resampled first
//   resample          every channel, linear interpolation onto a uniform step
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "impactfit/data/dataset.h"
#include "impactfit/data/measurement_csv.h"
#include "impactfit/data/measurement_meta.h"
#include "impactfit/core/error.h"

namespace impactfit::data {

struct PreprocessOptions {
  std::optional<double> baseline_end_s;  // pre-impact window t < this (file time, s)
  bool detect_onset = false;
  double onset_k_sigma = 5.0;
  int onset_sustain_samples = 5;
  std::optional<double> lowpass_cutoff_Hz;
  int lowpass_order = 4;
  std::optional<double> resample_dt_s;

  Violations Validate() const;
  ConfigMap ToConfig() const;  // "pre.<setting>" entries
};

// Builds the dataset (source flume or field from the metadata). Throws
// InputError naming what is wrong.
Dataset BuildMeasurementDataset(const MeasurementTable& table, const MeasurementMetadata& meta,
                                const PreprocessOptions& pre, const std::string& id);

// Reads the CSV (taking the width from the metadata when the options have
// none), builds the dataset and writes it atomically: on any error no
// output file is left behind.
Dataset IngestMeasurement(const std::filesystem::path& csv, MeasurementCsvOptions csv_options,
                          const MeasurementMetadata& meta, const PreprocessOptions& pre,
                          const std::filesystem::path& output);

}  // namespace impactfit::data
