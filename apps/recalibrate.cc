// `impactfit recalibrate`: the main job. Runs the DEM campaign (or resumes
// it), extracts the per-case features, fits the seven laws (18 coefficients)
// with uncertainty, cross-validates the refit against the published
// coefficients case by case, and writes a report. Everything lands in one
// folder (default recalibration-<preset>/):
//   runs/<id>.h5, runs/index.csv   the campaign (campaign.h)
//   features.csv                   per-case features (as `extract` writes)
//   coefficients.json              the refit (as `fit -o` writes; predict --coeffs)
//   cross_validation.csv           leave-one-case-out, per case
//   report.md                      the human-readable report
// Each file is written atomically. --resume reuses complete runs.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <thread>

#include "campaign.h"
#include "campaign_run.h"
#include "case_options.h"
#include "commands.h"
#include "feature_sources.h"
#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/folder_lock.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/cross_validation_csv.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/data/fit_result_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/cross_validation.h"
#include "impactfit/fit/decay_law_fit.h"
#include "impactfit/fit/global_fit.h"
#include "impactfit/fit/law_fits.h"
#include "recalibration_report.h"
#include "sim_options.h"

extern char** environ;

namespace impactfit::apps {
namespace {
namespace fs = std::filesystem;

struct RecalibrateConfig {
  std::string campaign, cases, output, jobs, bootstrap = "200", seed = "1", coeffs, loss = "none",
              decay_laws = "curves", estimator = "global";
  std::string shape;  // --contact-height; empty: the --coeffs file's
  RunOptions run;
  bool resume = false, force_resume = false, include_outside = false, include_doubtful = false,
       global = false, no_cross_validation = false;
  // Records mode: fit the datasets of `records` (default: the bundled
  // paper-resolution records when neither --preset nor --campaign is given)
  // instead of running a campaign; `verify` of them are re-simulated first.
  std::string records, verify = "2";
  bool preset_given = false;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

void Stage(int k, const char* what) {
  std::cout << "\n== " << k << "/4 " << what << " ==\n" << std::flush;
}

long long WholeNumber(const std::string& option, const std::string& text, long long min,
                      long long max, Violations* v, const char* alternatives = "") {
  try {
    const double x = ParseNumberOption(option, text);
    if (x != static_cast<double>(static_cast<long long>(x)) || x < static_cast<double>(min) ||
        x > static_cast<double>(max))
      throw InputError("");
    return static_cast<long long>(x);
  } catch (const InputError&) {
    v->Add(option + " = " + text + ": must be " + alternatives + "a whole number in [" +
           std::to_string(min) + ", " + std::to_string(max) + "]");
    return min;
  }
}

// Features of the complete runs, extracted by `jobs` threads (HDF5 access is
// serialized inside data/; the Ceres fits of each case run in parallel).
// A file that fails is dropped from *files (which stays aligned with the
// result) and its message appended to *failures.
std::vector<fit::CaseFeatures> ExtractAll(std::vector<fs::path>* files_in_out,
                                          const ExtractionSettings& settings, int jobs,
                                          std::vector<std::string>* failures) {
  const std::vector<fs::path> files = std::move(*files_in_out);
  files_in_out->clear();
  std::vector<std::optional<fit::CaseFeatures>> out(files.size());
  std::vector<std::string> errors(files.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < files.size(); i = next++) {
      try {
        out[i] = ExtractDatasetFeatures(files[i], settings);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    }
  };
  std::vector<std::thread> team;
  for (int t = 1; t < jobs; ++t) team.emplace_back(work);
  work();
  for (auto& t : team) t.join();
  std::vector<fit::CaseFeatures> cases;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (out[i]) {
      cases.push_back(std::move(*out[i]));
      files_in_out->push_back(files[i]);
    } else {
      failures->push_back(errors[i]);
    }
  }
  return cases;
}

int Analyse(const RecalibrateConfig& cfg, const fit::LawFitOptions& opt,
            const fit::CoefficientSet& published, const std::string& waived,
            const fs::path& campaign_path, const fs::path& dir, const fs::path& runs, int jobs,
            int campaign_status, std::chrono::steady_clock::time_point t_start,
            RecalibrationReport* report_out);

// The report's figures (laws.png, loo.png), drawn by the project's plotting
// script with Debian's python3-matplotlib (setup.sh installs it); returns the
// files written, or an empty list with the reason in *why.
std::vector<std::string> DrawFigures(const fs::path& dir, std::string* why) {
  const fs::path script =
      data::PackagedDataDir().parent_path() / "scripts" / "records" / "plot_recalibration.py";
  if (!fs::exists(script)) {
    *why = "the plotting script " + script.string() + " is not installed";
    return {};
  }
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string script_s = script.string(), dir_s = dir.string();
  std::vector<char*> argv = {const_cast<char*>(python.c_str()), const_cast<char*>(script_s.c_str()),
                             const_cast<char*>(dir_s.c_str()), nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  if (spawned != 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) ||
      WEXITSTATUS(status) != 0) {
    *why = "drawing failed (" + python + " with numpy and matplotlib is needed: apt-get install "
           "python3-matplotlib)";
    return {};
  }
  std::vector<std::string> out;
  for (const char* png : {"laws.png", "loo.png"})
    if (fs::exists(dir / png)) out.push_back(png);
  return out;
}

// ---- records mode -----------------------------------------------------------

std::string ConfigText(const data::ConfigMap& c, const char* key) {
  const auto it = c.find(key);
  if (it == c.end()) return "";
  if (const auto* s = std::get_if<std::string>(&it->second)) return *s;
  if (const auto* i = std::get_if<std::int64_t>(&it->second)) return std::to_string(*i);
  char b[40];
  const auto r = std::to_chars(b, b + sizeof b, std::get<double>(it->second));  // shortest exact
  return std::string(b, r.ptr);
}

// The run options that made a record, from its /config (the keys `simulate`
// writes), so that it can be run again with the same settings.
RunOptions RunOptionsOfRecord(const data::Dataset& ds) {
  const auto& c = ds.config;
  RunOptions o;
  o.preset = ConfigText(c, "preset");
  o.time_step_safety = ConfigText(c, "time_step_safety");
  o.seed = ConfigText(c, "seed");
  o.width_factor = ConfigText(c, "width_factor");
  o.output_interval = ConfigText(c, "output_interval_s");
  o.stiffness_rule = ConfigText(c, "material.stiffness_rule");
  o.um = ConfigText(c, "u_m_m_per_s");
  if (ConfigText(c, "D_source") != "preset") o.D = ConfigText(c, "D_m");
  if (ConfigText(c, "end_time_source") != "preset") o.t_end = ConfigText(c, "end_time_s");
  o.no_stop_at_rest = ConfigText(c, "stop_at_rest") == "0";
  const std::string el = ConfigText(c, "effective_length_rule");
  o.effective_length = !el.empty() && el.rfind("off", 0) != 0;
  return o;
}

// Compares the series of a re-simulated case with its record: "bit for bit"
// when every value of t, f, h and the kinetic energy is the same, else the
// largest difference of each.
std::string CompareSeries(const data::Dataset& a, const data::Dataset& b, bool* identical) {
  *identical = a.series.t_s == b.series.t_s;
  std::string out;
  if (!*identical) {
    out = "time axes differ (" + std::to_string(a.series.t_s.size()) + " vs " +
          std::to_string(b.series.t_s.size()) + " samples)";
    return out;
  }
  for (const char* name : {data::kForceChannel, data::kContactHeightChannel,
                           data::kKineticEnergyChannel}) {
    const data::Channel* x = a.series.Find(name);
    const data::Channel* y = b.series.Find(name);
    if (!x || !y) continue;
    if (x->values == y->values) continue;
    *identical = false;
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < x->values.size() && i < y->values.size(); ++i) {
      worst = std::max(worst, std::abs(x->values[i] - y->values[i]));
      scale = std::max(scale, std::abs(x->values[i]));
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s%s differs by up to %.3g (%.2g %% of its maximum)",
                  out.empty() ? "" : "; ", name, worst, scale > 0 ? 100 * worst / scale : 0.0);
    out += buf;
  }
  if (*identical) out = "bit for bit (" + std::to_string(a.series.t_s.size()) + " samples of t, f, h, kinetic energy)";
  return out;
}

// Re-simulates the `count` cheapest of `ids` (by the campaign planner's
// estimate) with the settings each record was made with, into verify_dir,
// and compares each with its record (a re-simulation already there is
// reused). Returns the report lines.
std::vector<std::string> VerifyRecords(const std::vector<std::string>& ids, const fs::path& records,
                                       const fs::path& campaign_path, const fs::path& verify_dir,
                                       int count, std::vector<std::string>* failures,
                                       bool* all_exact) {
  *all_exact = true;
  std::vector<std::string> lines;
  if (count <= 0 || ids.empty()) return lines;
  const data::Dataset first = data::ReadDataset(records / (ids.front() + ".h5"));
  CampaignConfig plan;
  plan.file = campaign_path.string();
  for (const auto& id : ids) plan.cases += (plan.cases.empty() ? "" : ",") + id;
  plan.output = (verify_dir / "plan").string();
  plan.run = RunOptionsOfRecord(first);
  const CampaignSetup setup = PrepareCampaign(plan);
  std::vector<std::size_t> order(setup.cases.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return setup.costs[a].particle_steps < setup.costs[b].particle_steps;
  });
  if (order.size() > static_cast<std::size_t>(count)) order.resize(static_cast<std::size_t>(count));
  for (std::size_t k : order) {
    const std::string id = setup.cases[k].id;
    const data::Dataset record = data::ReadDataset(records / (id + ".h5"));
    CampaignConfig run;
    run.file = campaign_path.string();
    run.cases = id;
    run.output = verify_dir.string();
    run.run = RunOptionsOfRecord(record);
    run.resume = true;  // a re-simulation already in the folder is reused
    const bool reused = data::IsCompleteDataset(verify_dir / (id + ".h5"));
    const auto t0 = std::chrono::steady_clock::now();
    const int status = RunCampaign(run);
    const double wall = Seconds(t0);
    const fs::path again = verify_dir / (id + ".h5");
    std::string why;
    if (status != 0 || !data::IsCompleteDataset(again, &why)) {
      failures->push_back(id + " (verification): the re-simulation failed" +
                          (why.empty() ? "" : ": " + why));
      continue;
    }
    bool identical = false;
    const std::string cmp = CompareSeries(record, data::ReadDataset(again), &identical);
    if (!identical) *all_exact = false;
    char head[200];
    std::snprintf(head, sizeof head, "%s re-simulated (preset %s, time-step safety %s, seed %s; %s): ",
                  id.c_str(), run.run.preset.c_str(), run.run.time_step_safety.c_str(),
                  run.run.seed.c_str(),
                  reused ? "reused from an earlier call" : (std::to_string(static_cast<int>(wall + 0.5)) + " s").c_str());
    lines.push_back(head + cmp);
    std::printf("verification: %s\n", lines.back().c_str());
  }
  return lines;
}

int RunRecalibrate(const RecalibrateConfig& cfg_in) {
  const auto t_start = std::chrono::steady_clock::now();
  RecalibrateConfig cfg = cfg_in;
  Violations v;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  // --jobs auto (the default): the campaign schedules by case size
  // (campaign.h, kWideCaseParticles); the extraction uses every core.
  const bool auto_jobs = cfg.jobs.empty() || cfg.jobs == "auto";
  const int jobs = auto_jobs ? static_cast<int>(cores)
                             : static_cast<int>(WholeNumber("--jobs", cfg.jobs, 1, kMaxThreads, &v, "auto or "));
  fit::LawFitOptions opt;
  opt.bootstrap_resamples =
      static_cast<int>(WholeNumber("--bootstrap", cfg.bootstrap, 0, 1'000'000, &v));
  opt.seed = static_cast<std::uint64_t>(
      WholeNumber("--bootstrap-seed", cfg.seed, 0, 1'000'000'000'000LL, &v));
  opt.include_outside = cfg.include_outside;
  opt.include_doubtful = cfg.include_doubtful;
  opt.decay_laws_from_curves = cfg.decay_laws == "curves";
  if (cfg.global && cfg.estimator != "global")
    v.Add("--global (deprecated, the default) contradicts --estimator " + cfg.estimator);
  opt.loss = cfg.loss == "huber"    ? fit::RobustLoss::kHuber
             : cfg.loss == "cauchy" ? fit::RobustLoss::kCauchy
                                    : fit::RobustLoss::kNone;
  v.ThrowIfAny();
  for (auto& m : opt.Validate()) v.Add(std::move(m));
  v.ThrowIfAny();
  const bool from_records = !cfg.records.empty() || (!cfg.preset_given && cfg.campaign.empty());
  fs::path records_dir;
  int verify_count = 0;
  if (from_records) {
    const bool packaged = cfg.records.empty();
    records_dir = packaged ? data::PackagedDataDir() / "records" / "paper80" : fs::path(cfg.records);
    std::vector<std::string> ids;
    if (fs::is_directory(records_dir))
      for (const auto& e : fs::directory_iterator(records_dir))
        if (e.is_regular_file() && e.path().extension() == ".h5") ids.push_back(e.path().stem().string());
    std::sort(ids.begin(), ids.end());
    if (ids.empty())
      throw InputError(packaged ? "the bundled records (" + records_dir.string() +
                                      ") are missing: give --records DIR, or --preset quick|paper to "
                                      "run a campaign"
                                : "--records = '" + cfg.records + "': must be a folder of datasets (.h5)");
    for (const auto& [name, value] :
         {std::pair{"--D", cfg.run.D}, {"--stiffness-rule", cfg.run.stiffness_rule},
          {"--t-end", cfg.run.t_end}, {"--seed", cfg.run.seed}, {"--um", cfg.run.um},
          {"--time-step-safety", cfg.run.time_step_safety}, {"--width-factor", cfg.run.width_factor},
          {"--output-interval", cfg.run.output_interval}})
      if (!value.empty())
        throw InputError(std::string(name) + " = " + value +
                         ": the records carry their own settings; give --preset quick|paper to run "
                         "a campaign with other ones");
    const data::Dataset first = data::ReadDataset(records_dir / (ids.front() + ".h5"));
    const std::string threads = cfg.run.threads;
    cfg.run = RunOptionsOfRecord(first);
    cfg.run.threads = threads;
    if (cfg.cases.empty())
      for (const auto& id : ids) cfg.cases += (cfg.cases.empty() ? "" : ",") + id;
    verify_count = static_cast<int>(ParseNumberOption("--verify", cfg.verify));
    if (verify_count < 0 || verify_count > 80 ||
        static_cast<double>(verify_count) != ParseNumberOption("--verify", cfg.verify))
      throw InputError("--verify = " + cfg.verify + ": must be a whole number in [0, 80]");
  }

  const fs::path start_path =
      cfg.coeffs.empty() ? data::PublishedCoefficientsPath() : fs::path(cfg.coeffs);
  fit::CoefficientSet published = data::ReadCoefficientFile(start_path).set;
  published.contact_height_shape =
      ResolveContactHeight(cfg.shape, published, start_path.string());
  // The quick preset runs at D/h0 = 1/6, coarser than the domain's D/h0 bound
  // (the paper's resolution requirement): that condition is about the DEM
  // data, not the flow, and would leave every quick case out, so it is waived
  // for the quick preset and the report says so. Every other condition holds.
  std::string waived;
  const double unwaived_d_over_h0_max = published.domain.d_over_h0_max;
  if (cfg.run.preset != "paper" && std::isfinite(published.domain.d_over_h0_max)) {
    char b[160];
    std::snprintf(b, sizeof b,
                  "D/h0 <= %g waived: the %s preset runs coarser (its D/h0 error is stated in "
                  "docs/campaign.md)",
                  published.domain.d_over_h0_max, cfg.run.preset.c_str());
    waived = b;
    // Only for choosing the cases: the refit's file keeps the bound (a
    // preset's waiver never loosens the domain a designer reads).
    published.domain.d_over_h0_max = 1.0;  // a grain no larger than the flow
  }
  const fs::path campaign_path =
      cfg.campaign.empty() ? data::DefaultCampaignPath() : fs::path(cfg.campaign);
  const fs::path dir = cfg.output.empty()
                           ? fs::path(from_records ? "recalibration" : "recalibration-" + cfg.run.preset)
                           : fs::path(cfg.output);
  const fs::path runs = from_records ? records_dir : dir / "runs";
  // The campaign's input errors (options, campaign rows) before the folder
  // is touched: planning writes nothing.
  CampaignConfig camp;
  camp.file = campaign_path.string();
  camp.cases = cfg.cases;
  camp.output = runs.string();
  camp.run = cfg.run;
  camp.jobs = auto_jobs ? "auto" : std::to_string(jobs);
  camp.resume = cfg.resume || cfg.force_resume;
  camp.force_resume = cfg.force_resume;
  if (!from_records) PrepareCampaign(camp);
  else {
    Violations sel;
    SelectCases(data::ReadCampaign(campaign_path), cfg.cases, campaign_path, &sel);
    sel.ThrowIfAny();
  }
  // Nothing this job writes may be one of its inputs, and one job per folder.
  data::CheckOutputFolder("-o", dir);
  for (const char* name : {"features.csv", "coefficients.json", "cross_validation.csv", "report.md",
                           "runs/index.csv"})
    for (const fs::path& in : {start_path, campaign_path})
      if (data::SameFile(dir / name, in))
        throw InputError("-o = '" + dir.string() + "': its " + name + " is the input " +
                         in.string() + "; choose another folder");
  const data::FolderLock lock(dir, "-o");

  RecalibrationReport report;
  report.settings = {{"preset", cfg.run.preset},
                     {"cases", cfg.cases.empty() ? "all" : cfg.cases},
                     {"jobs", auto_jobs ? "auto" : std::to_string(jobs)},
                     {"resume", cfg.resume ? "yes" : "no"},
                     {"bootstrap resamples", std::to_string(opt.bootstrap_resamples)},
                     {"bootstrap seed", std::to_string(opt.seed)},
                     {"robust loss", cfg.loss},
                     {"cases outside the validity domain", cfg.include_outside ? "kept" : "left out"},
                     {"doubtful features", cfg.include_doubtful ? "kept" : "left out"},
                     {"estimator", cfg.estimator == "global" ? "global fit (from the staged fit)"
                                                             : "staged law fits"},
                     {"decay laws (c1, c2)", opt.decay_laws_from_curves
                                                 ? "fitted to the force curves"
                                                 : "fitted to the per-case features"}};
  for (const auto& [name, value] :
       {std::pair{"--D", cfg.run.D}, {"--stiffness-rule", cfg.run.stiffness_rule},
        {"--t-end", cfg.run.t_end}, {"--threads", cfg.run.threads}, {"--seed (packing)", cfg.run.seed},
        {"--um", cfg.run.um}})
    if (!value.empty()) report.settings.emplace_back(name, value);
  report.preset = cfg.run.preset;
  report.paper_resolution = waived.empty();
  report.unwaived_d_over_h0_max = unwaived_d_over_h0_max;
  report.campaign_file = campaign_path.string();
  report.published_file = start_path.string();
  report.output_dir = dir.string();
  report.created_utc = data::NowUtcIso8601();
  if (!waived.empty()) report.settings.emplace_back("validity domain", waived);

  auto t0 = std::chrono::steady_clock::now();
  int campaign_status = 0;
  if (from_records) {
    // 1. The records, and the DEM proving itself on a few of them.
    Stage(1, "records and their verification");
    report.records_dir = records_dir.string();
    std::vector<std::string> ids;
    for (std::size_t b = 0, e; b < cfg.cases.size(); b = e + 1) {
      e = cfg.cases.find(',', b);
      if (e == std::string::npos) e = cfg.cases.size();
      ids.push_back(cfg.cases.substr(b, e - b));
    }
    std::printf("records: %zu dataset(s) in %s (preset %s); re-simulating the %d cheapest\n",
                ids.size(), records_dir.string().c_str(), cfg.run.preset.c_str(), verify_count);
    std::vector<std::string> failures;
    report.verification = VerifyRecords(ids, records_dir, campaign_path, dir / "verify",
                                        verify_count, &failures, &report.verification_exact);
    for (const auto& f : failures) report.failed_runs.push_back(f);
  } else {
    // 1. Campaign (validates every case before running any).
    Stage(1, "campaign");
    campaign_status = RunCampaign(camp);
  }
  report.campaign_wall_s = Seconds(t0);
  // From here on files exist: a failure is a runtime failure (exit 1).
  try {
    return Analyse(cfg, opt, published, waived, campaign_path, dir, runs, jobs, campaign_status,
                   t_start, &report);
  } catch (const InputError& e) {
    throw std::runtime_error(e.what());
  }
}

int Analyse(const RecalibrateConfig& cfg, const fit::LawFitOptions& opt,
            const fit::CoefficientSet& published, const std::string& waived,
            const fs::path& campaign_path, const fs::path& dir, const fs::path& runs, int jobs,
            int campaign_status, std::chrono::steady_clock::time_point t_start,
            RecalibrationReport* report_out) {
  RecalibrationReport& report = *report_out;
  auto t0 = std::chrono::steady_clock::now();

  // The runs to use: every selected case whose dataset is complete and did
  // not blow up (a failed case is reported, the others go on).
  Violations selection;  // already checked by RunCampaign
  const std::vector<data::CampaignCase> selected =
      SelectCases(data::ReadCampaign(campaign_path), cfg.cases, campaign_path, &selection);
  selection.ThrowIfAny();
  std::vector<fs::path> files;
  for (const auto& c : selected) {
    const fs::path f = runs / (c.id + ".h5");
    std::string why;
    if (data::IsCompleteDataset(f, &why)) files.push_back(f);
    else report.failed_runs.push_back(c.id + ": " + why);
  }
  report.cases_selected = static_cast<int>(selected.size());

  // 2. Features.
  Stage(2, "feature extraction");
  t0 = std::chrono::steady_clock::now();
  ExtractionSettings settings;
  settings.default_u_m_m_per_s = published.material.u_m_m_per_s;
  settings.default_u_m_source = "published coefficients";
  settings.refuse_blow_up = true;  // a run that blew up is listed, not fitted
  settings.law_start = &published;
  settings.contact_height_shape = published.contact_height_shape;
  std::vector<std::string> extraction_failures;
  std::vector<fit::CaseFeatures> cases = ExtractAll(&files, settings, jobs, &extraction_failures);
  for (auto& e : extraction_failures) {
    std::cerr << "warning: " << e << " (case left out)\n";
    report.failed_runs.push_back(e);
  }
  const fs::path features_path = dir / "features.csv";
  data::WriteFeaturesCsv(features_path, cases);
  report.extraction_wall_s = Seconds(t0);
  std::printf("%zu cases, features written to %s (%.1f s)\n", cases.size(),
              features_path.string().c_str(), report.extraction_wall_s);
  if (cases.size() < 3)
    throw std::runtime_error("only " + std::to_string(cases.size()) +
                             " complete run(s): too few to fit (see " + (runs / "index.csv").string() +
                             ")");

  // 3. Law fits.
  Stage(3, "law fits");
  if (!waived.empty()) std::cout << "validity domain: " << waived << "\n";
  t0 = std::chrono::steady_clock::now();
  // The force records, for the decay laws (fitted to the curves) and the
  // validation.
  const CaseCurves all_curves =
      LoadCurves(files, cases, settings.default_u_m_m_per_s, "the decay laws and the validation");
  report.fit = fit::FitLawsToRecords(cases, all_curves.records, published, opt);
  report.fit_wall_s = Seconds(t0);
  std::cout << fit::FormatFitTable(report.fit);
  fit::CoefficientSet refit = fit::FittedCoefficientSet(
      report.fit, published, cases,
      "impactfit recalibrate (preset " + cfg.run.preset + ", " + std::to_string(cases.size()) +
          " cases of " + (report.records_dir.empty() ? campaign_path.filename().string()
                                                      : "the records " + report.records_dir) + ")");
  if (!waived.empty()) refit.domain.d_over_h0_max = report.unwaived_d_over_h0_max;
  report.refit_domain = refit.domain;
  const fs::path coeffs_path = dir / "coefficients.json";
  // Written now and again with its verdict once the validation is done.
  refit.fitness = {false, "validation not finished"};
  data::WriteFitResultFile(coeffs_path, report.fit, refit);
  std::printf("wrote %s (%.1f s with %d bootstrap resamples)\n", coeffs_path.string().c_str(),
              report.fit_wall_s, opt.bootstrap_resamples);
  report.bootstrap_resamples = opt.bootstrap_resamples;
  report.include_outside = opt.include_outside;
  for (const auto& c : cases) report.u_m_by_case.push_back({c.id, c.impact.n0, c.u_m_m_per_s});

  // 4. Validation: leave-one-case-out over the cases the fit used.
  Stage(4, "cross-validation");
  t0 = std::chrono::steady_clock::now();
  const bool global = cfg.estimator == "global";
  if (!cfg.no_cross_validation || global) {
    // The training cases (the fit's) and, among them, the held-out ones:
    // always the cases inside the validity domain, so that training domains
    // are compared on the same cases.
    const fit::ValidityPartition part = fit::PartitionByValidity(cases, published.domain);
    std::set<std::string> outside_ids;
    for (const auto& e : part.outside) outside_ids.insert(e.id);
    std::vector<fit::CaseFeatures> used;
    CaseCurves curves;
    std::vector<bool> evaluate;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const bool outside = outside_ids.count(cases[i].id) > 0;
      if (!outside || opt.include_outside) {
        used.push_back(cases[i]);
        curves.records.push_back(all_curves.records[i]);
        curves.curves.push_back(all_curves.curves[i]);
        evaluate.push_back(!outside || part.inside.empty());
      }
    }
    // The final estimator: the global fit of the 18 coefficients to the
    // curves, started from the staged fit (unless --estimator staged, or
    // when it cannot be had: then the staged fit is the result, and the
    // report says why).
    std::optional<fit::CoefficientSet> staged_refit;  // written beside the result
    if (global && used.size() >= 3) {
      const fit::CoefficientSet staged_set =
          fit::FittedCoefficientSet(report.fit, published, used, "staged");
      report.global = fit::FitGlobal(curves.curves, staged_set, fit::GlobalOptionsFor(report.fit));
      std::cout << fit::FormatGlobalFit(*report.global, staged_set);
      if (report.global->converged && report.global->std_errors) {
        report.staged_fit = report.fit;
        report.fit = fit::GlobalAsChainResult(*report.staged_fit, *report.global);
        staged_refit = refit;
        refit = fit::FittedCoefficientSet(report.fit, published, cases, refit.source + ", global fit");
        if (!waived.empty()) refit.domain.d_over_h0_max = report.unwaived_d_over_h0_max;
        report.refit_domain = refit.domain;
      } else {
        report.global_note = "the global fit " +
                             std::string(report.global->converged
                                             ? "has no covariance (" + report.global->covariance_error + ")"
                                             : "did not converge (" + report.global->termination + ")") +
                             ": the staged fit is the result";
        std::cout << report.global_note << "\n";
      }
    }
    if (!cfg.no_cross_validation) {
      if (used.size() >= 3) {
        if (report.staged_fit) {
          report.staged_cross_validation =
              fit::LeaveOneOut(used, curves.records, published, opt, &evaluate);
          std::cout << "staged fit, " << fit::FormatCrossValidation(*report.staged_cross_validation)
                    << "\nglobal fit (the result), ";
          report.cross_validation =
              fit::LeaveOneOut(used, curves.records, published, opt, &evaluate, &curves.curves);
        } else {
          report.cross_validation = fit::LeaveOneOut(used, curves.records, published, opt, &evaluate);
        }
        refit.scatter = fit::ScatterOfFolds(*report.cross_validation);
        if (staged_refit && report.staged_cross_validation)
          staged_refit->scatter = fit::ScatterOfFolds(*report.staged_cross_validation);
        report.coverage = fit::LeaveOneOutCoverage(*report.cross_validation, 0.95);
        std::cout << fit::FormatCrossValidation(*report.cross_validation);
        data::WriteCrossValidationCsv(dir / "cross_validation.csv", *report.cross_validation);
      } else {
        std::cout << "skipped: fewer than 3 cases inside the validity domain\n";
      }
    }
    if (staged_refit) {
      staged_refit->fitness = {false, "the staged fit, for comparison: the recalibration's result "
                                      "is coefficients.json (the global fit)"};
      data::WriteFitResultFile(dir / "coefficients_staged.json", *report.staged_fit, *staged_refit);
      std::printf("wrote %s (the staged fit, for comparison)\n",
                  (dir / "coefficients_staged.json").string().c_str());
    }
  } else {
    std::cout << "skipped (--no-cross-validation)\n";
  }
  report.validation_wall_s = Seconds(t0);
  // What the runs themselves cost (each dataset records its wall time), so
  // that reused runs and records are not shown as free.
  for (const auto& f : files) {
    try {
      const data::Dataset ds = data::ReadDataset(f);
      for (const auto& p : ds.provenance)
        if (auto it = p.parameters.find("wall_s"); it != p.parameters.end())
          if (const auto* w = std::get_if<double>(&it->second)) {
            report.runs_recorded_wall_s += *w;
            ++report.runs_with_recorded_wall;
            break;
          }
    } catch (const std::exception&) {
    }
  }
  report.runs_total = static_cast<int>(files.size());
  const Verdict verdict = JudgeRecalibration(report);
  std::string plain = verdict.use;
  for (std::size_t k; (k = plain.find("**")) != std::string::npos;) plain.erase(k, 2);
  refit.fitness = {verdict.for_design, plain};
  data::WriteFitResultFile(coeffs_path, report.fit, refit);
  report.total_wall_s = Seconds(t_start);

  std::string no_figures;
  report.figures = DrawFigures(dir, &no_figures);
  if (report.figures.empty()) std::cerr << "warning: no figures: " << no_figures << "\n";
  const fs::path report_path = dir / "report.md";
  data::WriteTextFileAtomic(report_path, FormatRecalibrationReport(report, published));
  std::printf("\nrecalibration: %zu cases in %.0f s (campaign %.0f s, extraction %.1f s, fit %.1f s, "
              "validation %.1f s)\nreport: %s\n",
              cases.size(), report.total_wall_s, report.campaign_wall_s, report.extraction_wall_s,
              report.fit_wall_s, report.validation_wall_s, report_path.string().c_str());

  if (campaign_status != 0 || !report.failed_runs.empty()) {
    std::cerr << "error: " << report.failed_runs.size()
              << " case(s) could not be used; see the report\n";
    return 1;
  }
  // The run worked: what the data could and could not identify is a result,
  // stated in the report, not a failure of the command.
  int fitted = 0, not_identifiable = 0, not_converged = 0;
  for (const auto& c : report.fit.coefficients) {
    if (c.status == fit::EstimateStatus::kFitted) ++fitted;
    if (c.status == fit::EstimateStatus::kNotIdentifiable) ++not_identifiable;
    if (c.status == fit::EstimateStatus::kNotConverged) ++not_converged;
  }
  std::printf("coefficients: %d fitted, %d not identifiable, %d not converged (report.md says why)\n",
              fitted, not_identifiable, not_converged);
  return 0;
}

}  // namespace

void AddRecalibrateCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<RecalibrateConfig>();
  CLI::App* cmd = app.add_subcommand(
      "recalibrate",
      "The main job: campaign -> features -> law fits (18 coefficients, with uncertainty) -> "
      "leave-one-out validation -> report, all in one folder");
  cmd->add_option("--records", cfg->records,
                  "Fit these datasets instead of running a campaign (the default, without "
                  "--preset or --campaign: the bundled paper-resolution records)");
  cmd->add_option("--verify", cfg->verify,
                  "With records: re-simulate this many of them (the cheapest) and compare bit for "
                  "bit (default 2; 0: none)");
  cmd->add_option("--campaign", cfg->campaign,
                  "Campaign file (CSV; default the packaged data/campaigns/paper80.csv)");
  cmd->add_option("--cases", cfg->cases, "Comma-separated row ids or Table 3 tags (default: all)");
  cmd->add_option("-o,--output", cfg->output,
                  "Output folder (default recalibration-<preset>; created if missing)");
  cmd->add_option("--jobs", cfg->jobs,
                  "Cases run at once: auto (default: a case of >= 25,000 grains alone on all cores, "
                  "the others one per core) or N (N at once, each on cores/N threads); the features "
                  "are extracted by `cores` (auto) or N threads");
  cmd->add_flag("--resume", cfg->resume,
                "Reuse the complete runs already in the output folder (refused if one was run with "
                "other options)");
  cmd->add_flag("--force-resume", cfg->force_resume,
                "--resume even if finished runs were made with other options (keeps them)");
  cmd->add_option("--bootstrap", cfg->bootstrap, "Case-bootstrap resamples (default 200)");
  cmd->add_option("--bootstrap-seed", cfg->seed, "Bootstrap seed (default 1; --seed is the packing seed)");
  cmd->add_option("--loss", cfg->loss, "Robust loss of the law fits: none (default), huber, cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  cmd->add_flag("--include-outside", cfg->include_outside,
                "Keep cases outside the validity domain in the fits (left out and listed by default)");
  cmd->add_flag("--include-doubtful", cfg->include_doubtful,
                "Let doubtful features enter the law fits (left out and listed by default)");
  cmd->add_option("--decay-laws", cfg->decay_laws,
                  "c1 and c2 laws (Eqs. 21-24) fitted to the force curves with every other term "
                  "from its law (curves, default) or to the per-case c1, c2 (features)")
      ->check(CLI::IsMember({"curves", "features"}));
  cmd->add_option("--estimator", cfg->estimator,
                  "The result: the global fit of the 18 coefficients to the curves, started from "
                  "the staged law fits (global, default; the staged fit is written beside it and "
                  "compared in the report), or the staged law fits alone (staged)")
      ->check(CLI::IsMember({"global", "staged"}));
  cmd->add_flag("--global", cfg->global, "Deprecated: the default (--estimator global)");
  cmd->add_flag("--no-cross-validation", cfg->no_cross_validation,
                "Skip the leave-one-case-out validation");
  AddContactHeightOption(cmd, &cfg->shape,
                         "Form of Eq. 17 the b law is fitted for, written into the refit's "
                         "contact_height_shape: exponential, b = beta T; tbar, b = beta t_bar (Eq. "
                         "2; cases at alpha0 = 90 have no b). Default: the --coeffs file's "
                         "(exponential for the published file)",
                         /*with_hyperbolic=*/false);
  cmd->add_option("--coeffs", cfg->coeffs,
                  "Published/start coefficient file (default data/coefficients/published.json)");
  AddRunOptions(cmd, &cfg->run);
  CLI::Option* preset = cmd->get_option("--preset");
  cmd->callback([cfg, runner, preset] {
    cfg->preset_given = preset->count() > 0;
    *runner = [cfg] { return RunRecalibrate(*cfg); };
  });
}

}  // namespace impactfit::apps
