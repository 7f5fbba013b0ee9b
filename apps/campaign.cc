// `impactfit campaign FILE.csv [--preset P] [--cases ID,...] -o DIR [--jobs N]
// [--resume]`: runs the cases of a campaign file, one dataset per case
// (DIR/<id>.h5, written atomically) and an index (DIR/index.csv, rewritten
// atomically after every case), with a one-line summary per finished case.
//
// --jobs N runs N cases at once, each engine with max(1, cores/N) threads
// unless --threads is given. --resume skips the cases whose file passes
// data::IsCompleteDataset() (a file without the completeness mark, e.g. one
// cut short, is run again; so is a complete file whose run blew up); stale
// temporary files of the selected cases are removed. Without --resume every selected case is run and its file replaced.
// Every case is planned (validated) before anything runs, so bad input stops
// the command with exit 2 and writes nothing.
//
// The compression-wave velocity u_m (the confined test per porosity, owned
// by `wave-speed`) is recorded in every case's config as u_m_m_per_s only
// when given with --um, for now.
#include <algorithm>
#include <atomic>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "campaign.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/campaign_index.h"
#include "impactfit/data/dataset.h"
#include "sim_options.h"
#include "simulation.h"

namespace impactfit::apps {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::optional<double> ProvenanceNumber(const data::Dataset& ds, const char* key) {
  for (const auto& p : ds.provenance) {
    const auto it = p.parameters.find(key);
    if (it != p.parameters.end())
      if (const auto* d = std::get_if<double>(&it->second)) return *d;
  }
  return std::nullopt;
}

void RemoveStaleTemps(const fs::path& dir, const std::string& file) {
  const std::string prefix = "." + file + ".tmp.";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) fs::remove(e.path(), ec);
  }
}

}  // namespace

int RunCampaign(const CampaignConfig& cfg) {
  Violations v;
  const fs::path campaign_path(cfg.file);
  const std::vector<data::CampaignCase> all = data::ReadCampaign(campaign_path);
  std::vector<data::CampaignCase> selected;
  if (cfg.cases.empty()) {
    selected = all;
  } else {
    std::set<std::string> seen;
    for (const std::string& key : SplitList(cfg.cases)) {
      try {
        const data::CampaignCase& c = data::FindCase(all, key, campaign_path);
        if (seen.insert(c.id).second) selected.push_back(c);
      } catch (const InputError& e) {
        v.Add(e.what());
      }
    }
    if (selected.empty() && v.empty()) v.Add("--cases = '" + cfg.cases + "': no case named");
  }
  long long jobs = 0;
  try {
    std::size_t used = 0;
    jobs = std::stoll(cfg.jobs, &used);
    if (used != cfg.jobs.size() || jobs < 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    v.Add("--jobs = '" + cfg.jobs + "': must be an integer >= 1");
    jobs = 1;
  }
  SimulationRequest base;
  ApplyRunOptions(cfg.run, &base, &v);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  if (cfg.run.threads.empty())
    base.threads = std::max(1, static_cast<int>(cores) / static_cast<int>(jobs));
  v.ThrowIfAny();

  // Plan every case first: all input errors before any run.
  std::vector<SimulationPlan> plans;
  for (const auto& c : selected) {
    SimulationRequest q = base;
    q.id = c.id;
    q.tag = c.tag;
    q.h0_m = c.h0_m;
    q.alpha0_deg = c.alpha0_deg;
    q.u0_m_per_s = c.u0_m_per_s;
    q.n0 = c.n0;
    q.L_m = c.L_m;
    try {
      plans.push_back(PlanSimulation(q));
    } catch (const InputError& e) {
      std::stringstream lines(e.what());
      std::string line;
      while (std::getline(lines, line)) v.Add("case " + c.id + ": " + line);
    }
  }
  v.ThrowIfAny();

  const fs::path dir(cfg.output);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw InputError("-o = " + cfg.output + ": cannot create the folder");
  const fs::path index_path = dir / "index.csv";

  std::vector<data::CampaignIndexRow> rows(selected.size());
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < selected.size(); ++i) {
    rows[i].inputs = selected[i];
    rows[i].file = selected[i].id + ".h5";
    rows[i].status = "pending";
    const fs::path path = dir / rows[i].file;
    std::string why;
    if (cfg.resume && data::IsCompleteDataset(path, &why)) {
      rows[i].status = "complete";
      try {
        const data::Dataset ds = data::ReadDataset(path);
        rows[i].wall_s = ProvenanceNumber(ds, "wall_s");
        rows[i].f_max_kN_per_m = ProvenanceNumber(ds, "f_max_kN_per_m");
        rows[i].f_res_kN_per_m = ProvenanceNumber(ds, "f_res_kN_per_m");
        if (ds.stop_reason == "blow-up") rows[i].status = "pending";  // run it again
      } catch (const std::exception&) {
        rows[i].status = "pending";
      }
    }
    if (rows[i].status == "pending") {
      RemoveStaleTemps(dir, rows[i].file);
      todo.push_back(i);
    }
  }
  std::cout << "campaign " << campaign_path.filename().string() << ": " << selected.size()
            << " cases, " << (selected.size() - todo.size()) << " already complete, "
            << todo.size() << " to run; preset " << base.preset << ", " << jobs << " job(s) x "
            << base.threads << " thread(s)\n"
            << std::flush;
  data::WriteCampaignIndex(index_path, rows);

  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::size_t finished = 0;
  int failures = 0;
  auto worker = [&]() {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= todo.size()) return;
      const std::size_t i = todo[k];
      {
        std::lock_guard<std::mutex> lock(mutex);
        rows[i].status = "running";
      }
      std::string line, status;
      try {
        const SimulationOutput out = RunSimulation(plans[i], {});
        data::WriteDataset(dir / rows[i].file, out.dataset);
        const SimulationSummary& s = out.summary;
        status = s.stop_reason == "blow-up" ? "blow-up" : "done";
        std::ostringstream o;
        o << rows[i].inputs.id << (rows[i].inputs.tag.empty() ? "" : " (" + rows[i].inputs.tag + ")")
          << ": " << status << ", " << s.stop_reason << " at "
          << static_cast<double>(s.steps) * s.dt_s << " s, " << s.particles << " particles, wall " << s.wall_s
          << " s; f_max = " << s.f_max_kN_per_m << " kN/m at " << s.t_max_s
          << " s, f_res = " << s.f_res_kN_per_m << " kN/m, h_res = " << s.h_res_m << " m";
        line = o.str();
        std::lock_guard<std::mutex> lock(mutex);
        rows[i].wall_s = s.wall_s;
        rows[i].f_max_kN_per_m = s.f_max_kN_per_m;
        rows[i].f_res_kN_per_m = s.f_res_kN_per_m;
      } catch (const std::exception& e) {
        status = "failed";
        line = rows[i].inputs.id + ": failed: " + e.what();
      }
      std::lock_guard<std::mutex> lock(mutex);
      rows[i].status = status;
      if (status != "done") ++failures;
      ++finished;
      std::cout << "[" << finished << "/" << todo.size() << "] " << line << '\n' << std::flush;
      try {
        data::WriteCampaignIndex(index_path, rows);
      } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << '\n';
        ++failures;
      }
    }
  };
  std::vector<std::thread> team;
  const std::size_t n_threads = std::min<std::size_t>(static_cast<std::size_t>(jobs), todo.size());
  for (std::size_t t = 0; t < n_threads; ++t) team.emplace_back(worker);
  for (auto& t : team) t.join();
  std::cout << "index: " << index_path.string() << "\n";
  if (failures > 0) {
    std::cerr << "error: " << failures << " case(s) failed or blew up; see " << index_path.string()
              << '\n';
    return 1;
  }
  return 0;
}

void AddCampaignCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<CampaignConfig>();
  CLI::App* cmd = app.add_subcommand("campaign", "Run the cases of a campaign file (one HDF5 each)");
  cmd->add_option("file", cfg->file, "Campaign file (CSV, e.g. data/campaigns/paper80.csv)")
      ->required();
  cmd->add_option("--cases", cfg->cases, "Comma-separated row ids or Table 3 tags (default: all)");
  cmd->add_option("-o,--output", cfg->output, "Output folder (created if missing)")->required();
  cmd->add_option("--jobs", cfg->jobs, "Cases run at once (default 1)");
  cmd->add_flag("--resume", cfg->resume, "Skip cases whose dataset is already complete");
  AddRunOptions(cmd, &cfg->run);
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunCampaign(*cfg); }; });
}

}  // namespace impactfit::apps
