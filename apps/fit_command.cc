// `impactfit fit`: the staged Ceres fits of the seven laws (18 coefficients)
// over per-case features, with standard errors, 95 % intervals, an optional
// case bootstrap and validity-domain checks; writes COEFFS.json for
// `predict --coeffs`.
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "case_options.h"
#include "commands.h"
#include "feature_sources.h"
#include "impactfit/core/error.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/fit/cross_validation.h"
#include "impactfit/fit/global_fit.h"
#include "impactfit/data/fit_result_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/law_fits.h"

namespace impactfit::apps {
namespace {

struct FitConfig {
  std::vector<std::string> inputs;
  std::vector<std::string> laws;
  std::vector<std::string> weights;  // source=weight
  std::string output, coeffs, loss = "none", loss_scale = "1", bootstrap = "0", seed = "1", um;
  bool include_outside = false;
  bool include_doubtful = false;
  bool cross_validate = false;
  bool global = false;
};

int RunFit(const FitConfig& cfg) {
  Violations v;
  fit::LawFitOptions opt;
  opt.laws = cfg.laws;
  opt.loss = cfg.loss == "huber"    ? fit::RobustLoss::kHuber
             : cfg.loss == "cauchy" ? fit::RobustLoss::kCauchy
                                    : fit::RobustLoss::kNone;
  auto number = [&v](const std::string& option, const std::string& text) {
    try {
      return ParseNumberOption(option, text);
    } catch (const InputError& e) {
      v.Add(e.what());
      return 0.0;
    }
  };
  opt.loss_scale = number("--loss-scale", cfg.loss_scale);
  const double boot = number("--bootstrap", cfg.bootstrap);
  const double seed = number("--seed", cfg.seed);
  if (boot != static_cast<double>(static_cast<long long>(boot)) || boot < 0)
    v.Add("--bootstrap = " + cfg.bootstrap + ": must be a whole number >= 0");
  if (seed != static_cast<double>(static_cast<long long>(seed)) || seed < 0)
    v.Add("--seed = " + cfg.seed + ": must be a whole number >= 0");
  opt.bootstrap_resamples = static_cast<int>(boot);
  opt.seed = static_cast<std::uint64_t>(seed);
  opt.include_outside = cfg.include_outside;
  opt.include_doubtful = cfg.include_doubtful;
  if (!cfg.um.empty()) opt.u_m_m_per_s = number("--um", cfg.um);
  std::map<std::string, double> weight_of;
  for (const auto& w : cfg.weights) {
    const auto eq = w.find('=');
    if (eq == std::string::npos || eq == 0) {
      v.Add("--weight = " + w + ": must be SOURCE=WEIGHT, e.g. flume=2");
      continue;
    }
    weight_of[w.substr(0, eq)] = number("--weight " + w.substr(0, eq), w.substr(eq + 1));
  }
  for (auto& m : opt.Validate()) v.Add(std::move(m));
  v.ThrowIfAny();

  const std::filesystem::path start_path =
      cfg.coeffs.empty() ? data::PublishedCoefficientsPath() : std::filesystem::path(cfg.coeffs);
  const fit::CoefficientSet start = data::ReadCoefficientFile(start_path).set;
  const auto files = ExpandInputs(cfg.inputs);
  ExtractionSettings settings;
  settings.default_u_m_m_per_s = opt.u_m_m_per_s.value_or(start.material.u_m_m_per_s);
  settings.law_start = &start;
  std::vector<fit::CaseFeatures> cases = LoadFeatures(files, settings);
  for (auto& c : cases)
    if (auto it = weight_of.find(c.source); it != weight_of.end()) c.weight *= it->second;
  const fit::FitChainResult result = fit::FitLaws(cases, start, opt);

  std::printf("fit of %d cases from %zu file(s); start and published values: %s\n",
              result.cases_in, files.size(), start_path.string().c_str());
  if (!result.outside_domain.empty())
    std::printf("left out: %zu cases outside the validity domain (listed below; "
                "--include-outside keeps them)\n",
                result.outside_domain.size());
  std::cout << fit::FormatFitTable(result);
  std::ostringstream source;
  source << "impactfit fit (" << result.cases_in << " cases";
  for (const auto& f : files) source << ", " << f.filename().string();
  source << ")";
  if (!cfg.output.empty()) {
    const fit::CoefficientSet fitted =
        fit::FittedCoefficientSet(result, start, cases, source.str().substr(0, 2000));
    data::WriteFitResultFile(cfg.output, result, fitted);
    std::printf("wrote %s\n", cfg.output.c_str());
  }
  if (cfg.cross_validate || cfg.global) {
    const CaseCurves curves =
        LoadCurves(files, cases, settings.default_u_m_m_per_s, "--cross-validate and --global");
    if (cfg.cross_validate)
      std::cout << '\n' << fit::FormatCrossValidation(fit::LeaveOneOut(cases, curves.records, start, opt));
    if (cfg.global) {
      const fit::CoefficientSet staged = fit::FittedCoefficientSet(result, start, cases, "staged");
      std::cout << '\n' << fit::FormatGlobalFit(fit::FitGlobal(curves.curves, staged), staged);
    }
  }
  // Exit 1 when a fit failed to converge or when the data identified no
  // coefficient at all; a law the data cannot inform is a result (exit 0).
  return FitExitCode(result);
}

}  // namespace

void AddFitCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<FitConfig>();
  CLI::App* cmd = app.add_subcommand(
      "fit", "Re-derive the 18 coefficients from per-case features (Ceres), with uncertainty");
  cmd->add_option("inputs", cfg->inputs,
                  "Datasets (.h5), feature tables (.csv from `impactfit extract`), or folders of them")
      ->required();
  cmd->add_option("-o,--output", cfg->output, "Coefficient file to write (JSON; predict --coeffs)");
  cmd->add_option("--laws", cfg->laws, "Laws to fit (default all): a1,kres,cn,b,ur,c1,c2")
      ->delimiter(',');
  cmd->add_option("--bootstrap", cfg->bootstrap, "Case-bootstrap resamples (default 0)");
  cmd->add_option("--seed", cfg->seed, "Bootstrap seed (default 1)");
  cmd->add_option("--loss", cfg->loss, "Robust loss: none (default), huber, cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  cmd->add_option("--loss-scale", cfg->loss_scale, "Robust loss scale (whitened units, default 1)");
  cmd->add_flag("--include-outside", cfg->include_outside,
                "Keep cases outside the validity domain (left out and listed by default)");
  cmd->add_flag("--include-doubtful", cfg->include_doubtful,
                "Let doubtful features enter the law fits (left out and listed by default)");
  cmd->add_option("--um", cfg->um, "u_m [m/s] for cases without a measured one (u_r law)");
  cmd->add_flag("--global", cfg->global,
                "Then fit all 18 coefficients jointly to the whole curves (Eq. 7, and h(t) with "
                "Eq. 17 where recorded), from the staged values; needs datasets");
  cmd->add_flag("--cross-validate", cfg->cross_validate,
                "Leave-one-case-out: refit without each case and predict its record (published "
                "vs refitted: NRMSE, peak, impulse, residual errors); needs datasets");
  cmd->add_option("--weight", cfg->weights, "Per-source weight, e.g. --weight flume=2")
      ->delimiter(',');
  cmd->add_option("--coeffs", cfg->coeffs, "Start/published coefficient file (default published)");
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunFit(*cfg); }; });
}

}  // namespace impactfit::apps
