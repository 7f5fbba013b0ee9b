// `impactfit predict`: the published (or a refitted) loading function for one
// case, as a summary (text or --json) and optionally a CSV curve.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/curve_csv.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/fit/prediction_band.h"
#include "impactfit/fit/validity.h"
#include "report.h"

namespace impactfit::apps {
namespace {

struct PredictConfig {
  CaseOptions inputs;
  std::string t_end, dt = "1e-3", output, shape = "exponential", band, format = "csv";
  bool json = false;
  bool output_given = false;  // -o given (possibly empty: refused)
};

// At least this many samples per oscillation period T: fewer cannot show
// the curve (its peak, impulse and decay would be artefacts of the sampling).
constexpr double kMinSamplesPerPeriod = 20;
// Fr0 = u0/sqrt(g h0) above this is no granular flow (rock avalanches reach
// ~20); the loading function would give meaningless numbers.
constexpr double kMaxFroude = 100;

int RunPredict(const PredictConfig& cfg) {
  const data::CurveFormat format = cfg.format == "abaqus"     ? data::CurveFormat::kAbaqus
                                   : cfg.format == "opensees" ? data::CurveFormat::kOpenSees
                                                              : data::CurveFormat::kCsv;
  const bool to_stdout = cfg.output_given && cfg.output == "-";
  if (to_stdout && format == data::CurveFormat::kOpenSees)
    throw InputError("-o = -: --format opensees writes several files; give a file name");
  if (to_stdout && cfg.json)
    throw InputError("-o = -: standard output already carries --json; give a file name");
  if (cfg.output_given && !to_stdout) {
    std::vector<std::filesystem::path> inputs;
    if (!cfg.inputs.coeffs.empty()) inputs.emplace_back(cfg.inputs.coeffs);
    if (!cfg.inputs.campaign.empty()) inputs.emplace_back(cfg.inputs.campaign);
    data::CheckOutputFile("-o", cfg.output, inputs);
    if (format == data::CurveFormat::kOpenSees) {
      std::filesystem::path stem = cfg.output;
      stem.replace_extension();
      for (const char* suffix : {"_time.txt", "_force.txt", "_force_lo.txt", "_force_hi.txt"})
        data::CheckOutputFile("-o", stem.string() + suffix, inputs);
    }
  }
  std::optional<double> band_level;
  if (!cfg.band.empty()) {
    const double p = ParseNumberOption("--band", cfg.band);
    if (!(p > 0.0 && p < 100.0))
      throw InputError("--band = " + cfg.band + ": must be in (0, 100) (per cent, e.g. 95)");
    band_level = p / 100.0;
  }
  const ResolvedCase rc = ResolveCase(cfg.inputs);
  const double dt = ParseNumberOption("--dt", cfg.dt);
  if (!(dt > 0.0)) throw InputError("--dt = " + cfg.dt + ": must be > 0 (s)");
  const double fr0 = rc.impact.Froude();
  if (!(fr0 <= kMaxFroude)) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "u0 = %g: gives Fr0 = u0/sqrt(g h0) = %.4g; must be in (0, %g] m/s here "
                  "(Fr0 <= %g at h0 = %g m)",
                  rc.impact.u0_m_per_s, fr0,
                  kMaxFroude * std::sqrt(rc.impact.g_m_per_s2 * rc.impact.h0_m), kMaxFroude,
                  rc.impact.h0_m);
    throw InputError(b);
  }
  const auto shape = cfg.shape == "hyperbolic" ? fit::ContactHeightShape::kHyperbolic
                                               : fit::ContactHeightShape::kExponential;
  const fit::LoadingFunction lf(rc.impact, rc.coefficients, shape);
  const double period = lf.terms().period_s;
  if (!(dt <= period / kMinSamplesPerPeriod)) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "--dt = %s: must be in (0, %.4g] s, T/%g with the oscillation period T = %.4g s "
                  "(fewer samples per period cannot resolve the curve)",
                  cfg.dt.c_str(), period / kMinSamplesPerPeriod, kMinSamplesPerPeriod, period);
    throw InputError(b);
  }
  double t_end = 0;
  if (cfg.t_end.empty()) {
    t_end = lf.SettleTime_s();
  } else {
    t_end = ParseNumberOption("--t-end", cfg.t_end);
    if (!(t_end > 0.0)) throw InputError("--t-end = " + cfg.t_end + ": must be > 0 (s)");
  }
  fit::Curve curve;
  lf.Sample(t_end, dt, &curve);
  const fit::PredictionSummary s = lf.Summarize(curve);
  const fit::ValidityReport validity = fit::CheckValidity(rc.impact, rc.coefficients.domain);
  std::optional<fit::PredictionBand> band;
  if (band_level)
    band = fit::ComputePredictionBand(rc.impact, rc.coefficients, shape, curve, *band_level);
  if (cfg.output_given) {
    std::vector<double> h, moment;
    lf.DesignChannels(curve, &h, &moment);
    data::DesignCurve out;
    out.curve = &curve;
    out.contact_height_m = &h;
    out.moment_kNm_per_m = &moment;
    if (band) {
      out.f_lo = &band->f_lo_kN_per_m;
      out.f_hi = &band->f_hi_kN_per_m;
    }
    char title[256];
    std::snprintf(title, sizeof title, "%s: h0 = %g m, alpha0 = %g deg, u0 = %g m/s, n0 = %g; coefficients %s",
                  rc.label.c_str(), rc.impact.h0_m, rc.impact.alpha0_deg, rc.impact.u0_m_per_s,
                  rc.impact.n0, rc.coefficients_path.c_str());
    out.title = title;
    data::WriteDesignCurve(cfg.output, format, out);
    if (to_stdout) return 0;
  }

  if (cfg.json) {
    nlohmann::json j = {{"case", rc.label},
                        {"h0_m", rc.impact.h0_m},
                        {"alpha0_deg", rc.impact.alpha0_deg},
                        {"u0_m_per_s", rc.impact.u0_m_per_s},
                        {"n0", rc.impact.n0},
                        {"rho_kg_per_m3", rc.impact.BulkDensity()},
                        {"u_m_m_per_s", rc.coefficients.material.UmAt(rc.impact.n0)},
                        {"Fr0", s.fr0},
                        {"t_bar_s", s.t_bar_s},
                        {"T_s", s.period_s},
                        {"t_p_s", s.t_p_s},
                        {"f_p_kN_per_m", s.f_p_kN_per_m},
                        {"t_p_first_s", s.t_p_first_s},
                        {"f_res_kN_per_m", s.f_res_kN_per_m},
                        {"h_res_m", s.h_res_m},
                        {"h_res_star", s.h_res_star},
                        {"k_res_star", s.k_res_star},
                        {"u_r_m_per_s", s.u_r_m_per_s},
                        {"c_n", s.c_n},
                        {"b", s.b},
                        {"c1", s.c1},
                        {"c2", s.c2},
                        {"impulse_kNs_per_m", s.impulse_kNs_per_m},
                        {"t_end_s", s.t_end_s},
                        {"dt_s", dt},
                        {"contact_height_shape", cfg.shape + " (Eq. 17 reconstructed)"},
                        {"coefficients", rc.coefficients_path},
                        {"validity", ValidityJson(validity)}};
    if (!cfg.output.empty()) j["output"] = cfg.output;
    if (band) {
      j["band_level_percent"] = band->level * 100.0;
      j["band_note"] = band->note;
      j["f_p_kN_per_m_lo"] = band->f_p_lo;
      j["f_p_kN_per_m_hi"] = band->f_p_hi;
      j["impulse_kNs_per_m_lo"] = band->impulse_lo;
      j["impulse_kNs_per_m_hi"] = band->impulse_hi;
      j["f_res_kN_per_m_lo"] = band->f_res_lo;
      j["f_res_kN_per_m_hi"] = band->f_res_hi;
    }
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  std::printf("impact loading function, %s: h0 = %g m, alpha0 = %g deg, u0 = %g m/s, n0 = %g\n",
              rc.label.c_str(), rc.impact.h0_m, rc.impact.alpha0_deg, rc.impact.u0_m_per_s,
              rc.impact.n0);
  std::printf("  coefficients          %s\n", rc.coefficients_path.c_str());
  std::printf("  Fr0                   %.4f\n", s.fr0);
  std::printf("  t_bar                 %.4f s        (Eq. 2)\n", s.t_bar_s);
  std::printf("  T                     %.4f s        (Eq. 6, u_r = %.2f m/s)\n", s.period_s,
              s.u_r_m_per_s);
  std::printf("  first peak time       %.4f s        (t_p* T, Eq. 11)\n", s.t_p_first_s);
  std::printf("  f_max                 %.1f kN/m at t = %.3f s\n", s.f_p_kN_per_m, s.t_p_s);
  if (band)
    std::printf("  %2g %% prediction      f_max %.1f-%.1f kN/m, impulse %.1f-%.1f kN s/m, f_res "
                "%.1f-%.1f kN/m (%s)\n",
                band->level * 100, band->f_p_lo, band->f_p_hi, band->impulse_lo, band->impulse_hi,
                band->f_res_lo, band->f_res_hi, band->note.c_str());
  std::printf("  f_res                 %.1f kN/m     (k_res* = %.3f, h_res* = %.3f)\n",
              s.f_res_kN_per_m, s.k_res_star, s.h_res_star);
  std::printf("  h_res                 %.3f m\n", s.h_res_m);
  std::printf("  impulse               %.1f kN s/m over [0, %.3f s]\n", s.impulse_kNs_per_m,
              s.t_end_s);
  std::printf("  decay                 c1 = %.4f, c2 = %.4f; growth b = %.4f (Eq. 17 "
              "reconstructed, %s)\n",
              s.c1, s.c2, s.b, cfg.shape.c_str());
  if (!cfg.output.empty())
    std::printf("  curve                 %s (%s, %zu samples: force%s, contact height, resultant "
                "height, overturning moment)\n",
                cfg.output.c_str(), cfg.format.c_str(), curve.t_s.size(),
                band ? " with its band" : "");
  std::fflush(stdout);
  PrintValidity(std::cout, validity);
  return 0;
}

}  // namespace

void AddPredictCommand(CLI::App& app, Runner* runner) {
  auto cfg = std::make_shared<PredictConfig>();
  CLI::App* cmd = app.add_subcommand(
      "predict", "Force per unit width f(t) [kN/m] from the impact loading function (Eq. 7)");
  AddCaseOptions(cmd, &cfg->inputs);
  cmd->add_option("--t-end", cfg->t_end,
                  "End time [s] (default: when the decay function xi < 1e-3 and the contact "
                  "height has grown within 1e-3 of h_res)");
  cmd->add_option("--dt", cfg->dt, "Sampling step [s] (default 1e-3)");
  CLI::Option* output =
      cmd->add_option("-o,--output", cfg->output,
                      "Write the curve (- for standard output): t_s, force_kN_per_m, the band's "
                      "f_lo/f_hi_kN_per_m with --band, contact_height_m, resultant_height_m, "
                      "overturning_moment_kNm_per_m");
  cmd->add_option("--format", cfg->format,
                  "Format of -o: csv (default), abaqus (*AMPLITUDE), opensees (timeSeries Path "
                  "with its time and value files)")
      ->check(CLI::IsMember({"csv", "abaqus", "opensees"}));
  cmd->add_option("--band", cfg->band,
                  "Prediction interval P % (e.g. 95): the coefficients' covariance and the "
                  "scatter of DEM cases about the laws, from a refit's coefficient file");
  cmd->add_option("--contact-height", cfg->shape,
                  "Shape of the reconstructed Eq. 17: exponential (default) or hyperbolic")
      ->check(CLI::IsMember({"exponential", "hyperbolic"}));
  cmd->add_flag("--json", cfg->json, "Print the summary as JSON");
  cmd->callback([cfg, runner, output] {
    cfg->output_given = output->count() > 0;
    *runner = [cfg] { return RunPredict(*cfg); };
  });
}

}  // namespace impactfit::apps
