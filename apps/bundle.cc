// `impactfit bundle RUNS -o DIR`: compact copies of a campaign's datasets,
// for keeping a campaign's records (in the repository, in a publication's
// supplement): every complete dataset of RUNS with its configuration, case,
// deposit and provenance, and of its time series only t_s, the force, the
// contact height and the kinetic energy (the channels the fits and the
// checks read), each value bit for bit the run's. The initial packing, the
// vector channels and the raw series are dropped; a provenance step
// "bundle" records what was kept.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/dataset.h"
#include "report.h"

namespace impactfit::apps {
namespace {
namespace fs = std::filesystem;

struct BundleConfig {
  bool quiet = false;  // --quiet (report.h)
  std::string runs, output;
};

int RunBundle(const BundleConfig& cfg) {
  const fs::path runs = cfg.runs;
  if (!fs::is_directory(runs)) throw InputError("RUNS = '" + cfg.runs + "'; must be a folder of datasets");
  const fs::path out = cfg.output;
  if (fs::exists(out) && fs::equivalent(out, runs))
    throw InputError("-o = '" + cfg.output + "'; must not be the RUNS folder itself");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(runs))
    if (e.is_regular_file() && e.path().extension() == ".h5") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError("RUNS = '" + cfg.runs + "': holds no dataset (.h5)");
  data::CheckOutputFolder("-o", out);
  fs::create_directories(out);
  const char* keep[] = {data::kForceChannel, data::kContactHeightChannel,
                        data::kKineticEnergyChannel};
  int written = 0, skipped = 0;
  for (const fs::path& f : files) {
    std::string why;
    if (!data::IsCompleteDataset(f, &why)) {
      std::cerr << "warning: skipped " << f.filename().string() << ": " << why << "\n";
      ++skipped;
      continue;
    }
    data::Dataset ds = data::ReadDataset(f);
    data::TimeSeries series;
    series.t_s = ds.series.t_s;
    std::string kept;
    for (const char* name : keep)
      if (const data::Channel* c = ds.series.Find(name)) {
        series.channels.push_back(*c);
        kept += (kept.empty() ? "" : " ") + std::string(name);
      }
    ds.series = std::move(series);
    ds.raw_series.reset();
    ds.packing.reset();
    ds.final_state.reset();
    data::ProvenanceStep step;
    step.step = "bundle";
    step.parameters["channels"] = kept;
    step.parameters["from_git_revision"] = ds.git_revision;
    step.parameters["from_created_utc"] = ds.created_utc;
    ds.provenance.push_back(step);
    data::WriteDataset(out / f.filename(), ds);
    ++written;
  }
  TextOut(cfg.quiet) << Printf("bundled %d dataset(s) into %s (%d skipped)\n", written,
                               out.string().c_str(), skipped);
  return skipped > 0 ? 1 : 0;
}

}  // namespace

void AddBundleCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<BundleConfig>();
  CLI::App* cmd = app.add_subcommand(
      "bundle",
      "Compact copies of a campaign's datasets (t, force, contact height, kinetic energy, "
      "configuration; no packing) for keeping its records");
  cmd->add_option("runs", cfg->runs, "Campaign output folder (its .h5 datasets)")->required();
  cmd->add_option("-o,--output", cfg->output, "Folder to write the compact datasets into")->required();
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunBundle(*cfg); }; });
}

}  // namespace impactfit::apps
