// `impactfit synthesize`: synthetic per-case features from a coefficient set
// over a campaign design (the laws of Eqs. 13-24 at each case plus seeded
// Gaussian noise). For checking a fit chain end to end, and for planning: a
// design that cannot identify a coefficient shows it here, before any DEM run.
#include <cstdio>
#include <memory>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/core/format.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/synthetic_features.h"
#include "report.h"

namespace impactfit::apps {
namespace {

struct SynthConfig {
  bool quiet = false;  // --quiet (report.h)
  std::string campaign, coeffs, output, noise = "1", seed = "1";
  std::vector<std::string> cases;
};

void Scale(fit::NoiseLevel* n, double s) {
  n->absolute *= s;
  n->relative *= s;
}

int RunSynthesize(const SynthConfig& cfg) {
  const double noise = ParseNumberOption("--noise", cfg.noise);
  const double seed = ParseNumberOption("--noise-seed", cfg.seed);
  Violations v;
  if (!(noise >= 0)) v.Add("--noise = " + cfg.noise + "; must be >= 0 (multiple of the default noise)");
  if (!(seed >= 0) || seed != static_cast<double>(static_cast<long long>(seed)))
    v.Add("--noise-seed = " + cfg.seed + "; must be a whole number >= 0");
  v.ThrowIfAny();
  const std::filesystem::path campaign =
      cfg.campaign.empty() ? data::DefaultCampaignPath() : std::filesystem::path(cfg.campaign);
  const std::filesystem::path coeffs =
      cfg.coeffs.empty() ? data::PublishedCoefficientsPath() : std::filesystem::path(cfg.coeffs);
  data::CheckOutputFile("-o", cfg.output, {campaign, coeffs});
  const auto all = data::ReadCampaign(campaign);
  std::vector<data::CampaignCase> chosen;
  if (cfg.cases.empty()) {
    chosen = all;
  } else {
    for (const auto& id : cfg.cases) chosen.push_back(data::FindCase(all, id, campaign, "--cases"));
  }
  std::vector<fit::ImpactCase> impacts;
  for (const auto& c : chosen) {
    fit::ImpactCase ic;
    ic.h0_m = c.h0_m;
    ic.alpha0_deg = c.alpha0_deg;
    ic.u0_m_per_s = c.u0_m_per_s;
    ic.n0 = c.n0;
    ic.L_m = c.L_m;
    impacts.push_back(ic);
  }
  const fit::CoefficientSet set = data::ReadCoefficientFile(coeffs).set;
  fit::SyntheticFeatureOptions opt;
  for (auto* n : {&opt.h_res_star, &opt.k_res_star, &opt.tp_over_tbar, &opt.b, &opt.u_r, &opt.c1,
                  &opt.c2})
    Scale(n, noise);
  opt.seed = static_cast<std::uint64_t>(seed);
  auto features = fit::SyntheticFeatures(impacts, set, opt);
  for (std::size_t i = 0; i < features.size(); ++i) features[i].id = chosen[i].id;
  data::WriteFeaturesCsv(cfg.output, features);
  TextOut(cfg.quiet) << Printf(
      "wrote %zu synthetic cases to %s (coefficients %s, noise x%g, seed %s)\n", features.size(),
      cfg.output.c_str(), coeffs.string().c_str(), noise, cfg.seed.c_str());
  return 0;
}

}  // namespace

void AddSynthesizeCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<SynthConfig>();
  CLI::App* cmd = app.add_subcommand(
      "synthesize", "Synthetic per-case features from a coefficient set over a campaign design");
  cmd->add_option("-o,--output", cfg->output, "Feature table to write (.csv)")->required();
  cmd->add_option("--campaign", cfg->campaign, "Campaign design (default paper80.csv)");
  cmd->add_option("--cases", cfg->cases, "Only these ids or Table 3 tags")->delimiter(',');
  cmd->add_option("--coeffs", cfg->coeffs, "Coefficients that generate the data (default published)");
  cmd->add_option("--noise", cfg->noise,
                  "Noise as a multiple of the default levels (2 % on h_res*, k_res*, u_r; "
                  "3 % on b; 0.02 on t_p/t_bar, c1, c2); default 1");
  CLI::Option* noise_seed = cmd->add_option("--noise-seed", cfg->seed, "Noise seed (default 1)");
  AddDeprecatedAlias(cmd, noise_seed, "--seed", &cfg->seed, "elsewhere --seed is the packing seed");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner] { *runner = [cfg] { return RunSynthesize(*cfg); }; });
}

}  // namespace impactfit::apps
