// `impactfit extract`: per-case features of datasets (DEM runs or ingested
// measurements) into a feature table (CSV) for `impactfit fit`.
#include <cmath>
#include <cstdio>
#include <memory>
#include <utility>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/data/paths.h"
#include "impactfit/pipeline/feature_sources.h"
#include "report.h"

namespace impactfit::apps {
using namespace impactfit::pipeline;  // the steps these options drive
namespace {

struct ExtractConfig {
  bool quiet = false;  // --quiet (report.h)
  std::vector<std::string> inputs;
  std::string output, um, coeffs;
  std::string shape;  // --contact-height; empty: the coefficient file's
  bool notes = false;
};

// Every feature that is not good, with the note that says why.
void PrintNotes(const fit::CaseFeatures& c) {
  const std::pair<const char*, const fit::Measured*> all[] = {
      {"f_p", &c.f_p_kN_per_m},   {"t_p", &c.t_p_s},       {"T", &c.period_s},
      {"u_r", &c.u_r_m_per_s},    {"f_res", &c.f_res_kN_per_m}, {"h_res", &c.h_res_m},
      {"k_res*", &c.k_res_star},  {"t_bar", &c.t_bar_s},   {"t_p/t_bar", &c.tp_over_tbar},
      {"growth rate", &c.growth_rate_per_s}, {"b", &c.b},   {"c1", &c.c1}, {"c2", &c.c2}};
  for (const auto& [name, m] : all)
    if (m->quality != fit::Quality::kGood)
      std::printf("  %-11s %-8s %s\n", name, fit::ToString(m->quality), m->note.c_str());
}

std::string Show(const fit::Measured& m) {
  if (!m.usable()) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g%s", m.value, m.quality == fit::Quality::kDoubtful ? "?" : "");
  return buf;
}

int RunExtract(const ExtractConfig& cfg) {
  ExtractionSettings settings;
  const fit::CoefficientSet law_start = data::ReadCoefficientFile(
      cfg.coeffs.empty() ? data::PublishedCoefficientsPath() : std::filesystem::path(cfg.coeffs)).set;
  settings.law_start = &law_start;
  settings.contact_height_shape = ResolveContactHeight(
      cfg.shape, law_start,
      cfg.coeffs.empty() ? data::PublishedCoefficientsPath().string() : cfg.coeffs);
  if (!cfg.um.empty()) {
    settings.default_u_m_m_per_s = ParseNumberOption("--um", cfg.um);
    if (!(settings.default_u_m_m_per_s > 0))
      throw InputError("--um = " + cfg.um + "; must be > 0 (m/s)");
  } else {
    const auto path =
        cfg.coeffs.empty() ? data::PublishedCoefficientsPath() : std::filesystem::path(cfg.coeffs);
    settings.default_u_m_m_per_s = data::ReadCoefficientFile(path).set.material.u_m_m_per_s;
  }
  const auto files = ExpandInputs(cfg.inputs);
  {
    std::vector<std::filesystem::path> inputs = files;
    if (!cfg.coeffs.empty()) inputs.emplace_back(cfg.coeffs);
    data::CheckOutputFile("-o", cfg.output, inputs);
  }
  for (const auto& f : files)
    if (f.extension() == ".csv")
      throw InputError(f.string() + ": extract reads datasets (.h5), not feature tables");
  std::vector<fit::CaseFeatures> features;
  TextOut(cfg.quiet) << Printf("%-12s %-7s %7s %9s %7s %7s %9s %7s %7s %7s %7s %7s %7s\n", "id",
                               "source", "Fr0", "f_p", "t_p", "T", "f_res", "h_res", "k_res*",
                               "t_bar", "b", "c1", "c2");
  TextOut(cfg.quiet) << Printf("%-12s %-7s %7s %9s %7s %7s %9s %7s %7s %7s %7s %7s %7s\n", "", "",
                               "-", "kN/m", "s", "s", "kN/m", "m", "-", "s", "-", "-", "-");
  for (const auto& f : files) {
    if (f.extension() == ".csv")
      throw InputError(f.string() + ": extract reads datasets (.h5), not feature tables");
    features.push_back(ExtractDatasetFeatures(f, settings));
    const auto& c = features.back();
    TextOut(cfg.quiet) << Printf(
        "%-12s %-7s %7.3f %9s %7s %7s %9s %7s %7s %7s %7s %7s %7s\n", c.id.c_str(),
        c.source.c_str(), c.impact.Froude(), Show(c.f_p_kN_per_m).c_str(), Show(c.t_p_s).c_str(),
        Show(c.period_s).c_str(), Show(c.f_res_kN_per_m).c_str(), Show(c.h_res_m).c_str(),
        Show(c.k_res_star).c_str(), Show(c.t_bar_s).c_str(), Show(c.b).c_str(), Show(c.c1).c_str(),
        Show(c.c2).c_str());
    if (cfg.notes && !cfg.quiet) PrintNotes(c);
  }
  TextOut(cfg.quiet) << Printf(
      "(- missing, ? doubtful%s)\n",
      cfg.notes ? "" : "; --notes says why for each feature that is not good");
  data::WriteFeaturesCsv(cfg.output, features);
  TextOut(cfg.quiet) << Printf("wrote %zu cases to %s\n", features.size(), cfg.output.c_str());
  return 0;
}

}  // namespace

void AddExtractCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<ExtractConfig>();
  CLI::App* cmd =
      app.add_subcommand("extract", "Per-case features (f_p, t_p, T, f_res, h_res, k_res*, t_bar, "
                                    "b, c1, c2, impulse) of datasets into a CSV table");
  cmd->add_option("inputs", cfg->inputs, "Datasets (.h5) or folders of them")->required();
  cmd->add_option("-o,--output", cfg->output, "Feature table to write (.csv)")->required();
  cmd->add_option("--um", cfg->um,
                  "u_m [m/s] for datasets that do not record one (default: the coefficient "
                  "file's, 160)");
  cmd->add_option("--coeffs", cfg->coeffs, "Coefficient file whose u_m is the default");
  AddContactHeightOption(cmd, &cfg->shape,
                         "Form of Eq. 17 the feature b is a rate for: exponential, b = beta T; "
                         "tbar, b = beta t_bar (Eq. 2; missing at alpha0 = 90). Default: the "
                         "coefficient file's contact_height_shape (exponential for the published "
                         "file)",
                         /*with_hyperbolic=*/false);
  cmd->add_flag("--notes", cfg->notes, "Print why each feature that is not good is doubtful or missing");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunExtract(*cfg); }; });
}

}  // namespace impactfit::apps
