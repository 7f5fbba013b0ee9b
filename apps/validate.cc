// `impactfit validate`: the loading function (published or refitted) against
// measured or simulated datasets: NRMSE of f(t), signed relative errors on the
// peak force, impulse and residual force, and every validity condition.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/validation.h"
#include "impactfit/fit/validity.h"
#include "impactfit/pipeline/feature_sources.h"
#include "impactfit/pipeline/run_record.h"
#include "report.h"

namespace impactfit::apps {
using namespace impactfit::pipeline;  // the steps these options drive
namespace {

struct ValidateConfig {
  bool quiet = false;  // --quiet (report.h)
  std::vector<std::string> inputs;
  std::string coeffs, output, um;
  std::string shape;  // --contact-height; empty: the coefficient file's
  bool output_given = false;
};

nlohmann::json OptionalNumber(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

int RunValidate(const ValidateConfig& cfg) {
  const std::filesystem::path coeffs_path =
      cfg.coeffs.empty() ? data::PublishedCoefficientsPath() : std::filesystem::path(cfg.coeffs);
  fit::CoefficientSet set = ReadPredictionCoefficients(coeffs_path);
  const fit::ContactHeightShape shape = ResolveContactHeight(cfg.shape, set, coeffs_path.string());
  if (!cfg.um.empty()) {
    set.material.u_m_m_per_s = ParseNumberOption("--um", cfg.um);
    if (!(set.material.u_m_m_per_s > 0)) throw InputError("--um = " + cfg.um + "; must be > 0 (m/s)");
  }
  const auto files = ExpandInputs(cfg.inputs);
  if (cfg.output_given) {
    std::vector<std::filesystem::path> inputs = files;
    inputs.push_back(coeffs_path);
    data::CheckOutputFile("-o", cfg.output, inputs);
  }
  for (const auto& file : files)
    if (file.extension() != ".h5")
      throw InputError(file.string() + ": validate reads datasets (.h5)");
  ExtractionSettings settings;
  settings.default_u_m_m_per_s = set.material.u_m_m_per_s;
  settings.law_start = &set;
  settings.contact_height_shape = shape;
  nlohmann::json out = nlohmann::json::array();
  TextOut(cfg.quiet) << Printf("coefficients: %s\n", coeffs_path.string().c_str());
  TextOut(cfg.quiet) << Printf("%-16s %-7s %7s %8s %8s %8s %8s %9s  %s\n", "dataset", "source",
                               "Fr0", "nrmse", "peak", "impulse", "residual", "validity",
                               "failed conditions");
  for (const auto& file : files) {
    if (file.extension() != ".h5")
      throw InputError(file.string() + ": validate reads datasets (.h5)");
    const data::Dataset ds = data::ReadDataset(file);
    const data::Channel* force = ds.series.Find(data::kForceChannel);
    if (force == nullptr || force->components != 1)
      throw InputError(file.string() + ": /time_series has no scalar channel force_kN_per_m");
    const fit::ImpactCase impact = ds.inputs.ToImpactCase();
    // Measured residual force from the features (mean over the at-rest window).
    const fit::CaseFeatures features = ExtractDatasetFeatures(file, settings);
    fit::CoefficientSet case_set = set;
    if (cfg.um.empty())
      if (const auto um = ReadRunRecord(ds).u_m_m_per_s) case_set.material.u_m_m_per_s = *um;
    const fit::LoadingFunction lf(impact, case_set, shape);
    std::optional<double> f_res;
    if (features.f_res_kN_per_m.usable()) f_res = features.f_res_kN_per_m.value;
    const fit::CurveComparison c =
        fit::CompareWithRecord(lf, ds.series.t_s, force->values, f_res);
    const fit::ValidityReport validity = fit::CheckValidity(impact, set.domain);
    std::string failed;
    for (const auto& cond : validity.conditions)
      if (cond.status == fit::ConditionStatus::kFail)
        failed += (failed.empty() ? "" : ", ") + cond.name;
    char residual[32] = "-";
    if (c.residual_error) std::snprintf(residual, sizeof residual, "%+.3f", *c.residual_error);
    TextOut(cfg.quiet) << Printf(
        "%-16s %-7s %7.3f %8.3f %+8.3f %+8.3f %8s %9s  %s\n", ds.id.c_str(),
        data::ToString(ds.source), impact.Froude(), c.nrmse, c.peak_error, c.impulse_error,
        residual, validity.AnyFail() ? "outside" : (validity.AnyUnknown() ? "partial" : "inside"),
        failed.c_str());
    out.push_back({{"dataset", file.string()},
                   {"id", ds.id},
                   {"source", data::ToString(ds.source)},
                   {"Fr0", impact.Froude()},
                   {"nrmse", c.nrmse},
                   {"peak_error", c.peak_error},
                   {"impulse_error", c.impulse_error},
                   {"residual_error", OptionalNumber(c.residual_error)},
                   {"measured_peak_kN_per_m", c.measured_peak_kN_per_m},
                   {"predicted_peak_kN_per_m", c.predicted_peak_kN_per_m},
                   {"measured_impulse_kNs_per_m", c.measured_impulse_kNs_per_m},
                   {"predicted_impulse_kNs_per_m", c.predicted_impulse_kNs_per_m},
                   {"measured_f_res_kN_per_m", OptionalNumber(f_res)},
                   {"predicted_f_res_kN_per_m", lf.ResidualForce_kN_per_m()},
                   {"samples", c.samples},
                   {"validity", ValidityJson(validity)}});
  }
  TextOut(cfg.quiet) << Printf(
      "errors are signed and relative: predicted/measured - 1; nrmse = RMS(f_pred - "
      "f_meas)/max f_meas\n");
  if (cfg.output_given) {
    data::AtomicTextFile file(cfg.output);
    nlohmann::json j{{"coefficients", coeffs_path.string()}, {"datasets", out}};
    AddSchema(&j, "validate");
    file.stream() << j.dump(2) << '\n';
    file.Commit();
    TextOut(cfg.quiet) << Printf("wrote %s\n", cfg.output.c_str());
  }
  return 0;
}

}  // namespace

void AddValidateCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<ValidateConfig>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "The loading function against measured or simulated datasets");
  cmd->add_option("inputs", cfg->inputs, "Datasets (.h5) or folders of them")->required();
  cmd->add_option("--coeffs", cfg->coeffs, "Coefficient file (default published)");
  cmd->add_option("--um", cfg->um, "u_m [m/s] for every dataset (default: the dataset's or the "
                                   "coefficient file's)");
  AddContactHeightOption(cmd, &cfg->shape,
                         "Form of the reconstructed Eq. 17 (default: the coefficient file's "
                         "contact_height_shape, exponential for the published file)",
                         /*with_hyperbolic=*/true);
  CLI::Option* output = cmd->add_option("-o,--output", cfg->output, "Write the comparison as JSON");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner, output] {
    cfg->output_given = output->count() > 0;
    *runner = [cfg] { return RunValidate(*cfg); };
  });
}

}  // namespace impactfit::apps
