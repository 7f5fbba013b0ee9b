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
// Each file is written atomically. --resume reuses complete runs. This file
// parses the options, checks the folder and prints the stages; the stages
// themselves are the pipeline's steps (pipeline/recalibration.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/folder_lock.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/pipeline/campaign.h"
#include "impactfit/pipeline/campaign_run.h"
#include "impactfit/pipeline/recalibration.h"
#include "impactfit/pipeline/recalibration_report.h"
#include "sim_options.h"

namespace impactfit::apps {
using namespace impactfit::pipeline;  // the steps these options drive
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

// A required whole-number option: `min` when it is not one (the
// problem is a line of *v).
long long WholeNumber(const std::string& option, const std::string& text, long long min,
                      long long max, Violations* v, const std::string& alternatives = "") {
  return RequireIntegerOption(option, text, min, max, v, alternatives).value_or(min);
}

int Analyse(const RecalibrateConfig& cfg, const RecalibrationContext& ctx, int campaign_status,
            std::chrono::steady_clock::time_point t_start, RecalibrationReport* report_out);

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
    Violations bad_verify;
    verify_count = static_cast<int>(WholeNumber("--verify", cfg.verify, 0, 80, &bad_verify));
    bad_verify.ThrowIfAny();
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
  const double unwaived_d_over_h0_max = published.domain.d_over_h0_max;
  const std::string waived = WaiveResolutionBound(cfg.run.preset, &published);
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
                                        verify_count, &failures, &report.verification_exact,
                                        std::cout);
    for (const auto& f : failures) report.failed_runs.push_back(f);
  } else {
    // 1. Campaign (validates every case before running any).
    Stage(1, "campaign");
    campaign_status = RunCampaign(camp);
  }
  report.campaign_wall_s = Seconds(t0);
  // From here on files exist: a failure is a runtime failure (exit 1).
  RecalibrationContext ctx;
  ctx.options = opt;
  ctx.published = published;
  ctx.waived = waived;
  ctx.preset = cfg.run.preset;
  ctx.campaign_path = campaign_path;
  ctx.dir = dir;
  ctx.runs = runs;
  ctx.jobs = jobs;
  try {
    return Analyse(cfg, ctx, campaign_status, t_start, &report);
  } catch (const InputError& e) {
    throw std::runtime_error(e.what());
  }
}

// Stages 2-4 and the report, the pipeline's steps (recalibration.h) in turn.
int Analyse(const RecalibrateConfig& cfg, const RecalibrationContext& ctx, int campaign_status,
            std::chrono::steady_clock::time_point t_start, RecalibrationReport* report_out) {
  RecalibrationReport& report = *report_out;
  std::vector<fs::path> files = CompleteRuns(ctx.campaign_path, cfg.cases, ctx.runs, &report);

  // 2. Features.
  Stage(2, "feature extraction");
  const std::vector<fit::CaseFeatures> cases = ExtractFeatures(ctx, &files, &report, std::cout);

  // 3. Law fits.
  Stage(3, "law fits");
  FitOutcome fit = FitRecalibration(ctx, cases, files, &report, std::cout);

  // 4. Validation: leave-one-case-out over the cases the fit used.
  Stage(4, "cross-validation");
  ValidateRecalibration(ctx, cases, cfg.estimator == "global", !cfg.no_cross_validation, &fit,
                        &report, std::cout);
  AddRecordedRunCosts(files, &report);
  WriteVerdict(ctx, report, &fit.refit);
  report.total_wall_s = Seconds(t_start);
  const fs::path report_path = WriteRecalibrationReport(ctx, &report);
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
