// `impactfit fit`: the staged Ceres fits of the seven laws (18 coefficients)
// over per-case features, with standard errors, 95 % intervals, an optional
// case bootstrap and validity-domain checks; writes COEFFS.json for
// `predict --coeffs`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/fit_result_file.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/cross_validation.h"
#include "impactfit/fit/decay_law_fit.h"
#include "impactfit/fit/global_fit.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/pipeline/feature_sources.h"
#include "report.h"

namespace impactfit::apps {
using namespace impactfit::pipeline;  // the steps these options drive
namespace {

struct FitConfig {
  bool quiet = false;  // --quiet (report.h)
  std::vector<std::string> inputs;
  std::vector<std::string> laws;
  std::vector<std::string> weights;  // source=weight
  std::string shape;  // --contact-height; empty: the start file's
  std::string output, coeffs, loss = "none", loss_scale = "1", bootstrap = "0", seed = "1", um,
              decay_laws = "curves";
  bool decay_laws_given = false;
  bool include_outside = false;
  bool include_doubtful = false;
  bool cross_validate = false;
  bool global = false;
  bool output_given = false;
};

int RunFit(const FitConfig& cfg) {
  Violations v;
  fit::LawFitOptions opt;
  opt.laws = cfg.laws;
  {
    const auto& names = fit::LawNames();
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ",") + std::string(n);
    for (const auto& law : cfg.laws)
      if (std::find(names.begin(), names.end(), law) == names.end())
        v.Add("--laws = " + law + "; must be among " + all);
  }
  opt.loss = cfg.loss == "huber"    ? fit::RobustLoss::kHuber
             : cfg.loss == "cauchy" ? fit::RobustLoss::kCauchy
                                    : fit::RobustLoss::kNone;
  // Each option is checked once, by its own name; a value that does not
  // parse is reported without further consequences.
  auto number = [&v](const std::string& option, const std::string& text) -> std::optional<double> {
    try {
      return ParseNumberOption(option, text);
    } catch (const InputError& e) {
      v.Add(e.what());
      return std::nullopt;
    }
  };
  if (const auto s = number("--loss-scale", cfg.loss_scale)) {
    if (!(*s > 0)) v.Add("--loss-scale = " + cfg.loss_scale + "; must be > 0");
    else opt.loss_scale = *s;
  }
  opt.bootstrap_resamples = static_cast<int>(
      ParseIntegerOption("--bootstrap", cfg.bootstrap, 0, 1'000'000, &v).value_or(0));
  opt.seed = static_cast<std::uint64_t>(
      ParseIntegerOption("--bootstrap-seed", cfg.seed, 0, 1'000'000'000'000LL, &v).value_or(0));
  opt.include_outside = cfg.include_outside;
  opt.include_doubtful = cfg.include_doubtful;
  opt.decay_laws_from_curves = cfg.decay_laws == "curves";
  if (!cfg.um.empty())
    if (const auto um = number("--um", cfg.um)) {
      if (!(*um > 0 && *um <= 10000)) v.Add("--um = " + cfg.um + "; must be in (0, 10000] (m/s)");
      else opt.u_m_m_per_s = *um;
    }
  std::map<std::string, double> weight_of;
  for (const auto& w : cfg.weights) {
    const auto eq = w.find('=');
    if (eq == std::string::npos || eq == 0) {
      v.Add("--weight = " + w + "; must be SOURCE=WEIGHT, e.g. flume=2");
      continue;
    }
    const std::string source = w.substr(0, eq);
    if (!data::ParseDatasetSource(source)) {
      v.Add("--weight = " + w + ": SOURCE must be dem, flume, field or synthetic");
      continue;
    }
    if (const auto x = number("--weight " + source, w.substr(eq + 1))) {
      if (!(*x > 0)) v.Add("--weight = " + w + ": WEIGHT must be > 0");
      else weight_of[source] = *x;
    }
  }
  v.ThrowIfAny();
  v.Append(opt.Validate());
  v.ThrowIfAny();

  const std::filesystem::path start_path =
      cfg.coeffs.empty() ? data::PublishedCoefficientsPath() : std::filesystem::path(cfg.coeffs);
  const auto files = ExpandInputs(cfg.inputs);
  if (cfg.output_given) {
    std::vector<std::filesystem::path> inputs = files;
    inputs.push_back(start_path);
    data::CheckOutputFile("-o", cfg.output, inputs);
  }
  if (cfg.cross_validate || cfg.global)
    for (const auto& f : files)
      if (f.extension() != ".h5")
        throw InputError(f.string() + ": " +
                         (cfg.cross_validate ? std::string("--cross-validation") : std::string("--global")) +
                         " needs datasets (.h5) with their records, not feature tables");
  // The decay laws come from the curves when every input has them; from
  // feature tables only when asked for or when they are all there is.
  const bool all_datasets = std::all_of(files.begin(), files.end(),
                                        [](const auto& f) { return f.extension() == ".h5"; });
  if (opt.decay_laws_from_curves && !all_datasets) {
    if (cfg.decay_laws_given)
      for (const auto& f : files)
        if (f.extension() != ".h5")
          throw InputError(f.string() + ": --decay-laws curves needs datasets (.h5) with their "
                           "records, not feature tables");
    opt.decay_laws_from_curves = false;
    TextOut(cfg.quiet) << Printf(
        "c1 and c2 laws fitted to the per-case features (feature tables carry no curves)\n");
  }
  const fit::CoefficientSet start = [&] {
    fit::CoefficientSet s = data::ReadCoefficientFile(start_path).set;
    s.contact_height_shape = ResolveContactHeight(cfg.shape, s, start_path.string());
    return s;
  }();
  ExtractionSettings settings;
  settings.contact_height_shape = start.contact_height_shape;
  settings.default_u_m_m_per_s = opt.u_m_m_per_s.value_or(start.material.u_m_m_per_s);
  settings.law_start = &start;
  std::vector<fit::CaseFeatures> cases = LoadFeatures(files, settings);
  for (auto& c : cases)
    if (auto it = weight_of.find(c.source); it != weight_of.end()) c.weight *= it->second;
  std::optional<CaseCurves> curves;
  if (opt.decay_laws_from_curves || cfg.cross_validate || cfg.global)
    curves = LoadCurves(files, cases, settings.default_u_m_m_per_s,
                        cfg.cross_validate || cfg.global ? "--cross-validation and --global"
                                                         : "--decay-laws curves");
  const fit::FitChainResult result =
      curves ? fit::FitLawsToRecords(cases, curves->records, start, opt) : fit::FitLaws(cases, start, opt);

  TextOut(cfg.quiet) << Printf("fit of %d cases from %zu file(s); start and published values: %s\n",
                               result.cases_in, files.size(), start_path.string().c_str());
  if (!result.outside_domain.empty())
    TextOut(cfg.quiet) << Printf(
        "left out: %zu cases outside the validity domain (listed below; "
        "--include-outside keeps them)\n",
        result.outside_domain.size());
  TextOut(cfg.quiet) << fit::FormatFitTable(result);
  std::ostringstream source;
  source << "impactfit fit (" << result.cases_in << " cases";
  for (const auto& f : files) source << ", " << f.filename().string();
  source << ")";
  if (cfg.cross_validate || cfg.global) {
    if (cfg.cross_validate)
      TextOut(cfg.quiet) << '\n'
                         << fit::FormatCrossValidation(
                                fit::LeaveOneOut(cases, curves->records, start, opt, nullptr, nullptr,
                                                 static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))));
    if (cfg.global) {
      const fit::CoefficientSet staged = fit::FittedCoefficientSet(result, start, cases, "staged");
      TextOut(cfg.quiet) << '\n'
                         << fit::FormatGlobalFit(fit::FitGlobal(curves->curves, staged,
                                                                fit::GlobalOptionsFor(result)),
                                                 staged);
    }
  }
  // Written last: a later failure (bad input found by --cross-validate or
  // --global) leaves no coefficient file behind.
  if (cfg.output_given) {
    const fit::CoefficientSet fitted =
        fit::FittedCoefficientSet(result, start, cases, source.str().substr(0, 2000));
    data::WriteFitResultFile(cfg.output, result, fitted);
    TextOut(cfg.quiet) << Printf("wrote %s\n", cfg.output.c_str());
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
  CLI::Option* output =
      cmd->add_option("-o,--output", cfg->output, "Coefficient file to write (JSON; predict --coeffs)");
  cmd->add_option("--laws", cfg->laws, "Laws to fit (default all): a1,kres,cn,b,ur,c1,c2")
      ->delimiter(',');
  cmd->add_option("--bootstrap", cfg->bootstrap, "Case-bootstrap resamples (default 0)");
  CLI::Option* bootstrap_seed =
      cmd->add_option("--bootstrap-seed", cfg->seed, "Bootstrap seed (default 1)")->type_name("N");
  AddDeprecatedAlias(cmd, bootstrap_seed, "--seed", &cfg->seed,
                     "the same bootstrap seed; elsewhere --seed is the packing seed");
  cmd->add_option("--loss", cfg->loss, "Robust loss: none (default), huber, cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  cmd->add_option("--loss-scale", cfg->loss_scale, "Robust loss scale (whitened units, default 1)");
  cmd->add_flag("--include-outside", cfg->include_outside,
                "Keep cases outside the validity domain (left out and listed by default)");
  cmd->add_flag("--include-doubtful", cfg->include_doubtful,
                "Let doubtful features enter the law fits (left out and listed by default)");
  cmd->add_option("--um", cfg->um, "u_m [m/s] for cases without a measured one (u_r law)");
  cmd->add_option("--decay-laws", cfg->decay_laws,
                  "c1 and c2 laws (Eqs. 21-24) fitted to the force curves with every other term "
                  "from its law (curves, default when every input is a dataset) or to the per-case "
                  "c1, c2 (features)")
      ->check(CLI::IsMember({"curves", "features"}))
      ->each([cfg](const std::string&) { cfg->decay_laws_given = true; });
  cmd->add_flag("--global", cfg->global,
                "Then fit all 18 coefficients jointly to the whole curves (Eq. 7, and h(t) with "
                "Eq. 17 where recorded), from the staged values; needs datasets");
  CLI::Option* cross_validation = cmd->add_flag("--cross-validation", cfg->cross_validate,
                "Leave-one-case-out: refit without each case and predict its record (published "
                "vs refitted: NRMSE, peak, impulse, residual errors); needs datasets");
  AddDeprecatedAlias(cmd, cross_validation, "--cross-validate", &cfg->cross_validate);
  cmd->add_option("--weight", cfg->weights, "Per-source weight, e.g. --weight flume=2")
      ->delimiter(',');
  cmd->add_option("--coeffs", cfg->coeffs, "Start/published coefficient file (default published)");
  AddContactHeightOption(cmd, &cfg->shape,
                         "Form of Eq. 17 the b law is fitted for, written into -o's "
                         "contact_height_shape: exponential, b = beta T; tbar, b = beta t_bar (Eq. "
                         "2; cases at alpha0 = 90 have no b). Default: the --coeffs file's "
                         "(exponential for the published file)",
                         /*with_hyperbolic=*/false);
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner, output] {
    cfg->output_given = output->count() > 0;
    *runner = [cfg] { return RunFit(*cfg); };
  });
}

}  // namespace impactfit::apps
