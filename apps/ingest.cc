// `impactfit ingest`: a measured flume or field record (CSV + metadata) into
// an ImpactFit dataset (HDF5), with optional pre-processing.
#include "impactfit/data/ingest.h"

#include <filesystem>
#include <iostream>
#include <memory>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/measurement_meta.h"
#include "report.h"

namespace impactfit::apps {
namespace {

struct IngestConfig {
  bool quiet = false;  // --quiet (report.h)
  std::string csv, meta, output, id, source;
  std::string h0, u0, alpha0, n0, L, D, width, rho_s, bulk_density, slope, sampling_rate;
  std::string material, citation;
  std::string time_col, height_col, depth_col, velocity_col, time_unit, force_unit;
  std::vector<std::string> force_cols;
  bool keep_load_cells = false;
  std::string baseline_end, onset_k = "5", lowpass_hz, lowpass_order = "4", resample_dt;
  bool onset = false;
};

std::optional<double> Opt(const std::string& option, const std::string& text, Violations* v) {
  return ParseOptionalNumber(option, text, v);
}

int RunIngest(const IngestConfig& cfg) {
  Violations v;
  data::MeasurementMetadata flags;
  flags.h0_m = Opt("--h0", cfg.h0, &v);
  flags.u0_m_per_s = Opt("--u0", cfg.u0, &v);
  flags.alpha0_deg = Opt("--alpha0", cfg.alpha0, &v);
  flags.n0 = Opt("--n0", cfg.n0, &v);
  flags.L_m = Opt("--L", cfg.L, &v);
  flags.D_m = Opt("--D", cfg.D, &v);
  flags.width_m = Opt("--width", cfg.width, &v);
  flags.rho_s_kg_per_m3 = Opt("--rho-s", cfg.rho_s, &v);
  flags.bulk_density_kg_per_m3 = Opt("--bulk-density", cfg.bulk_density, &v);
  flags.slope_deg = Opt("--slope", cfg.slope, &v);
  flags.sampling_rate_Hz = Opt("--sampling-rate", cfg.sampling_rate, &v);
  flags.material = cfg.material;
  flags.citation = cfg.citation;
  flags.id = cfg.id;
  if (!cfg.source.empty()) {
    flags.source = data::ParseDatasetSource(cfg.source);
    if (!flags.source || (*flags.source != data::DatasetSource::kFlume &&
                          *flags.source != data::DatasetSource::kField))
      v.Add("--source = " + cfg.source + "; must be flume or field");
  }
  data::PreprocessOptions pre;
  pre.baseline_end_s = Opt("--baseline-end", cfg.baseline_end, &v);
  pre.detect_onset = cfg.onset;
  if (auto k = Opt("--onset-k", cfg.onset_k, &v)) pre.onset_k_sigma = *k;
  pre.lowpass_cutoff_Hz = Opt("--lowpass-hz", cfg.lowpass_hz, &v);
  if (auto o = Opt("--lowpass-order", cfg.lowpass_order, &v)) {
    if (*o != static_cast<double>(static_cast<int>(*o)))
      v.Add("--lowpass-order = " + cfg.lowpass_order + "; must be a whole number");
    else
      pre.lowpass_order = static_cast<int>(*o);
  }
  pre.resample_dt_s = Opt("--resample-dt", cfg.resample_dt, &v);
  v.Append(pre.Validate());
  try {
    std::vector<std::filesystem::path> inputs{cfg.csv};
    if (!cfg.meta.empty()) inputs.emplace_back(cfg.meta);
    data::CheckOutputFile("-o", cfg.output, inputs);
  } catch (const InputError& e) {
    v.Add(e.what());
  }
  v.ThrowIfAny();

  const data::MeasurementMetadata meta =
      cfg.meta.empty() ? flags : data::MergeMetadata(data::ReadMetadataFile(cfg.meta), flags);
  v.Append(meta.Validate());
  v.ThrowIfAny();

  data::MeasurementCsvOptions csv;
  csv.time_column = cfg.time_col;
  csv.force_columns = cfg.force_cols;
  csv.keep_load_cells = cfg.keep_load_cells;
  csv.height_column = cfg.height_col;
  csv.depth_column = cfg.depth_col;
  csv.velocity_column = cfg.velocity_col;
  csv.time_unit = cfg.time_unit;
  csv.force_unit = cfg.force_unit;
  csv.width_m = flags.width_m;
  v.Append(csv.Validate());
  v.ThrowIfAny();

  const data::Dataset ds = data::IngestMeasurement(cfg.csv, csv, meta, pre, cfg.output);
  std::ostream& out = TextOut(cfg.quiet);
  out << "ingested " << cfg.csv << " -> " << cfg.output << " (" << data::ToString(ds.source)
      << ", id " << ds.id << "): " << ds.series.t_s.size()
      << " samples, t = " << ds.series.t_s.front() << " .. " << ds.series.t_s.back()
      << " s; channels:";
  for (const auto& c : ds.series.channels) out << ' ' << c.name << " [" << c.unit << ']';
  out << "\n  steps:";
  for (const auto& p : ds.provenance) out << ' ' << p.step;
  out << '\n';
  return 0;
}

}  // namespace

void AddIngestCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<IngestConfig>();
  CLI::App* cmd = app.add_subcommand(
      "ingest", "Convert a measured force-time record (CSV) into an ImpactFit dataset (HDF5)");
  cmd->add_option("csv", cfg->csv, "Measured record (CSV: header row, one sample per row)")
      ->required();
  cmd->add_option("-o,--output", cfg->output, "Dataset to write (.h5)")->required();
  cmd->add_option("--meta", cfg->meta, "Metadata sidecar (.json or .toml); flags override it");
  cmd->add_option("--h0", cfg->h0, "Flow height h0 [m]");
  cmd->add_option("--u0", cfg->u0, "Impact velocity u0 [m/s]");
  cmd->add_option("--alpha0", cfg->alpha0, "Front inclination alpha0 [deg], (0, 90]");
  cmd->add_option("--n0", cfg->n0, "Porosity n0 [-] (or --bulk-density with --rho-s)");
  cmd->add_option("--bulk-density", cfg->bulk_density, "Bulk density rho [kg/m^3]");
  cmd->add_option("--rho-s", cfg->rho_s, "Grain density rho_s [kg/m^3] (default 2600)");
  cmd->add_option("--L", cfg->L, "Mass length L [m]");
  cmd->add_option("--D", cfg->D, "Mean grain diameter D [m]");
  cmd->add_option("--width", cfg->width,
                  "Channel width [m]: total forces (N, kN) are divided by it to give kN/m");
  cmd->add_option("--slope", cfg->slope, "Channel slope [deg]");
  cmd->add_option("--sampling-rate", cfg->sampling_rate, "Stated sampling rate [Hz] (checked)");
  cmd->add_option("--material", cfg->material, "Material description");
  cmd->add_option("--citation", cfg->citation, "Source or citation of the record");
  cmd->add_option("--source", cfg->source, "flume (default) or field");
  cmd->add_option("--id", cfg->id, "Dataset id (default: the file name)");
  cmd->add_option("--time-col", cfg->time_col, "Time column (default: guessed: t, time, t_ms ...)");
  cmd->add_option("--force-col", cfg->force_cols,
                  "Force column; repeat for several load cells (summed)")
      ->delimiter(',');
  cmd->add_flag("--keep-load-cells", cfg->keep_load_cells, "Keep each load cell beside the sum");
  cmd->add_option("--height-col", cfg->height_col, "Contact height on the wall h(t) [m]");
  cmd->add_option("--depth-col", cfg->depth_col, "Flow depth [m]");
  cmd->add_option("--velocity-col", cfg->velocity_col, "Flow velocity [m/s]");
  cmd->add_option("--force-unit", cfg->force_unit, "N, kN, N/m or kN/m (default: from the header)");
  cmd->add_option("--time-unit", cfg->time_unit, "s, ms or us (default: from the header)");
  cmd->add_option("--baseline-end", cfg->baseline_end,
                  "Tare: subtract the mean force of the samples before this time [s]");
  cmd->add_flag("--onset", cfg->onset,
                "Put t = 0 at the impact onset (first sustained crossing of k sigma)");
  cmd->add_option("--onset-k", cfg->onset_k, "k of the onset threshold (default 5)");
  cmd->add_option("--lowpass-hz", cfg->lowpass_hz, "Zero-phase Butterworth low-pass cut-off [Hz]");
  cmd->add_option("--lowpass-order", cfg->lowpass_order, "Butterworth order (default 4)");
  cmd->add_option("--resample-dt", cfg->resample_dt, "Resample to a uniform step [s]");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunIngest(*cfg); }; });
}

}  // namespace impactfit::apps
