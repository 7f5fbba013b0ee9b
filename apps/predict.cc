// `impactfit predict`: the published (or a refitted) loading function for one
// case, as a summary (text or --json) and optionally a CSV curve; with
// --batch, the summaries of every case of a table in one CSV.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <utility>
#include <nlohmann/json.hpp>

#include "case_options.h"
#include "commands.h"
#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/case_table.h"
#include "impactfit/data/curve_csv.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/fit/prediction.h"
#include "impactfit/fit/prediction_band.h"
#include "impactfit/fit/validity.h"
#include "report.h"

namespace impactfit::apps {
namespace {

struct PredictConfig {
  bool quiet = false;  // --quiet (report.h)
  CaseOptions inputs;
  std::string t_end, dt = "1e-3", output, band, format = "csv", batch;
  // --contact-height as given; empty: the coefficient file's contact_height_shape.
  std::string shape;
  bool json = false;
  bool output_given = false;  // -o given (possibly empty: refused)
  bool format_given = false;
  bool batch_given = false;  // --batch given (possibly empty: refused)
};

// The settings every case shares: --dt, --t-end, --band (the contact height
// is set once the coefficient file is read: ResolveContactHeight).
fit::PredictionSettings ParseSettings(const PredictConfig& cfg) {
  fit::PredictionSettings s;
  if (!cfg.band.empty()) {
    const double p = ParseNumberOption("--band", cfg.band);
    if (!(p > 0.0 && p < 100.0))
      throw InputError("--band = " + cfg.band + "; must be in (0, 100) (per cent, e.g. 95)");
    s.band_level = p / 100.0;
  }
  s.dt_s = ParseNumberOption("--dt", cfg.dt);
  s.dt_text = cfg.dt;
  if (!(s.dt_s > 0.0)) throw InputError("--dt = " + cfg.dt + "; must be > 0 (s)");
  if (!cfg.t_end.empty()) {
    s.t_end_s = ParseNumberOption("--t-end", cfg.t_end);
    if (!(*s.t_end_s > 0.0)) throw InputError("--t-end = " + cfg.t_end + "; must be > 0 (s)");
  }
  return s;
}

// A message about one input of a case ("h0 = -1; must be ...", as
// ImpactCase::Validate and PredictCase word it), for a case-table row: the
// input named by its column.
std::string ForRow(const data::CaseTableRow& row, const std::string& message) {
  static constexpr std::pair<const char*, const char*> kColumns[] = {
      {"h0 = ", "h0_m"}, {"alpha0 = ", "alpha0_deg"}, {"u0 = ", "u0_m_per_s"},
      {"n0 = ", "n0"},   {"L = ", "L_m"},             {"D = ", "D_m"}};
  for (const auto& [prefix, column] : kColumns)
    if (message.rfind(prefix, 0) == 0)
      return row.where + ": column " + column + " = " + message.substr(std::string(prefix).size());
  return row.where + ": " + message;
}

// At most this many problems of a case table are listed.
constexpr std::size_t kMaxRowProblems = 20;

int RunBatch(const PredictConfig& cfg) {
  Violations usage;
  const CaseOptions& in = cfg.inputs;
  if (cfg.batch.empty()) usage.Add("--batch: give the case table (CSV)");
  if (!in.case_id.empty() || !in.campaign.empty() || !in.h0.empty() || !in.alpha0.empty() ||
      !in.u0.empty() || !in.n0.empty() || !in.L.empty() || !in.D.empty())
    usage.Add("--batch: the cases come from the table; --case, --campaign, --h0, --alpha0, --u0, "
              "--n0, --L and --D are for one case (the table's columns h0_m, alpha0_deg, u0_m_per_s, "
              "n0, L_m, D_m)");
  if (cfg.json) usage.Add("--batch: --json is for one case; the table is the output");
  if (cfg.format_given) usage.Add("--batch: --format is for the curve of one case");
  if (!cfg.output_given)
    usage.Add("--batch: give -o OUT.csv for the table (-o - for standard output)");
  usage.ThrowIfAny();
  const bool to_stdout = cfg.output == "-";
  std::vector<std::filesystem::path> inputs = {cfg.batch};
  if (!in.coeffs.empty()) inputs.emplace_back(in.coeffs);
  if (!to_stdout) data::CheckOutputFile("-o", cfg.output, inputs);
  fit::PredictionSettings settings = ParseSettings(cfg);
  Violations options;
  const auto rho_s = ParseOptionalNumber("--rho-s", in.rho_s, &options);
  const auto um = ParseOptionalNumber("--um", in.um, &options);
  if (rho_s && !(*rho_s > 0.0)) options.Add("--rho-s = " + in.rho_s + "; must be > 0 (kg/m^3)");
  if (um && !(*um > 0.0)) options.Add("--um = " + in.um + "; must be > 0 (m/s)");
  options.ThrowIfAny();

  const std::vector<data::CaseTableRow> rows = data::ReadCaseTable(cfg.batch);
  std::string coefficients_path;
  // Read once: the file's warnings (a coefficient without a value, not for
  // design) are printed once for the whole batch.
  const fit::CoefficientSet set = LoadCaseCoefficients(in, um, &coefficients_path);
  settings.shape = ResolveContactHeight(cfg.shape, set, coefficients_path);
  if (settings.band_level && !fit::CanComputePredictionBand(set))
    throw InputError("--band: " + coefficients_path + ": " + fit::kNoPredictionBand);

  std::vector<fit::CasePrediction> predictions;
  predictions.reserve(rows.size());
  std::size_t problems = 0;
  Violations listed;
  const auto problem = [&](std::string m) {
    if (++problems <= kMaxRowProblems) listed.Add(std::move(m));
  };
  for (const auto& row : rows) {
    fit::ImpactCase c;
    c.h0_m = row.h0_m;
    c.alpha0_deg = row.alpha0_deg;
    c.u0_m_per_s = row.u0_m_per_s;
    c.n0 = row.n0;
    c.L_m = row.L_m;
    c.D_m = row.D_m;
    if (rho_s) c.rho_s_kg_per_m3 = *rho_s;
    const auto invalid = c.Validate();
    for (const auto& m : invalid) problem(ForRow(row, m));
    if (!invalid.empty()) continue;
    try {
      predictions.push_back(fit::PredictCase(c, set, settings));
      predictions.back().DropSamples();
    } catch (const InputError& e) {
      std::istringstream lines(e.what());
      for (std::string line; std::getline(lines, line);) problem(ForRow(row, line));
    }
  }
  if (problems > kMaxRowProblems)
    listed.Add(std::to_string(problems - kMaxRowProblems) + " more problems in " + cfg.batch +
               " not shown");
  listed.ThrowIfAny();
  data::WritePredictionTable(cfg.output, rows, predictions, settings.band_level.has_value());
  if (!to_stdout && !cfg.quiet) {
    std::size_t undefined = 0, outside = 0;
    for (const auto& p : predictions) {
      undefined += p.defined() ? 0u : 1u;
      outside += p.validity.AnyFail() ? 1u : 0u;
    }
    std::printf("%zu cases predicted with %s: %zu outside the validity domain, %zu undefined "
                "(see the note column); table %s\n",
                predictions.size(), coefficients_path.c_str(), outside, undefined,
                cfg.output.c_str());
  }
  return 0;
}

int RunPredict(const PredictConfig& cfg) {
  if (cfg.batch_given) return RunBatch(cfg);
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
  fit::PredictionSettings settings = ParseSettings(cfg);
  const ResolvedCase rc = ResolveCase(cfg.inputs);
  settings.shape = ResolveContactHeight(cfg.shape, rc.coefficients, rc.coefficients_path);
  const std::string shape_name(fit::ContactHeightShapeName(settings.shape));
  fit::CasePrediction prediction = fit::PredictCase(rc.impact, rc.coefficients, settings);
  if (!prediction.defined()) throw InputError(prediction.undefined);
  const fit::LoadingFunction& lf = *prediction.function;
  const fit::Curve& curve = prediction.curve;
  const fit::PredictionSummary& s = *prediction.summary;
  const fit::ValidityReport& validity = prediction.validity;
  const std::optional<fit::PredictionBand>& band = prediction.band;
  const double dt = settings.dt_s;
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
                        {"contact_height_shape", shape_name + " (Eq. 17 reconstructed)"},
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
    AddSchema(&j, "predict");
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  if (cfg.quiet) return 0;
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
              s.c1, s.c2, s.b, shape_name.c_str());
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
                      "overturning_moment_kNm_per_m; with --batch, the table of predictions");
  cmd->add_option("--format", cfg->format,
                  "Format of -o: csv (default), abaqus (*AMPLITUDE), opensees (timeSeries Path "
                  "with its time and value files)")
      ->check(CLI::IsMember({"csv", "abaqus", "opensees"}));
  cmd->add_option("--band", cfg->band,
                  "Prediction interval P % (e.g. 95): the coefficients' covariance and the "
                  "scatter of DEM cases about the laws, from a refit's coefficient file");
  AddContactHeightOption(
      cmd, &cfg->shape,
      "Form of the reconstructed Eq. 17 for t > t_bar (default: the coefficient file's "
      "contact_height_shape, exponential for the published file): exponential, h_res* - "
      "(h_res* - 1) exp(-b (t* - t_bar*)), b per unit T; hyperbolic, 1 + (h_res* - 1) b tau/(1 + "
      "b tau); tbar, h_res* - (h_res* - 1) exp(-b (t*/t_bar* - 1)), b per unit t_bar (needs "
      "alpha0 < 90). Differing from the file's: a warning, the option is used",
      /*with_hyperbolic=*/true);
  cmd->add_flag("--json", cfg->json, "Print the summary as JSON");
  CLI::Option* batch = cmd->add_option(
      "--batch", cfg->batch,
      "Predict every case of a CSV table (columns h0_m, alpha0_deg, n0, u0_m_per_s; optional id, "
      "L_m, D_m; group and tag ignored, other columns refused: a campaign file works as it is) "
      "into the CSV of -o (- for standard output): per row the inputs, the --json summary values "
      "under their names, with --band their _lo/_hi, validity (inside, outside, "
      "inside_where_checked), validity_failed, validity_unknown and a note where the function is "
      "undefined for the case. A bad row: exit 2 naming the row, nothing written. Takes --coeffs, "
      "--um, --rho-s, --dt, --t-end, --band, --contact-height");
  CLI::Option* format = cmd->get_option("--format");
  AddQuietFlag(cmd, &cfg->quiet);
  cmd->callback([cfg, runner, output, batch, format] {
    cfg->output_given = output->count() > 0;
    cfg->batch_given = batch->count() > 0;
    cfg->format_given = format->count() > 0;
    *runner = [cfg] { return RunPredict(*cfg); };
  });
}

}  // namespace impactfit::apps
