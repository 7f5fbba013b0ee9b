// `impactfit export RUN.h5 [-o FILE] [--format csv|lammps-data|vtk]`:
// csv = the time series; lammps-data = the initial packing with velocities
// (atom_style sphere, units si) to replay the run in LAMMPS or LIGGGHTS;
// vtk = the initial packing as legacy VTK POLYDATA for ParaView.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/particle_export.h"

namespace impactfit::apps {
namespace {

struct ExportConfig {
  std::string input, output, format = "csv";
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
  std::filesystem::path out = cfg.output;
  if (!cfg.output_given) out = std::filesystem::path(cfg.input).replace_extension(ext);
  data::CheckOutputFile(cfg.output_given ? "-o" : "the default output", out, {cfg.input});
  const data::Dataset ds = data::ReadDataset(cfg.input);
  if (cfg.format == "csv") {
    data::WriteTimeSeriesCsv(out, ds.series);
    std::cout << out.string() << ": " << ds.series.t_s.size() << " samples\n";
    return 0;
  }
  if (!ds.packing)
    throw InputError(cfg.input + ": no initial_packing (only DEM datasets hold particles)");
  data::ParticleRows rows{ds.packing->positions_m, ds.packing->radii_m,
                          ds.packing->velocities_m_per_s};
  if (cfg.format == "vtk") {
    data::WriteVtkParticles(out, rows, "impactfit " + ds.id + " initial packing (t = 0)");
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
    data::WriteLammpsData(out, rows, box, ds.inputs.rho_s_kg_per_m3,
                          "impactfit " + ds.id + " initial packing (t = 0)");
  }
  std::cout << out.string() << ": " << rows.radii_m.size() << " particles\n";
  return 0;
}

}  // namespace

void AddExportCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<ExportConfig>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Export a dataset: time series (csv), initial packing (lammps-data, vtk)");
  cmd->add_option("input", cfg->input, "Dataset (HDF5)")->required();
  CLI::Option* output =
      cmd->add_option("-o,--output", cfg->output, "Output file (default: RUN.csv / .data / .vtk)");
  cmd->add_option("--format", cfg->format, "csv (default), lammps-data or vtk");
  cmd->callback([cfg, runner, output] {
    cfg->output_given = output->count() > 0;
    *runner = [cfg] { return RunExport(*cfg); };
  });
}

}  // namespace impactfit::apps
