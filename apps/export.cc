// `impactfit export RUN.h5 [-o FILE] [--format csv|lammps-data|vtk]
// [--state initial|final]`: csv = the time series, every channel (vector
// channels one column per component); lammps-data = the grains with their
// velocities (atom_style sphere, units si) to replay the run in LAMMPS or
// LIGGGHTS; vtk = the grains as legacy VTK POLYDATA for ParaView. The grains
// are the initial packing (t = 0) or, with --state final, the state at the
// end of the run.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/particle_export.h"
#include "impactfit/data/text_table.h"
#include "report.h"

namespace impactfit::apps {
namespace {

struct ExportConfig {
  bool quiet = false;  // --quiet (report.h)
  std::string input, output, format = "csv", state = "initial";
  bool output_given = false;
};

std::optional<double> ConfigNumber(const data::Dataset& ds, const char* key) {
  const auto it = ds.config.find(key);
  if (it == ds.config.end()) return std::nullopt;
  if (const auto* d = std::get_if<double>(&it->second)) return *d;
  return std::nullopt;
}

int RunExport(const ExportConfig& cfg) {
  const char* ext = nullptr;
  if (cfg.format == "csv") ext = ".csv";
  else if (cfg.format == "lammps-data") ext = ".data";
  else if (cfg.format == "vtk") ext = ".vtk";
  else
    throw InputError("--format = '" + cfg.format + "'; must be csv, lammps-data or vtk");
  if (cfg.state != "initial" && cfg.state != "final")
    throw InputError("--state = '" + cfg.state + "'; must be initial or final");
  std::filesystem::path out = cfg.output;
  if (!cfg.output_given) out = std::filesystem::path(cfg.input).replace_extension(ext);
  data::CheckOutputFile(cfg.output_given ? "-o" : "the default output", out, {cfg.input});
  const data::Dataset ds = data::ReadDataset(cfg.input);
  if (cfg.format == "csv") {
    data::WriteTimeSeriesCsv(out, ds.series);
    TextOut(cfg.quiet) << out.string() << ": " << ds.series.t_s.size() << " samples\n";
    return 0;
  }
  const bool want_final = cfg.state == "final";
  const std::optional<data::ParticleState>& state = want_final ? ds.final_state : ds.packing;
  if (!state) {
    if (want_final)
      throw InputError(cfg.input +
                       ": no final_state (DEM datasets hold it when written by this version "
                       "of simulate; rerun the case, or export --state initial)");
    throw InputError(cfg.input + ": no initial_packing (only DEM datasets hold particles)");
  }
  data::ParticleRows rows{state->positions_m, state->radii_m, state->velocities_m_per_s};
  const std::string title =
      "impactfit " + ds.id +
      (want_final ? " final state (t = " + data::CsvNumber(state->time_s) + " s)"
             : std::string(" initial packing (t = 0)"));
  if (cfg.format == "vtk") {
    data::WriteVtkParticles(out, rows, title);
  } else {
    // The box holds the channel: from the rearmost grain surface to the
    // obstacle (x = 0), the side walls (0, b), the base to the obstacle top.
    data::LammpsBox box;
    box.lo_m = {0, 0, 0};
    box.hi_m = {0, 0, 0};
    for (std::size_t i = 0; i < rows.radii_m.size(); ++i) {
      const auto& x = rows.positions_m[i];
      const double r = rows.radii_m[i];
      for (std::size_t k = 0; k < 3; ++k) {
        box.lo_m[k] = std::min(box.lo_m[k], x[k] - r);
        box.hi_m[k] = std::max(box.hi_m[k], x[k] + r);
      }
    }
    if (const auto b = ConfigNumber(ds, "channel_width_m")) box.hi_m[1] = std::max(box.hi_m[1], *b);
    if (const auto h = ConfigNumber(ds, "obstacle_height_m")) box.hi_m[2] = std::max(box.hi_m[2], *h);
    data::WriteLammpsData(out, rows, box, ds.inputs.rho_s_kg_per_m3, title);
  }
  TextOut(cfg.quiet) << out.string() << ": " << rows.radii_m.size() << " particles\n";
  return 0;
}

}  // namespace

void AddExportCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<ExportConfig>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Export a dataset: time series (csv), grains (lammps-data, vtk)");
  cmd->add_option("input", cfg->input, "Dataset (HDF5)")->required();
  CLI::Option* output =
      cmd->add_option("-o,--output", cfg->output, "Output file (default: RUN.csv / .data / .vtk)");
  cmd->add_option("--format", cfg->format, "csv (default), lammps-data or vtk");
  cmd->add_option("--state", cfg->state,
                  "lammps-data, vtk: initial (the packing at t = 0, default) or final (the "
                  "grains at the end of the run)");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner, output] {
    cfg->output_given = output->count() > 0;
    *runner = [cfg] { return RunExport(*cfg); };
  });
}

}  // namespace impactfit::apps
