// An external program against the installed ImpactFit: the loading function of
// Table 3's T01 from the installed coefficient file and campaign, compared
// with the installed CLI's `impactfit predict --case T01 --json` (argv[1]).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "impactfit/core/version.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/fit/prediction.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: impactfit_consumer PREDICT.json\n");
    return 2;
  }
  const fs::path data_dir = IMPACTFIT_CONSUMER_DATA_DIR;
  const auto set =
      impactfit::data::ReadCoefficientFile(data_dir / "coefficients" / "published.json").set;
  const fs::path campaign = data_dir / "campaigns" / "paper80.csv";
  const auto cases = impactfit::data::ReadCampaign(campaign);
  const auto& row = impactfit::data::FindCase(cases, "T01", campaign);
  impactfit::fit::ImpactCase c;
  c.h0_m = row.h0_m;
  c.alpha0_deg = row.alpha0_deg;
  c.u0_m_per_s = row.u0_m_per_s;
  c.n0 = row.n0;
  c.L_m = row.L_m;
  impactfit::fit::PredictionSettings settings;  // predict's defaults: dt 1e-3 s, settled t_end
  settings.shape = set.contact_height_shape;
  const impactfit::fit::CasePrediction p = impactfit::fit::PredictCase(c, set, settings);
  if (!p.defined()) {
    std::fprintf(stderr, "T01: undefined: %s\n", p.undefined.c_str());
    return 1;
  }
  std::ifstream in(argv[1]);
  const nlohmann::json cli = nlohmann::json::parse(in);
  int failures = 0;
  const auto expect = [&](const char* key, double value) {
    const double want = cli.at(key).get<double>();
    const bool ok = std::isfinite(value) && value == want;
    std::printf("%-20s %.17g %s %.17g (CLI)\n", key, value, ok ? "==" : "!=", want);
    failures += ok ? 0 : 1;
  };
  expect("f_p_kN_per_m", p.summary->f_p_kN_per_m);
  expect("t_p_s", p.summary->t_p_s);
  expect("impulse_kNs_per_m", p.summary->impulse_kNs_per_m);
  expect("f_res_kN_per_m", p.summary->f_res_kN_per_m);
  // The curve itself, evaluated point-wise, reaches the summary's maximum.
  const double f_at_peak = p.function->ForceAt_kN_per_m(p.summary->t_p_s);
  const bool peak_ok = std::fabs(f_at_peak - p.summary->f_p_kN_per_m) <= 1e-9 * p.summary->f_p_kN_per_m;
  std::printf("f(t_p) = %.17g kN/m %s; ImpactFit %s\n", f_at_peak, peak_ok ? "ok" : "MISMATCH",
              impactfit::kVersion);
  failures += peak_ok ? 0 : 1;
  return failures == 0 ? 0 : 1;
}
