// `impactfit design`: the next DEM cases that most shrink the uncertainty of
// the coefficients per CPU second (fit/design.h, docs/next-cases.md), written as
// a campaign file that `impactfit campaign` runs unchanged.
#include "impactfit/fit/design.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/duration.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/case_table.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/impact/presets.h"
#include "impactfit/pipeline/campaign_plan.h"
#include "report.h"

namespace impactfit::apps {
namespace {

namespace fs = std::filesystem;

struct DesignConfig {
  bool quiet = false;  // --quiet (report.h)
  std::string from, coeffs, features, candidates, targets, output;
  std::string h0, alpha0, u0, n0, L;  // LO:HI
  std::string count = "8", budget, pool = "1024", seed = "1", criterion = "d-optimal",
              preset = "quick", time_step_safety, id_prefix = "D", unknown_prior = "1";
  bool no_cost = false;
};

// "LO:HI" into a range, or the default when empty.
fit::Range ParseRange(const std::string& option, const std::string& text, const fit::Range& dflt,
                      Violations* v) {
  if (text.empty()) return dflt;
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    v->Add(option + " = " + text + "; must be LO:HI, e.g. 2:3");
    return dflt;
  }
  try {
    fit::Range r{ParseNumberOption(option, text.substr(0, colon)),
                 ParseNumberOption(option, text.substr(colon + 1))};
    if (!(r.lo <= r.hi)) v->Add(option + " = " + text + ": LO must be <= HI");
    return r;
  } catch (const InputError& e) {
    v->Add(e.what());
    return dflt;
  }
}

long long WholeOption(const std::string& option, const std::string& text, long long lo, long long hi,
                      Violations* v) {
  try {
    const double x = ParseNumberOption(option, text);
    if (x == std::floor(x) && x >= static_cast<double>(lo) && x <= static_cast<double>(hi))
      return static_cast<long long>(x);
  } catch (const InputError&) {
  }
  v->Add(option + " = " + text + "; must be a whole number in [" + std::to_string(lo) + ", " +
         std::to_string(hi) + "]");
  return lo;
}

fit::ImpactCase ToImpact(const data::CaseTableRow& r) {
  fit::ImpactCase c;
  c.h0_m = r.h0_m;
  c.alpha0_deg = r.alpha0_deg;
  c.u0_m_per_s = r.u0_m_per_s;
  c.n0 = r.n0;
  c.L_m = r.L_m;
  c.D_m = r.D_m;
  return c;
}

int RunDesign(const DesignConfig& cfg) {
  Violations v;
  // Where the current state comes from: a recalibration folder, or files.
  const fs::path from = cfg.from.empty() ? fs::path("recalibration") : fs::path(cfg.from);
  const fs::path coeffs = cfg.coeffs.empty() ? from / "coefficients.json" : fs::path(cfg.coeffs);
  const fs::path features = cfg.features.empty() ? from / "features.csv" : fs::path(cfg.features);
  for (const auto& [option, path] : {std::pair<std::string, fs::path>{"--coeffs", coeffs},
                                     {"--features", features}})
    if (!fs::is_regular_file(path))
      v.Add((cfg.from.empty() && (option == "--coeffs" ? cfg.coeffs : cfg.features).empty()
                 ? "--from = " + from.string() + ": no " + path.filename().string() +
                       " there (run `impactfit recalibrate` first, or give --from, --coeffs and "
                       "--features)"
                 : option + " = " + path.string() + ": not a readable file"));
  fit::DesignOptions opt;
  opt.count = static_cast<int>(WholeOption("--count", cfg.count, 1, 10000, &v));
  if (!cfg.budget.empty()) {
    const auto s = ParseDurationSeconds(cfg.budget);
    if (!s || !(*s > 0))
      v.Add("--cpu-budget = " + cfg.budget + "; must be a CPU duration > 0, e.g. 3600, 90m, 1h30m");
    else
      opt.budget_cpu_s = *s;
  }
  const auto criterion = fit::DesignCriterionByName(cfg.criterion);
  if (!criterion) v.Add("--criterion = " + cfg.criterion + "; must be d-optimal or band");
  else opt.criterion = *criterion;
  if (opt.criterion == fit::DesignCriterion::kPredictionBand && cfg.targets.empty())
    v.Add("--criterion = band: needs --targets CASES.csv (the cases whose bands should shrink)");
  const int pool = static_cast<int>(WholeOption("--pool", cfg.pool, 1, 100000, &v));
  const auto seed = static_cast<std::uint64_t>(WholeOption("--pool-seed", cfg.seed, 0, 1000000000000LL, &v));
  try {
    opt.unknown_prior_rel_sd = ParseNumberOption("--unknown-prior", cfg.unknown_prior);
    if (!(opt.unknown_prior_rel_sd > 0 && opt.unknown_prior_rel_sd <= 100))
      v.Add("--unknown-prior = " + cfg.unknown_prior + "; must be in (0, 100] (x |value|)");
  } catch (const InputError& e) {
    v.Add(e.what());
  }
  pipeline::RunOptions run;
  run.preset = cfg.preset;
  run.time_step_safety = cfg.time_step_safety;
  if (const std::string why = data::CaseIdProblem(cfg.id_prefix + "1"); !why.empty())
    v.Add("--id-prefix = " + cfg.id_prefix + ": " + why);
  opt.per_cpu_second = !cfg.no_cost;
  if (!impact::FindPreset(cfg.preset))
    v.Add("--preset = " + cfg.preset + "; must be one of " + impact::PresetNames());
  v.ThrowIfAny();

  std::vector<fs::path> inputs = {coeffs, features};
  if (!cfg.candidates.empty()) inputs.emplace_back(cfg.candidates);
  if (!cfg.targets.empty()) inputs.emplace_back(cfg.targets);
  data::CheckOutputFile("-o", cfg.output, inputs);

  const fit::CoefficientSet set = ReadPredictionCoefficients(coeffs);
  const std::vector<fit::CaseFeatures> training = data::ReadFeaturesCsv(features);

  // Candidates: a table, or a space-filling pool in the ranges (default: the
  // coefficient set's envelope).
  std::vector<fit::ImpactCase> cand;
  std::vector<std::string> cand_ids;
  if (!cfg.candidates.empty()) {
    for (const data::CaseTableRow& r : data::ReadCaseTable(cfg.candidates)) {
      if (!r.L_m) throw InputError(r.where + ": column L_m: empty; a candidate needs its L (m)");
      fit::ImpactCase c = ToImpact(r);
      if (auto p = c.Validate(); !p.empty()) throw InputError(r.where + ": " + p.front());
      cand.push_back(c);
      cand_ids.push_back(r.id);
    }
  } else {
    fit::DesignDomain dom;
    dom.h0_m = ParseRange("--h0", cfg.h0, set.domain.h0_m, &v);
    dom.alpha0_deg = ParseRange("--alpha0", cfg.alpha0, set.domain.alpha0_deg, &v);
    dom.u0_m_per_s = ParseRange("--u0", cfg.u0, set.domain.u0_m_per_s, &v);
    dom.n0 = ParseRange("--n0", cfg.n0, set.domain.n0, &v);
    dom.L_m = ParseRange("--L", cfg.L, set.domain.L_m, &v);
    v.Append(dom.Validate(), "--");
    v.ThrowIfAny();
    cand = fit::SpaceFillingCases(dom, pool, seed, set.domain);
  }
  if (!cfg.targets.empty())
    for (const data::CaseTableRow& r : data::ReadCaseTable(cfg.targets)) {
      fit::ImpactCase c = ToImpact(r);
      if (auto p = c.Validate(); !p.empty()) throw InputError(r.where + ": " + p.front());
      opt.targets.push_back(c);
    }

  std::vector<fit::DesignCandidate> candidates;
  int unplanned = 0;
  std::string first_why;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    std::string why;
    const auto cpu = pipeline::ExpectedCpuSeconds(cand[i], run, &why);
    if (!cpu) {
      if (!cfg.candidates.empty()) throw InputError("candidate " + std::to_string(i + 1) + ": " + why);
      if (first_why.empty()) first_why = why;
      ++unplanned;
      continue;
    }
    candidates.push_back({cand_ids.size() > i && !cand_ids[i].empty() ? cand_ids[i] : "", cand[i], *cpu});
  }
  if (candidates.empty())
    throw InputError("no candidate case can be planned at preset " + cfg.preset + ": " + first_why);

  const fit::DesignResult d = fit::ProposeDesign(set, training, candidates, opt);
  if (d.picks.empty())
    throw InputError("--cpu-budget = " + cfg.budget + ": no candidate fits in it (the cheapest costs " +
                     FormatDuration(std::min_element(candidates.begin(), candidates.end(),
                                                     [](const auto& a, const auto& b) {
                                                       return a.cpu_s < b.cpu_s;
                                                     })->cpu_s) +
                     " CPU)");

  // The campaign file.
  std::vector<data::CampaignCase> rows;
  data::CampaignExtraColumns extra;
  extra.names = {"rank", "expected_gain", "cpu_s", "gain_per_cpu_s"};
  const int width = static_cast<int>(std::to_string(d.picks.size()).size());
  for (std::size_t k = 0; k < d.picks.size(); ++k) {
    const fit::DesignPick& p = d.picks[k];
    const fit::DesignCandidate& c = candidates[p.candidate];
    data::CampaignCase row;
    std::string num = std::to_string(k + 1);
    num.insert(0, static_cast<std::size_t>(std::max(0, width - static_cast<int>(num.size()))), '0');
    row.id = c.id.empty() ? cfg.id_prefix + num : c.id;
    row.group = "design";
    row.h0_m = c.impact.h0_m;
    row.alpha0_deg = c.impact.alpha0_deg;
    row.L_m = c.impact.L_m.value_or(0.0);
    row.n0 = c.impact.n0;
    row.u0_m_per_s = c.impact.u0_m_per_s;
    rows.push_back(row);
    extra.cells.push_back({std::to_string(k + 1), Printf("%.6g", p.gain), Printf("%.1f", p.cpu_s),
                           Printf("%.6g", p.gain_per_cpu_s)});
  }
  std::vector<std::string> comments = {
      "impactfit design: criterion " + std::string(fit::ToString(opt.criterion)) +
          (opt.per_cpu_second ? " per CPU second" : "") + ", " + std::to_string(d.picks.size()) +
          " of " + std::to_string(candidates.size()) + " candidates, preset " + cfg.preset,
      "coefficients " + coeffs.string() + ", training features " + features.string() + " (" +
          std::to_string(training.size()) + " cases)",
      Printf("expected CPU %.0f s (%s); log det gain %.4g", d.cpu_s, FormatDuration(d.cpu_s).c_str(),
             d.log_det_gain)};
  data::WriteCampaign(cfg.output, rows, comments, extra);

  // The report on stdout.
  std::ostringstream out;
  out << "Proposed " << d.picks.size() << " of " << candidates.size() << " candidate cases ("
      << fit::ToString(opt.criterion) << (opt.per_cpu_second ? ", per CPU second" : "")
      << ", preset " << cfg.preset << ")";
  if (unplanned) out << "; " << unplanned << " candidates left out (" << first_why << ")";
  out << "\n\n";
  out << Printf("%-8s %6s %6s %6s %6s %6s %8s %10s %12s\n", "id", "h0", "alpha0", "u0", "n0", "L",
                "Fr0", "CPU [s]", "gain");
  for (std::size_t k = 0; k < d.picks.size(); ++k) {
    const fit::DesignCandidate& c = candidates[d.picks[k].candidate];
    out << Printf("%-8s %6.2f %6.0f %6.1f %6.3f %6.0f %8.3f %10.1f %12.4g\n", rows[k].id.c_str(),
                  c.impact.h0_m, c.impact.alpha0_deg, c.impact.u0_m_per_s, c.impact.n0,
                  c.impact.L_m.value_or(0.0), c.impact.Froude(), c.cpu_s, d.picks[k].gain);
  }
  out << Printf("\nexpected CPU: %.0f s (%s); log det gain %.4g", d.cpu_s,
                FormatDuration(d.cpu_s).c_str(), d.log_det_gain);
  if (!opt.targets.empty())
    out << Printf("; mean 95 %% band width of the targets (log) %.4f -> %.4f", d.band_width_before,
                  d.band_width_after);
  out << "\n\nPredicted 95 % interval widths of the coefficients:\n";
  out << Printf("%-14s %12s %12s %8s\n", "coefficient", "now", "after", "ratio");
  for (const fit::CoefficientWidth& w : d.widths)
    out << Printf("%-14s %12.4g %12.4g %8.3f%s\n",
                  std::string(fit::CoefficientTable()[fit::Index(w.id)].name).c_str(), w.before,
                  w.after, w.after / w.before, w.from_prior ? "  (no variance: vague prior)" : "");
  out << "\nNoise model:\n";
  for (const std::string& n : d.notes) out << "  " << n << "\n";
  TextOut(cfg.quiet) << out.str();
  TextOut(cfg.quiet) << "\nWrote " << cfg.output << " (run it with: impactfit campaign "
                     << cfg.output << " --preset " << cfg.preset << " -o RUNS)\n";
  return 0;
}

}  // namespace

void AddDesignCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<DesignConfig>();
  CLI::App* cmd = app.add_subcommand(
      "design",
      "Propose the next DEM cases that most shrink the coefficients' uncertainty per CPU second; "
      "writes a campaign file");
  cmd->add_option("--from", cfg->from,
                  "Recalibration folder holding coefficients.json and features.csv "
                  "(default: recalibration, the main job's output)")
      ->type_name("DIR");
  cmd->add_option("--coeffs", cfg->coeffs, "Coefficient file with its covariance (overrides --from)")
      ->type_name("FILE");
  cmd->add_option("--features", cfg->features,
                  "Feature table of the cases the coefficients were fitted to (overrides --from)")
      ->type_name("FILE");
  cmd->add_option("--candidates", cfg->candidates,
                  "Case table of candidate cases (default: a space-filling pool in the ranges)")
      ->type_name("FILE");
  cmd->add_option("--h0", cfg->h0, "Candidate range of h0 [m] (default: the coefficients' envelope)")
      ->type_name("LO:HI");
  cmd->add_option("--alpha0", cfg->alpha0, "Candidate range of alpha0 [deg]")->type_name("LO:HI");
  cmd->add_option("--u0", cfg->u0, "Candidate range of u0 [m/s]")->type_name("LO:HI");
  cmd->add_option("--n0", cfg->n0, "Candidate range of n0 [-]")->type_name("LO:HI");
  cmd->add_option("--L", cfg->L, "Candidate range of L [m]")->type_name("LO:HI");
  cmd->add_option("--pool", cfg->pool, "Size of the space-filling candidate pool (default 1024)")
      ->type_name("N");
  CLI::Option* pool_seed =
      cmd->add_option("--pool-seed", cfg->seed, "Seed of the candidate pool (default 1)")->type_name("N");
  AddDeprecatedAlias(cmd, pool_seed, "--seed", &cfg->seed, "elsewhere --seed is the packing seed");
  cmd->add_option("--count", cfg->count, "Cases to propose (default 8)")->type_name("K");
  CLI::Option* cpu_budget =
      cmd->add_option("--cpu-budget", cfg->budget,
                      "CPU time the proposed cases may cost together, e.g. 1h, 90m, 5400")
          ->type_name("DURATION");
  AddDeprecatedAlias(cmd, cpu_budget, "--budget", &cfg->budget,
                     "CPU time; recalibrate --adaptive --budget is wall time");
  cmd->add_option("--criterion", cfg->criterion,
                  "d-optimal (coefficients' joint uncertainty, default) or band (the prediction "
                  "bands of --targets)")
      ->type_name("NAME");
  cmd->add_option("--targets", cfg->targets, "Case table of the cases whose bands should shrink")
      ->type_name("FILE");
  cmd->add_option("--preset", cfg->preset, "Preset the cases will run at, for their cost (default quick, as for every "
                  "command; paper for the paper's resolution)")
      ->type_name("NAME");
  cmd->add_option("--time-step-safety", cfg->time_step_safety,
                  "Time-step safety factor the cases will run at, for their cost (default: the preset's)")
      ->type_name("X");
  cmd->add_flag("--no-cost", cfg->no_cost, "Rank by gain alone, not by gain per CPU second");
  cmd->add_option("--unknown-prior", cfg->unknown_prior,
                  "Prior sd of a coefficient without a variance, as a multiple of |value| (default 1)")
      ->type_name("X");
  cmd->add_option("--id-prefix", cfg->id_prefix, "Prefix of the proposed case ids (default D)")
      ->type_name("TEXT");
  cmd->add_option("-o,--output", cfg->output, "Campaign file to write")->required()->type_name("FILE");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunDesign(*cfg); }; });
}

}  // namespace impactfit::apps
