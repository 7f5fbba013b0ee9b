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
#include "impactfit/core/duration.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/folder_lock.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/pipeline/adaptive.h"
#include "impactfit/pipeline/campaign.h"
#include "impactfit/pipeline/campaign_run.h"
#include "impactfit/pipeline/recalibration.h"
#include "impactfit/pipeline/recalibration_report.h"
#include "report.h"
#include "sim_options.h"

namespace impactfit::apps {
using namespace impactfit::pipeline;  // the steps these options drive
namespace {
namespace fs = std::filesystem;

struct RecalibrateConfig {
  bool quiet = false;  // --quiet (report.h)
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
  // --adaptive: the cases are chosen round by round (pipeline/adaptive.h).
  bool adaptive = false;
  std::string budget, seed_cases = "8", batch = "0", pool = "1024", pool_seed = "1", reference;
  std::string h0, alpha0, u0, n0 = "", L, n0_step = "0.05";
  bool no_reference = false;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

void Stage(std::ostream& log, int k, const char* what) {
  log << "\n== " << k << "/4 " << what << " ==\n" << std::flush;
}

// The last lines, also with --quiet: the coefficients' count by status and
// the verdict of the report (what the refit may be used for).
void PrintOutcome(const RecalibrationReport& report, bool quiet) {
  int fitted = 0, not_identifiable = 0, not_converged = 0;
  for (const auto& c : report.fit.coefficients) {
    if (c.status == fit::EstimateStatus::kFitted) ++fitted;
    if (c.status == fit::EstimateStatus::kNotIdentifiable) ++not_identifiable;
    if (c.status == fit::EstimateStatus::kNotConverged) ++not_converged;
  }
  TextOut(quiet) << Printf(
      "coefficients: %d fitted, %d not identifiable, %d not converged (report.md says why)\n",
      fitted, not_identifiable, not_converged);
  TextOut(quiet) << Printf("verdict: %s\n", PlainVerdict(JudgeRecalibration(report)).c_str());
  std::fflush(stdout);
}

// A required whole-number option: `min` when it is not one (the
// problem is a line of *v).
long long WholeNumber(const std::string& option, const std::string& text, long long min,
                      long long max, Violations* v, const std::string& alternatives = "") {
  return RequireIntegerOption(option, text, min, max, v, alternatives).value_or(min);
}

int Analyse(const RecalibrateConfig& cfg, const RecalibrationContext& ctx, int campaign_status,
            std::chrono::steady_clock::time_point t_start, RecalibrationReport* report_out);

// "LO:HI" into a range (the default when empty); a problem is a line of *v.
fit::Range RangeOption(const std::string& option, const std::string& text, const fit::Range& dflt,
                       Violations* v) {
  if (text.empty()) return dflt;
  const auto colon = text.find(':');
  const auto lo = colon == std::string::npos ? std::nullopt
                                             : ParseOptionalNumber(option, text.substr(0, colon), v);
  const auto hi = colon == std::string::npos ? std::nullopt
                                             : ParseOptionalNumber(option, text.substr(colon + 1), v);
  if (!lo || !hi || !(*lo <= *hi)) {
    v->Add(option + " = " + text + "; must be LO:HI with LO <= HI, e.g. 2:3");
    return dflt;
  }
  return {*lo, *hi};
}

// --adaptive: a campaign designed round by round within --budget of wall time.
int RunAdaptive(const RecalibrateConfig& cfg, const fit::LawFitOptions& opt, int jobs,
                bool auto_jobs, unsigned cores) {
  Violations v;
  AdaptiveConfig a;
  if (cfg.budget.empty()) {
    v.Add("--adaptive: needs --budget DURATION (wall time, e.g. 30m)");
  } else if (const auto s = ParseDurationSeconds(cfg.budget); !s || !(*s > 0)) {
    v.Add("--budget = " + cfg.budget + "; must be a wall-time duration > 0, e.g. 1800, 30m, 1h30m");
  } else {
    a.budget_wall_s = *s;
  }
  if (!cfg.records.empty() || !cfg.campaign.empty() || !cfg.cases.empty())
    v.Add("--adaptive chooses its own cases: --records, --campaign and --cases do not apply");
  a.seed_cases = static_cast<int>(WholeNumber("--seed-cases", cfg.seed_cases, 3, 1000, &v));
  a.batch = static_cast<int>(WholeNumber("--batch", cfg.batch, 0, 1000, &v));
  a.pool = static_cast<int>(WholeNumber("--pool", cfg.pool, 3, 100000, &v));
  a.pool_seed = static_cast<std::uint64_t>(WholeNumber("--pool-seed", cfg.pool_seed, 0, 1'000'000'000'000LL, &v));
  const fs::path start_path =
      cfg.coeffs.empty() ? data::PublishedCoefficientsPath() : fs::path(cfg.coeffs);
  fit::CoefficientSet published = data::ReadCoefficientFile(start_path).set;
  published.contact_height_shape = ResolveContactHeight(cfg.shape, published, start_path.string());
  a.domain.h0_m = RangeOption("--h0", cfg.h0, published.domain.h0_m, &v);
  a.domain.alpha0_deg = RangeOption("--alpha0", cfg.alpha0, published.domain.alpha0_deg, &v);
  a.domain.u0_m_per_s = RangeOption("--u0", cfg.u0, published.domain.u0_m_per_s, &v);
  a.domain.n0 = RangeOption("--n0", cfg.n0, published.domain.n0, &v);
  a.domain.L_m = RangeOption("--L", cfg.L, published.domain.L_m, &v);
  if (const auto step = ParseOptionalNumber("--n0-step", cfg.n0_step, &v)) a.domain.n0_step = *step;
  a.cores = cores;
  a.global = cfg.estimator == "global";
  a.cross_validate = !cfg.no_cross_validation;
  // The reference: the bundled paper-resolution records, for the paper
  // preset (the same resolution), unless --reference DIR or --no-reference.
  if (!cfg.no_reference) {
    if (!cfg.reference.empty()) a.reference_records = cfg.reference;
    else if (cfg.run.preset == "paper")
      a.reference_records = data::PackagedDataDir() / "records" / "paper80";
    if (!a.reference_records.empty() && !fs::is_directory(a.reference_records))
      v.Add("--reference = " + a.reference_records.string() + ": not a folder of datasets");
  }
  v.Append(a.Validate());
  v.ThrowIfAny();
  const double unwaived_d_over_h0_max = published.domain.d_over_h0_max;
  const std::string waived = WaiveResolutionBound(cfg.run.preset, &published);
  const fs::path dir = cfg.output.empty() ? fs::path("recalibration-adaptive-" + cfg.run.preset)
                                          : fs::path(cfg.output);
  a.campaign.run = cfg.run;
  a.campaign.jobs = auto_jobs ? "auto" : std::to_string(jobs);
  a.campaign.resume = cfg.resume || cfg.force_resume;
  a.campaign.force_resume = cfg.force_resume;
  a.campaign.log = &TextOut(cfg.quiet);
  data::CheckOutputFolder("-o", dir);
  if (data::SameFile(dir / "coefficients.json", start_path))
    throw InputError("-o = '" + dir.string() + "': its coefficients.json is the input " +
                     start_path.string() + "; choose another folder");
  if (fs::exists(dir / "campaign.csv") && !a.campaign.resume)
    throw InputError("-o = '" + dir.string() +
                     "': holds an adaptive design already (campaign.csv); give --resume to go on "
                     "with it, or another folder");
  const data::FolderLock lock(dir, "-o");
  RecalibrationContext ctx;
  ctx.options = opt;
  ctx.published = published;
  ctx.waived = waived;
  ctx.preset = cfg.run.preset;
  ctx.dir = dir;
  ctx.runs = dir / "runs";
  ctx.campaign_path = dir / "campaign.csv";
  ctx.jobs = jobs;
  RecalibrationReport report;
  report.settings = {{"preset", cfg.run.preset},
                     {"design", "adaptive, budget " + cfg.budget + " of wall time"},
                     {"estimator", a.global ? "global fit (from the staged fit)" : "staged law fits"}};
  report.preset = cfg.run.preset;
  report.paper_resolution = waived.empty();
  report.unwaived_d_over_h0_max = unwaived_d_over_h0_max;
  report.campaign_file = (dir / "campaign.csv").string();
  report.published_file = start_path.string();
  report.output_dir = dir.string();
  report.created_utc = data::NowUtcIso8601();
  if (!waived.empty()) report.settings.emplace_back("validity domain", waived);
  try {
    const int status = RunAdaptiveRecalibration(a, ctx, &report, TextOut(cfg.quiet));
    TextOut(cfg.quiet) << Printf(
        "adaptive recalibration: %d cases in %s; rounds in %s, report in %s\n", report.fit.cases_in,
        FormatDuration(report.total_wall_s).c_str(), (dir / "adaptive.md").string().c_str(),
        (dir / "report.md").string().c_str());
    if (status == 0) PrintOutcome(report, cfg.quiet);
    return status;
  } catch (const InputError& e) {
    if (!fs::exists(dir / "campaign.csv")) throw;
    throw std::runtime_error(e.what());
  }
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
  v.Append(opt.Validate());
  v.ThrowIfAny();
  if (cfg.adaptive) return RunAdaptive(cfg, opt, jobs, auto_jobs, cores);
  if (!cfg.budget.empty())
    throw InputError("--budget = " + cfg.budget + ": only with --adaptive");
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
                                : "--records = '" + cfg.records + "'; must be a folder of datasets (.h5)");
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
  camp.log = &TextOut(cfg.quiet);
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
    Stage(TextOut(cfg.quiet), 1, "records and their verification");
    report.records_dir = records_dir.string();
    std::vector<std::string> ids;
    for (std::size_t b = 0, e; b < cfg.cases.size(); b = e + 1) {
      e = cfg.cases.find(',', b);
      if (e == std::string::npos) e = cfg.cases.size();
      ids.push_back(cfg.cases.substr(b, e - b));
    }
    TextOut(cfg.quiet) << Printf(
        "records: %zu dataset(s) in %s (preset %s); re-simulating the %d cheapest\n", ids.size(),
        records_dir.string().c_str(), cfg.run.preset.c_str(), verify_count);
    std::vector<std::string> failures;
    report.verification =
        VerifyRecords(ids, records_dir, campaign_path, dir / "verify", verify_count, &failures,
                      &report.verification_exact, TextOut(cfg.quiet));
    for (const auto& f : failures) report.failed_runs.push_back(f);
  } else {
    // 1. Campaign (validates every case before running any).
    Stage(TextOut(cfg.quiet), 1, "campaign");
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
  std::ostream& log = TextOut(cfg.quiet);
  Stage(log, 2, "feature extraction");
  const std::vector<fit::CaseFeatures> cases = ExtractFeatures(ctx, &files, &report, log);

  // 3. Law fits.
  Stage(log, 3, "law fits");
  FitOutcome fit = FitRecalibration(ctx, cases, files, &report, log);

  // 4. Validation: leave-one-case-out over the cases the fit used.
  Stage(log, 4, "cross-validation");
  ValidateRecalibration(ctx, cases, cfg.estimator == "global", !cfg.no_cross_validation, &fit,
                        &report, log);
  AddRecordedRunCosts(files, &report);
  WriteVerdict(ctx, report, &fit.refit);
  report.total_wall_s = Seconds(t_start);
  const fs::path report_path = WriteRecalibrationReport(ctx, &report);
  TextOut(cfg.quiet) << Printf(
      "\nrecalibration: %zu cases in %.0f s (campaign %.0f s, extraction %.1f s, fit %.1f s, "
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
  PrintOutcome(report, cfg.quiet);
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
                  "are extracted and the leave-one-out folds fitted by `cores` (auto) or N threads");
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
  cmd->add_flag("--no-cross-validation,!--cross-validation", cfg->no_cross_validation,
                "Skip the leave-one-case-out validation (--cross-validation, the default, runs "
                "it; `fit` has the same option)");
  AddContactHeightOption(cmd, &cfg->shape,
                         "Form of Eq. 17 the b law is fitted for, written into the refit's "
                         "contact_height_shape: exponential, b = beta T; tbar, b = beta t_bar (Eq. "
                         "2; cases at alpha0 = 90 have no b). Default: the --coeffs file's "
                         "(exponential for the published file)",
                         /*with_hyperbolic=*/false);
  cmd->add_option("--coeffs", cfg->coeffs,
                  "Published/start coefficient file (default data/coefficients/published.json)");
  cmd->add_flag("--adaptive", cfg->adaptive,
                "Choose the DEM cases round by round: a cheap space-filling seed, then the cases "
                "of most D-optimal gain per CPU second, until --budget (docs/next-cases.md)");
  cmd->add_option("--budget", cfg->budget, "With --adaptive: wall time for the whole job, e.g. 30m")
      ->type_name("DURATION");
  cmd->add_option("--seed-cases", cfg->seed_cases, "With --adaptive: cases of the seed (default 8)")
      ->type_name("N");
  cmd->add_option("--batch", cfg->batch, "With --adaptive: cases per round (default 2 per core)")
      ->type_name("N");
  cmd->add_option("--pool", cfg->pool, "With --adaptive: candidate cases (default 1024)")->type_name("N");
  cmd->add_option("--pool-seed", cfg->pool_seed, "With --adaptive: seed of the candidate pool (default 1)")
      ->type_name("N");
  cmd->add_option("--h0", cfg->h0, "With --adaptive: range of h0 [m] (default: the envelope)")
      ->type_name("LO:HI");
  cmd->add_option("--alpha0", cfg->alpha0, "With --adaptive: range of alpha0 [deg]")->type_name("LO:HI");
  cmd->add_option("--u0", cfg->u0, "With --adaptive: range of u0 [m/s]")->type_name("LO:HI");
  cmd->add_option("--n0", cfg->n0, "With --adaptive: range of n0 [-]")->type_name("LO:HI");
  cmd->add_option("--L", cfg->L, "With --adaptive: range of L [m]")->type_name("LO:HI");
  cmd->add_option("--n0-step", cfg->n0_step,
                  "With --adaptive: porosity resolution of the candidates (default 0.05: each "
                  "porosity costs a confined test)")
      ->type_name("X");
  cmd->add_option("--reference", cfg->reference,
                  "With --adaptive: records whose fit the widths are compared with and whose "
                  "cases are scored held out (default at the paper preset: the bundled records)")
      ->type_name("DIR");
  cmd->add_flag("--no-reference", cfg->no_reference, "With --adaptive: no reference records");
  AddRunOptions(cmd, &cfg->run);
  CLI::Option* preset = cmd->get_option("--preset");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner, preset] {
    cfg->preset_given = preset->count() > 0;
    *runner = [cfg] { return RunRecalibrate(*cfg); };
  });
}

}  // namespace impactfit::apps
