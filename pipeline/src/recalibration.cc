#include "impactfit/pipeline/recalibration.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <set>

#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/core/parallel_for.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/cross_validation_csv.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/data/fit_result_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/cross_validation.h"
#include "impactfit/fit/decay_law_fit.h"
#include "impactfit/fit/global_fit.h"
#include "impactfit/pipeline/campaign.h"
#include "impactfit/pipeline/campaign_run.h"

extern char** environ;

namespace impactfit::pipeline {
namespace {
namespace fs = std::filesystem;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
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
  ParallelFor(files.size(), jobs, [&](std::size_t i) {
    try {
      out[i] = ExtractDatasetFeatures(files[i], settings);
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  });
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

std::string ConfigText(const data::ConfigMap& c, const char* key) {
  const auto it = c.find(key);
  if (it == c.end()) return "";
  if (const auto* s = std::get_if<std::string>(&it->second)) return *s;
  if (const auto* i = std::get_if<std::int64_t>(&it->second)) return std::to_string(*i);
  char b[40];
  const auto r = std::to_chars(b, b + sizeof b, std::get<double>(it->second));  // shortest exact
  return std::string(b, r.ptr);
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

}  // namespace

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

std::vector<std::string> VerifyRecords(const std::vector<std::string>& ids, const fs::path& records,
                                       const fs::path& campaign_path, const fs::path& verify_dir,
                                       int count, std::vector<std::string>* failures,
                                       bool* all_exact, std::ostream& log) {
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
    run.log = &log;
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
    log << "verification: " << lines.back() << "\n" << std::flush;
  }
  return lines;
}


std::string WaiveResolutionBound(const std::string& preset, fit::CoefficientSet* start) {
  if (preset == "paper" || !std::isfinite(start->domain.d_over_h0_max)) return "";
  const std::string waived =
      Printf("D/h0 <= %g waived: the %s preset runs coarser (its D/h0 error is stated in "
             "docs/campaign.md)",
             start->domain.d_over_h0_max, preset.c_str());
  // Only for choosing the cases: the refit's file keeps the bound (a
  // preset's waiver never loosens the domain a designer reads).
  start->domain.d_over_h0_max = 1.0;  // a grain no larger than the flow
  return waived;
}

std::vector<fs::path> CompleteRuns(const fs::path& campaign_path, const std::string& cases,
                                   const fs::path& runs, RecalibrationReport* report) {
  // The runs to use: every selected case whose dataset is complete and did
  // not blow up (a failed case is reported, the others go on).
  Violations selection;
  const std::vector<data::CampaignCase> selected =
      SelectCases(data::ReadCampaign(campaign_path), cases, campaign_path, &selection);
  selection.ThrowIfAny();
  std::vector<fs::path> files;
  for (const auto& c : selected) {
    const fs::path f = runs / (c.id + ".h5");
    std::string why;
    if (data::IsCompleteDataset(f, &why)) files.push_back(f);
    else report->failed_runs.push_back(c.id + ": " + why);
  }
  report->cases_selected = static_cast<int>(selected.size());
  return files;
}

std::vector<fit::CaseFeatures> ExtractFeatures(const RecalibrationContext& ctx,
                                               std::vector<fs::path>* files,
                                               RecalibrationReport* report, std::ostream& log) {
  const auto t0 = std::chrono::steady_clock::now();
  ExtractionSettings settings;
  settings.default_u_m_m_per_s = ctx.published.material.u_m_m_per_s;
  settings.default_u_m_source = "published coefficients";
  settings.refuse_blow_up = true;  // a run that blew up is listed, not fitted
  settings.law_start = &ctx.published;
  settings.contact_height_shape = ctx.published.contact_height_shape;
  std::vector<std::string> extraction_failures;
  std::vector<fit::CaseFeatures> cases = ExtractAll(files, settings, ctx.jobs, &extraction_failures);
  for (auto& e : extraction_failures) {
    std::cerr << "warning: " << e << " (case left out)\n";
    report->failed_runs.push_back(e);
  }
  const fs::path features_path = ctx.dir / "features.csv";
  data::WriteFeaturesCsv(features_path, cases);
  report->extraction_wall_s = Seconds(t0);
  log << Printf("%zu cases, features written to %s (%.1f s)\n", cases.size(),
                features_path.string().c_str(), report->extraction_wall_s)
      << std::flush;
  if (cases.size() < 3)
    throw std::runtime_error("only " + std::to_string(cases.size()) +
                             " complete run(s): too few to fit (see " +
                             (ctx.runs / "index.csv").string() + ")");
  return cases;
}

FitOutcome FitRecalibration(const RecalibrationContext& ctx,
                            const std::vector<fit::CaseFeatures>& cases,
                            const std::vector<fs::path>& files, RecalibrationReport* report_out,
                            std::ostream& log) {
  RecalibrationReport& report = *report_out;
  const fit::CoefficientSet& published = ctx.published;
  const fit::LawFitOptions& opt = ctx.options;
  if (!ctx.waived.empty()) log << "validity domain: " << ctx.waived << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  FitOutcome out;
  // The force records, for the decay laws (fitted to the curves) and the
  // validation.
  out.curves = LoadCurves(files, cases, published.material.u_m_m_per_s,
                          "the decay laws and the validation");
  report.fit = fit::FitLawsToRecords(cases, out.curves.records, published, opt);
  report.fit_wall_s = Seconds(t0);
  log << fit::FormatFitTable(report.fit);
  fit::CoefficientSet& refit = out.refit;
  refit = fit::FittedCoefficientSet(
      report.fit, published, cases,
      "impactfit recalibrate (preset " + ctx.preset + ", " + std::to_string(cases.size()) +
          " cases of " + (report.records_dir.empty() ? ctx.campaign_path.filename().string()
                                                      : "the records " + report.records_dir) + ")");
  if (!ctx.waived.empty()) refit.domain.d_over_h0_max = report.unwaived_d_over_h0_max;
  report.refit_domain = refit.domain;
  const fs::path coeffs_path = ctx.dir / "coefficients.json";
  // Written now and again with its verdict once the validation is done.
  refit.fitness = {false, "validation not finished"};
  data::WriteFitResultFile(coeffs_path, report.fit, refit);
  log << Printf("wrote %s (%.1f s with %d bootstrap resamples)\n", coeffs_path.string().c_str(),
                report.fit_wall_s, opt.bootstrap_resamples)
      << std::flush;
  report.bootstrap_resamples = opt.bootstrap_resamples;
  report.include_outside = opt.include_outside;
  for (const auto& c : cases) report.u_m_by_case.push_back({c.id, c.impact.n0, c.u_m_m_per_s});
  return out;
}

void ValidateRecalibration(const RecalibrationContext& ctx,
                           const std::vector<fit::CaseFeatures>& cases, bool global,
                           bool cross_validate, FitOutcome* fit_out, RecalibrationReport* report_out,
                           std::ostream& log) {
  RecalibrationReport& report = *report_out;
  const fit::CoefficientSet& published = ctx.published;
  const fit::LawFitOptions& opt = ctx.options;
  const CaseCurves& all_curves = fit_out->curves;
  fit::CoefficientSet& refit = fit_out->refit;
  const auto t0 = std::chrono::steady_clock::now();
  if (cross_validate || global) {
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
      log << fit::FormatGlobalFit(*report.global, staged_set);
      if (report.global->converged && report.global->std_errors) {
        report.staged_fit = report.fit;
        report.fit = fit::GlobalAsChainResult(*report.staged_fit, *report.global);
        staged_refit = refit;
        refit = fit::FittedCoefficientSet(report.fit, published, cases, refit.source + ", global fit");
        if (!ctx.waived.empty()) refit.domain.d_over_h0_max = report.unwaived_d_over_h0_max;
        report.refit_domain = refit.domain;
      } else {
        report.global_note = "the global fit " +
                             std::string(report.global->converged
                                             ? "has no covariance (" + report.global->covariance_error + ")"
                                             : "did not converge (" + report.global->termination + ")") +
                             ": the staged fit is the result";
        log << report.global_note << "\n";
      }
    }
    if (cross_validate) {
      if (used.size() >= 3) {
        if (report.staged_fit) {
          report.staged_cross_validation =
              fit::LeaveOneOut(used, curves.records, published, opt, &evaluate, nullptr, ctx.jobs);
          log << "staged fit, " << fit::FormatCrossValidation(*report.staged_cross_validation)
              << "\nglobal fit (the result), ";
          report.cross_validation =
              fit::LeaveOneOut(used, curves.records, published, opt, &evaluate, &curves.curves, ctx.jobs);
        } else {
          report.cross_validation = fit::LeaveOneOut(used, curves.records, published, opt, &evaluate, nullptr, ctx.jobs);
        }
        refit.scatter = fit::ScatterOfFolds(*report.cross_validation);
        if (staged_refit && report.staged_cross_validation)
          staged_refit->scatter = fit::ScatterOfFolds(*report.staged_cross_validation);
        report.coverage = fit::LeaveOneOutCoverage(*report.cross_validation, 0.95);
        log << fit::FormatCrossValidation(*report.cross_validation);
        data::WriteCrossValidationCsv(ctx.dir / "cross_validation.csv", *report.cross_validation);
      } else {
        log << "skipped: fewer than 3 cases inside the validity domain\n";
      }
    }
    if (staged_refit) {
      staged_refit->fitness = {false, "the staged fit, for comparison: the recalibration's result "
                                      "is coefficients.json (the global fit)"};
      data::WriteFitResultFile(ctx.dir / "coefficients_staged.json", *report.staged_fit,
                               *staged_refit);
      log << Printf("wrote %s (the staged fit, for comparison)\n",
                    (ctx.dir / "coefficients_staged.json").string().c_str())
          << std::flush;
    }
  } else {
    log << "skipped (--no-cross-validation)\n";
  }
  report.validation_wall_s = Seconds(t0);
}

void AddRecordedRunCosts(const std::vector<fs::path>& files, RecalibrationReport* report) {
  // What the runs themselves cost (each dataset records its wall time), so
  // that reused runs and records are not shown as free.
  for (const auto& f : files) {
    try {
      const data::Dataset ds = data::ReadDataset(f);
      for (const auto& p : ds.provenance)
        if (auto it = p.parameters.find("wall_s"); it != p.parameters.end())
          if (const auto* w = std::get_if<double>(&it->second)) {
            report->runs_recorded_wall_s += *w;
            ++report->runs_with_recorded_wall;
            break;
          }
    } catch (const std::exception&) {
    }
  }
  report->runs_total = static_cast<int>(files.size());
}

void WriteVerdict(const RecalibrationContext& ctx, const RecalibrationReport& report,
                  fit::CoefficientSet* refit) {
  const Verdict verdict = JudgeRecalibration(report);
  refit->fitness = {verdict.for_design, PlainVerdict(verdict)};
  data::WriteFitResultFile(ctx.dir / "coefficients.json", report.fit, *refit);
}

fs::path WriteRecalibrationReport(const RecalibrationContext& ctx, RecalibrationReport* report) {
  std::string no_figures;
  report->figures = DrawFigures(ctx.dir, &no_figures);
  if (report->figures.empty()) std::cerr << "warning: no figures: " << no_figures << "\n";
  const fs::path report_path = ctx.dir / "report.md";
  data::WriteTextFileAtomic(report_path, FormatRecalibrationReport(*report, ctx.published));
  return report_path;
}

}  // namespace impactfit::pipeline
