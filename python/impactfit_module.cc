// The Python module `impactfit` (docs/python.md): the loading function of a
// case with its summary, validity domain and prediction band; the seven laws;
// a dataset read into numpy arrays; the law fits from a feature table. The
// same library calls as `impactfit predict` and `impactfit fit` on a feature
// table, so the numbers are the CLI's. InputError becomes ValueError with
// the CLI's message (options named as on the command line: "--dt = ...").
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "impactfit/core/error.h"
#include "impactfit/core/version.h"
#include "impactfit/data/campaign_file.h"
#include "impactfit/data/coefficient_file.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/data/paths.h"
#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/law_fits.h"
#include "impactfit/fit/laws.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/fit/prediction.h"
#include "impactfit/fit/prediction_band.h"
#include "impactfit/fit/validity.h"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace impactfit::python {
namespace {

using Array = py::array_t<double>;

Array ToArray(const std::vector<double>& v) { return Array(static_cast<py::ssize_t>(v.size()), v.data()); }

// A channel of `components` values per sample: shape (n,) or (n, components).
Array ChannelArray(const data::Channel& c) {
  if (c.components <= 1) return ToArray(c.values);
  const auto n = static_cast<py::ssize_t>(c.values.size() / c.components);
  Array a({n, static_cast<py::ssize_t>(c.components)});
  std::copy(c.values.begin(), c.values.end(), a.mutable_data());
  return a;
}

py::object Number(double x) { return std::isfinite(x) ? py::object(py::float_(x)) : py::none(); }
py::object Optional(const std::optional<double>& x) { return x ? Number(*x) : py::none(); }

void Warn(const std::string& message) {
  if (PyErr_WarnEx(PyExc_UserWarning, message.c_str(), 1) != 0) throw py::error_already_set();
}

std::string Text(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

// As `predict --coeffs` reads a file: a coefficient without a fitted value
// takes its published one, with a warning; a set not for design is named in
// a warning.
fit::CoefficientSet ReadPredictionCoefficients(const fs::path& path) {
  data::CoefficientFile file = data::ReadCoefficientFile(path, /*allow_missing_values=*/true);
  for (const auto& rec : file.records) {
    const auto id = fit::CoefficientByName(rec.name);
    if (!id || std::isfinite(file.set[*id])) continue;
    file.set[*id] = rec.published;
    Warn(path.string() + ": " + rec.name + " has no fitted value (" +
         (rec.reason.empty() ? std::string("no value") : rec.reason) + "); its published value " +
         Text(rec.published) + " is used");
  }
  if (!file.set.fitness.for_design)
    Warn(path.string() + " is not for design: " +
         (file.set.fitness.verdict.empty() ? std::string("its recalibration says so")
                                           : file.set.fitness.verdict));
  return file.set;
}

// The packaged data folder: $IMPACTFIT_DATA_DIR when set; else, for a module
// installed under a prefix (P/lib/pythonX.Y/dist-packages/impactfit*.so),
// P/share/impactfit when it holds the published coefficients; else where the
// libraries look (data/paths.h: beside an installed binary, then the source
// tree of the build).
fs::path DataDir() {
  static const fs::path dir = [] {
    if (std::getenv("IMPACTFIT_DATA_DIR") == nullptr) {
      static const int anchor = 0;  // an address inside this module
      Dl_info info{};
      if (dladdr(&anchor, &info) != 0 && info.dli_fname != nullptr) {
        std::error_code ec;
        const fs::path module = fs::canonical(info.dli_fname, ec);
        if (!ec) {
          const fs::path prefix = module.parent_path().parent_path().parent_path().parent_path();
          const fs::path installed = prefix / "share" / "impactfit";
          if (fs::is_regular_file(installed / "coefficients" / "published.json", ec)) return installed;
        }
      }
    }
    return data::PackagedDataDir();
  }();
  return dir;
}
fs::path PublishedCoefficientsPath() { return DataDir() / "coefficients" / "published.json"; }
fs::path DefaultCampaignPath() { return DataDir() / "campaigns" / "paper80.csv"; }

fs::path CoefficientsPath(const std::optional<fs::path>& coeffs) {
  return coeffs ? *coeffs : PublishedCoefficientsPath();
}

// The --contact-height rule of `predict`: the option wins, with a warning
// when the file states another form.
fit::ContactHeightShape ResolveContactHeight(const std::optional<std::string>& given,
                                             const fit::CoefficientSet& set,
                                             const std::string& path) {
  if (!given) return set.contact_height_shape;
  const auto shape = fit::ContactHeightShapeByName(*given);
  if (!shape)
    throw InputError("--contact-height = " + *given +
                     "; must be exponential, hyperbolic or tbar (the form of Eq. 17)");
  if (*shape != set.contact_height_shape && set.contact_height_shape_stated)
    Warn("--contact-height " + *given + " differs from " + path + "'s contact_height_shape " +
         std::string(fit::ContactHeightShapeName(set.contact_height_shape)) +
         " (the form its b law was fitted for); " + *given + " is used");
  return *shape;
}

struct CaseArgs {
  std::optional<double> h0, alpha0, u0, n0, L, D, rho_s, um;
  std::optional<std::string> case_id;
  std::optional<fs::path> campaign, coeffs;
};

struct Resolved {
  fit::ImpactCase impact;
  fit::CoefficientSet set;
  std::string label, coefficients_path;
};

// The rules of the CLI's case options (apps/case_options.cc), keyword names
// for the options.
Resolved ResolveCase(const CaseArgs& a) {
  Resolved r;
  Violations v;
  if (a.case_id) {
    if (a.h0 || a.alpha0 || a.u0 || a.n0 || a.L)
      v.Add("--case: give either --case or the inputs --h0 --alpha0 --u0 --n0 [--L], not both");
    v.ThrowIfAny();
    const fs::path path = a.campaign ? *a.campaign : DefaultCampaignPath();
    const auto cases = data::ReadCampaign(path);
    const auto& c = data::FindCase(cases, *a.case_id, path);
    r.impact.h0_m = c.h0_m;
    r.impact.alpha0_deg = c.alpha0_deg;
    r.impact.u0_m_per_s = c.u0_m_per_s;
    r.impact.n0 = c.n0;
    r.impact.L_m = c.L_m;
    r.label = c.tag.empty() ? c.id : c.tag + " (" + c.id + ")";
  } else {
    if (a.campaign) v.Add("--campaign: only meaningful with --case");
    const auto require = [&v](const char* option, const std::optional<double>& x, const char* what) {
      if (!x) v.Add(std::string(option) + ": required (" + what + "), or give --case");
    };
    require("--h0", a.h0, "flow height in m, > 0");
    require("--alpha0", a.alpha0, "front inclination in deg, (0, 90]");
    require("--u0", a.u0, "impact velocity in m/s, > 0");
    require("--n0", a.n0, "porosity, (0, 1)");
    r.impact.h0_m = a.h0.value_or(1.0);
    r.impact.alpha0_deg = a.alpha0.value_or(45.0);
    r.impact.u0_m_per_s = a.u0.value_or(1.0);
    r.impact.n0 = a.n0.value_or(0.5);
    r.impact.L_m = a.L;
    r.label = "explicit inputs";
  }
  r.impact.D_m = a.D;
  if (a.rho_s) r.impact.rho_s_kg_per_m3 = *a.rho_s;
  v.Append(r.impact.Validate());
  if (a.um && !(*a.um > 0.0)) v.Add("--um = " + Text(*a.um) + "; must be > 0 (m/s)");
  v.ThrowIfAny();
  const fs::path coeffs = CoefficientsPath(a.coeffs);
  r.set = ReadPredictionCoefficients(coeffs);
  r.coefficients_path = coeffs.string();
  if (a.um) r.set.material.SetCaseUm(*a.um);
  return r;
}

py::dict ValidityDict(const fit::ValidityReport& r) {
  py::list conditions;
  for (const auto& c : r.conditions) {
    py::dict d;
    d["name"] = c.name;
    d["expression"] = c.expression;
    d["value"] = Number(c.value);
    d["limit"] = c.limit;
    d["status"] = fit::ToString(c.status);
    d["note"] = c.note;
    conditions.append(d);
  }
  py::dict out;
  out["inside"] = !r.AnyFail();
  out["verdict"] = r.AnyFail() ? "outside" : (r.AnyUnknown() ? "inside_where_checked" : "inside");
  out["any_fail"] = r.AnyFail();
  out["any_unknown"] = r.AnyUnknown();
  out["conditions"] = conditions;
  out["assumptions"] = r.assumptions;
  return out;
}

CaseArgs MakeCaseArgs(std::optional<double> h0, std::optional<double> alpha0,
                      std::optional<double> u0, std::optional<double> n0,
                      std::optional<std::string> case_id, std::optional<fs::path> campaign,
                      std::optional<double> L, std::optional<double> D,
                      std::optional<double> rho_s, std::optional<double> um,
                      std::optional<fs::path> coeffs) {
  return {h0, alpha0, u0, n0, L, D, rho_s, um, std::move(case_id), std::move(campaign),
          std::move(coeffs)};
}

py::dict Predict(const CaseArgs& args, std::optional<double> t_end, double dt,
                 std::optional<std::string> contact_height, std::optional<double> band) {
  fit::PredictionSettings s;
  if (band) {
    if (!(*band > 0.0 && *band < 100.0))
      throw InputError("--band = " + Text(*band) + "; must be in (0, 100) (per cent, e.g. 95)");
    s.band_level = *band / 100.0;
  }
  s.dt_s = dt;
  s.dt_text = Text(dt);
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError("--dt = " + s.dt_text + "; must be > 0 (s)");
  if (t_end) {
    if (!(*t_end > 0.0) || !std::isfinite(*t_end))
      throw InputError("--t-end = " + Text(*t_end) + "; must be > 0 (s)");
    s.t_end_s = t_end;
  }
  const Resolved rc = ResolveCase(args);
  s.shape = ResolveContactHeight(contact_height, rc.set, rc.coefficients_path);
  fit::CasePrediction p = fit::PredictCase(rc.impact, rc.set, s);
  if (!p.defined()) throw InputError(p.undefined);
  const fit::PredictionSummary& m = *p.summary;
  py::dict j;
  j["case"] = rc.label;
  j["h0_m"] = rc.impact.h0_m;
  j["alpha0_deg"] = rc.impact.alpha0_deg;
  j["u0_m_per_s"] = rc.impact.u0_m_per_s;
  j["n0"] = rc.impact.n0;
  j["rho_kg_per_m3"] = rc.impact.BulkDensity();
  j["u_m_m_per_s"] = rc.set.material.UmAt(rc.impact.n0);
  j["Fr0"] = m.fr0;
  j["t_bar_s"] = m.t_bar_s;
  j["T_s"] = m.period_s;
  j["t_p_s"] = m.t_p_s;
  j["f_p_kN_per_m"] = m.f_p_kN_per_m;
  j["t_p_first_s"] = m.t_p_first_s;
  j["f_res_kN_per_m"] = m.f_res_kN_per_m;
  j["h_res_m"] = m.h_res_m;
  j["h_res_star"] = m.h_res_star;
  j["k_res_star"] = m.k_res_star;
  j["u_r_m_per_s"] = m.u_r_m_per_s;
  j["c_n"] = m.c_n;
  j["b"] = m.b;
  j["c1"] = m.c1;
  j["c2"] = m.c2;
  j["impulse_kNs_per_m"] = m.impulse_kNs_per_m;
  j["t_end_s"] = m.t_end_s;
  j["dt_s"] = s.dt_s;
  j["contact_height_shape"] =
      std::string(fit::ContactHeightShapeName(s.shape)) + " (Eq. 17 reconstructed)";
  j["coefficients"] = rc.coefficients_path;
  j["validity"] = ValidityDict(p.validity);
  if (p.band) {
    const fit::PredictionBand& b = *p.band;
    j["band_level_percent"] = b.level * 100.0;
    j["band_note"] = b.note;
    j["f_p_kN_per_m_lo"] = b.f_p_lo;
    j["f_p_kN_per_m_hi"] = b.f_p_hi;
    j["impulse_kNs_per_m_lo"] = b.impulse_lo;
    j["impulse_kNs_per_m_hi"] = b.impulse_hi;
    j["f_res_kN_per_m_lo"] = b.f_res_lo;
    j["f_res_kN_per_m_hi"] = b.f_res_hi;
  }
  // The curve, as `predict -o` writes it.
  std::vector<double> h, moment;
  p.function->DesignChannels(p.curve, &h, &moment);
  j["t_s"] = ToArray(p.curve.t_s);
  j["force_kN_per_m"] = ToArray(p.curve.force_kN_per_m);
  if (p.band) {
    j["f_lo_kN_per_m"] = ToArray(p.band->f_lo_kN_per_m);
    j["f_hi_kN_per_m"] = ToArray(p.band->f_hi_kN_per_m);
  }
  j["contact_height_m"] = ToArray(h);
  j["overturning_moment_kNm_per_m"] = ToArray(moment);
  return j;
}

py::dict Check(const CaseArgs& args, std::optional<std::string> contact_height) {
  const Resolved rc = ResolveCase(args);
  fit::ValidityReport r = fit::CheckValidity(rc.impact, rc.set.domain);
  const auto shape = ResolveContactHeight(contact_height, rc.set, rc.coefficients_path);
  if (shape == fit::ContactHeightShape::kPerTBar) {
    const bool ok = rc.impact.alpha0_deg < 90.0;
    r.conditions.push_back({"Eq. 17 tbar", "alpha0 < 90 deg", rc.impact.alpha0_deg, "< 90 deg",
                            ok ? fit::ConditionStatus::kPass : fit::ConditionStatus::kFail,
                            "Eq. 17 per unit t_bar; t_bar = 0 at alpha0 = 90 (Eq. 2)"});
  }
  py::dict j = ValidityDict(r);
  j["case"] = rc.label;
  j["coefficients"] = rc.coefficients_path;
  j["schema"] = "impactfit.check";
  j["schema_version"] = 1;
  j["tool_version"] = kVersion;
  return j;
}

py::dict Coefficients(std::optional<fs::path> coeffs) {
  const fs::path path = CoefficientsPath(coeffs);
  const data::CoefficientFile file = data::ReadCoefficientFile(path, /*allow_missing_values=*/true);
  const fit::CoefficientSet& set = file.set;
  py::dict values, std_errors, published;
  for (const auto& info : fit::CoefficientTable()) {
    const std::string name(info.name);
    values[py::str(name)] = Number(set[info.id]);
  }
  for (const auto& rec : file.records) {
    published[py::str(rec.name)] = rec.published;
    std_errors[py::str(rec.name)] = Optional(rec.std_error);
  }
  py::dict material;
  material["k_p"] = set.material.k_p;
  material["n_cr"] = set.material.n_cr;
  material["u_m_m_per_s"] = set.material.u_m_m_per_s;
  material["u_m_by_n0"] = set.material.u_m_by_n0;
  py::dict out;
  out["path"] = path.string();
  out["source"] = set.source;
  out["values"] = values;
  out["published"] = published;
  out["std_error"] = std_errors;
  out["material"] = material;
  out["contact_height_shape"] = std::string(fit::ContactHeightShapeName(set.contact_height_shape));
  out["for_design"] = set.fitness.for_design;
  out["verdict"] = set.fitness.verdict;
  out["prediction_band"] = fit::CanComputePredictionBand(set);
  if (set.covariance.size() == fit::kNumCoefficients * fit::kNumCoefficients) {
    const auto n = static_cast<py::ssize_t>(fit::kNumCoefficients);
    Array c({n, n});
    std::copy(set.covariance.begin(), set.covariance.end(), c.mutable_data());
    out["covariance"] = c;
  } else {
    out["covariance"] = py::none();
  }
  return out;
}

// Every term of the function for a case (ComputeTerms): the seven laws at
// the case's Fr0, alpha0 and Psi0 with the set's coefficients.
py::dict Terms(const CaseArgs& args, std::optional<std::string> contact_height) {
  const Resolved rc = ResolveCase(args);
  const auto shape = ResolveContactHeight(contact_height, rc.set, rc.coefficients_path);
  fit::LoadingTerms<double> t;
  const fit::TermsStatus status =
      fit::ComputeTerms(rc.impact, rc.set.values.data(), rc.set.material, shape, &t);
  // How far ComputeTerms got: the terms after the failing check stay None.
  const int reached = status == fit::TermsStatus::kTBarZero            ? 0
                      : status == fit::TermsStatus::kNonPositivePeriod ? 1
                      : status == fit::TermsStatus::kHresUndefined     ? 2
                                                                       : 3;
  const auto term = [reached](int stage, double x) { return stage <= reached ? Number(x) : py::none(); };
  py::dict d;
  d["Fr0"] = t.fr0;
  d["Fr_um"] = term(1, t.fr_um);
  d["psi0"] = term(1, t.psi0);
  d["u_r_m_per_s"] = term(1, t.u_r_m_per_s);
  d["T_s"] = term(2, t.period_s);
  d["t_bar_star"] = term(2, t.t_bar_star);
  d["c_n"] = term(2, t.c_n);
  d["t_p_star"] = term(2, t.t_p_star);
  d["h_res_star_sq"] = term(2, t.h_res_star_sq);
  d["h_res_star"] = term(3, t.h_res_star);
  d["k_res_star"] = term(3, t.k_res_star);
  d["f_res_star"] = term(3, t.f_res_star);
  d["b"] = term(3, t.b);
  d["c1"] = term(3, t.c1);
  d["c2"] = term(3, t.c2);
  const char* status_name = status == fit::TermsStatus::kOk                  ? "ok"
                            : status == fit::TermsStatus::kHresUndefined     ? "h_res undefined"
                            : status == fit::TermsStatus::kNonPositivePeriod ? "u_r <= 0"
                            : status == fit::TermsStatus::kNoDecay           ? "no decay"
                                                                             : "t_bar = 0";
  d["status"] = status_name;
  return d;
}

py::dict TimeSeriesDict(const data::TimeSeries& s) {
  py::dict channels, units, source_units;
  for (const auto& c : s.channels) {
    channels[py::str(c.name)] = ChannelArray(c);
    units[py::str(c.name)] = c.unit;
    if (!c.source_unit.empty()) source_units[py::str(c.name)] = c.source_unit;
  }
  py::dict d;
  d["t_s"] = ToArray(s.t_s);
  d["channels"] = channels;
  d["units"] = units;
  d["source_units"] = source_units;
  return d;
}

py::object ConfigValue(const data::ConfigValue& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return py::int_(*i);
  if (const auto* x = std::get_if<double>(&v)) return py::float_(*x);
  return py::str(std::get<std::string>(v));
}

py::dict ConfigDict(const data::ConfigMap& m) {
  py::dict d;
  for (const auto& [k, v] : m) d[py::str(k)] = ConfigValue(v);
  return d;
}

py::dict ReadDataset(const fs::path& path) {
  const data::Dataset ds = data::ReadDataset(path);
  py::dict d = TimeSeriesDict(ds.series);
  d["id"] = ds.id;
  d["source"] = data::ToString(ds.source);
  d["tool_version"] = ds.tool_version;
  d["git_revision"] = ds.git_revision;
  d["created_utc"] = ds.created_utc;
  d["stop_reason"] = ds.stop_reason;
  py::dict in;
  in["h0_m"] = ds.inputs.h0_m;
  in["alpha0_deg"] = ds.inputs.alpha0_deg;
  in["u0_m_per_s"] = ds.inputs.u0_m_per_s;
  in["n0"] = ds.inputs.n0;
  in["L_m"] = Optional(ds.inputs.L_m);
  in["width_m"] = Optional(ds.inputs.width_m);
  in["D_m"] = Optional(ds.inputs.D_m);
  in["rho_s_kg_per_m3"] = ds.inputs.rho_s_kg_per_m3;
  d["inputs"] = in;
  d["config"] = ConfigDict(ds.config);
  d["raw"] = ds.raw_series ? py::object(TimeSeriesDict(*ds.raw_series)) : py::none();
  d["h_res_m"] = Optional(ds.h_res_m);
  if (ds.deposit) {
    py::dict dep;
    dep["x_m"] = ToArray(ds.deposit->x_m);
    dep["z_m"] = ToArray(ds.deposit->z_m);
    d["deposit"] = dep;
  } else {
    d["deposit"] = py::none();
  }
  py::list steps;
  for (const auto& s : ds.provenance) {
    py::dict step;
    step["step"] = s.step;
    step["parameters"] = ConfigDict(s.parameters);
    steps.append(step);
  }
  d["provenance"] = steps;
  return d;
}

py::object Pair(const std::optional<std::pair<double, double>>& p) {
  if (!p) return py::none();
  return py::make_tuple(p->first, p->second);
}

py::dict EstimateDict(const fit::CoefficientEstimate& e) {
  py::dict d;
  d["name"] = e.name;
  d["law"] = e.law;
  d["equation"] = e.equation;
  d["unit"] = e.unit;
  d["published"] = e.published;
  d["status"] = fit::ToString(e.status);
  d["value"] = Optional(e.value);
  d["std_error"] = Optional(e.std_error);
  d["ci95"] = Pair(e.ci95);
  d["bootstrap_ci95"] = Pair(e.bootstrap_ci95);
  d["cases"] = e.cases;
  d["reason"] = e.reason;
  d["termination"] = e.termination;
  return d;
}

py::list Excluded(const std::vector<fit::ExcludedCase>& cases) {
  py::list l;
  for (const auto& c : cases) l.append(py::make_tuple(c.id, c.reason));
  return l;
}

// `impactfit fit FEATURES.csv` (the c1 and c2 laws fitted to the per-case
// features: a feature table carries no curves).
py::dict FitLaws(const fs::path& features, std::optional<fs::path> coeffs,
                 std::vector<std::string> laws, const std::string& loss, double loss_scale,
                 int bootstrap, std::uint64_t seed, bool include_outside, bool include_doubtful,
                 std::optional<double> um, std::optional<std::string> contact_height) {
  Violations v;
  fit::LawFitOptions opt;
  {
    const auto& names = fit::LawNames();
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ",") + std::string(n);
    for (const auto& law : laws)
      if (std::find(names.begin(), names.end(), law) == names.end())
        v.Add("--laws = " + law + "; must be among " + all);
  }
  opt.laws = laws;
  if (loss == "huber") opt.loss = fit::RobustLoss::kHuber;
  else if (loss == "cauchy") opt.loss = fit::RobustLoss::kCauchy;
  else if (loss != "none") v.Add("--loss = " + loss + "; must be none, huber or cauchy");
  if (!(loss_scale > 0)) v.Add("--loss-scale = " + Text(loss_scale) + "; must be > 0");
  else opt.loss_scale = loss_scale;
  if (bootstrap < 0 || bootstrap > 1000000)
    v.Add("--bootstrap = " + std::to_string(bootstrap) + "; must be a whole number in [0, 1e+06]");
  else opt.bootstrap_resamples = bootstrap;
  if (seed > 1000000000000ULL)
    v.Add("--seed = " + std::to_string(seed) + "; must be a whole number in [0, 1e+12]");
  else opt.seed = seed;
  opt.include_outside = include_outside;
  opt.include_doubtful = include_doubtful;
  opt.decay_laws_from_curves = false;
  if (um) {
    if (!(*um > 0 && *um <= 10000)) v.Add("--um = " + Text(*um) + "; must be in (0, 10000] (m/s)");
    else opt.u_m_m_per_s = *um;
  }
  v.ThrowIfAny();
  v.Append(opt.Validate());
  v.ThrowIfAny();
  const fs::path start_path = CoefficientsPath(coeffs);
  fit::CoefficientSet start = data::ReadCoefficientFile(start_path).set;
  start.contact_height_shape = ResolveContactHeight(contact_height, start, start_path.string());
  const std::vector<fit::CaseFeatures> cases = data::ReadFeaturesCsv(features);
  const fit::FitChainResult result = fit::FitLaws(cases, start, opt);

  py::list coefficients, law_results;
  for (const auto& e : result.coefficients) coefficients.append(EstimateDict(e));
  for (const auto& l : result.laws) {
    py::dict d;
    d["law"] = l.law;
    d["cases_used"] = l.cases_used;
    d["excluded"] = Excluded(l.excluded);
    d["whitened"] = l.whitened;
    d["converged"] = l.converged;
    d["termination"] = l.termination;
    law_results.append(d);
  }
  py::dict values;
  const fit::CoefficientSet fitted = fit::FittedCoefficientSet(result, start, cases, "python");
  for (const auto& info : fit::CoefficientTable()) values[py::str(std::string(info.name))] = fitted[info.id];
  py::dict out;
  out["cases_in"] = result.cases_in;
  out["coefficients"] = coefficients;
  out["values"] = values;
  out["laws"] = law_results;
  out["outside_domain"] = Excluded(result.outside_domain);
  out["table"] = fit::FormatFitTable(result);
  out["start"] = start_path.string();
  return out;
}

// The laws (fit/laws.h) on scalars; vectorized over numpy arrays below.
double HresStar(double fr0, double alpha0, double a1_slope, double a1_intercept) {
  const double sq = fit::HresStarSquared(fr0, alpha0, a1_slope, a1_intercept);
  return sq > 0 ? std::sqrt(sq) : std::nan("");
}

}  // namespace
}  // namespace impactfit::python

PYBIND11_MODULE(impactfit, m) {
  using namespace impactfit;
  using namespace impactfit::python;
  using py::arg;
  m.doc() =
      "ImpactFit: the impact loading function of dry granular flows on rigid barriers "
      "(Acta Geotechnica 2021), its validity domain, laws, datasets and law fits "
      "(docs/python.md). Forces in kN/m, times in s, angles in degrees.";
  m.attr("__version__") = kVersion;
  m.attr("git_revision") = kGitRevision;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

// The case keywords every case function takes (parameters, the CaseArgs, the keyword names).
#define IMPACTFIT_CASE_PARAMS                                                                \
  std::optional<double> h0, std::optional<double> alpha0, std::optional<double> u0,          \
      std::optional<double> n0, std::optional<std::string> case_id,                          \
      std::optional<fs::path> campaign, std::optional<double> L, std::optional<double> D,    \
      std::optional<double> rho_s, std::optional<double> um, std::optional<fs::path> coeffs
#define IMPACTFIT_CASE                                                                       \
  MakeCaseArgs(h0, alpha0, u0, n0, std::move(case_id), std::move(campaign), L, D, rho_s, um, \
               std::move(coeffs))
#define IMPACTFIT_CASE_ARGS                                                                   \
  arg("h0") = py::none(), arg("alpha0") = py::none(), arg("u0") = py::none(),                 \
  arg("n0") = py::none(), py::kw_only(), arg("case") = py::none(),                            \
  arg("campaign") = py::none(), arg("L") = py::none(), arg("D") = py::none(),                 \
  arg("rho_s") = py::none(), arg("um") = py::none(), arg("coeffs") = py::none()

  m.def("predict",
        [](IMPACTFIT_CASE_PARAMS, std::optional<double> t_end, double dt,
           std::optional<std::string> shape, std::optional<double> band) {
          return Predict(IMPACTFIT_CASE, t_end, dt, std::move(shape), band);
        },
        IMPACTFIT_CASE_ARGS, arg("t_end") = py::none(), arg("dt") = 1e-3,
        arg("contact_height") = py::none(), arg("band") = py::none(),
        "The loading function of a case, as `impactfit predict --json -o`: a dict with the "
        "summary keys of --json (Fr0, t_p_s, f_p_kN_per_m, impulse_kNs_per_m, f_res_kN_per_m, "
        "validity, ...; with band=P the _lo/_hi values) and the curve as numpy arrays (t_s, "
        "force_kN_per_m, f_lo_kN_per_m/f_hi_kN_per_m with a band, contact_height_m, "
        "overturning_moment_kNm_per_m). The case: h0 [m], alpha0 [deg], u0 [m/s], n0, or "
        "case='T01' (a row id or Table 3 tag of campaign, default paper80.csv). coeffs: a "
        "coefficient file (default: the published one). ValueError for bad input.");
  m.def("check",
        [](IMPACTFIT_CASE_PARAMS, std::optional<std::string> shape) {
          return Check(IMPACTFIT_CASE, std::move(shape));
        },
        IMPACTFIT_CASE_ARGS, arg("contact_height") = py::none(),
        "The validity domain (paper §4.2) for a case, as `impactfit check --json`: inside, "
        "any_fail, any_unknown, conditions (name, expression, value, limit, status, note), "
        "assumptions.");
  m.def("terms",
        [](IMPACTFIT_CASE_PARAMS, std::optional<std::string> shape) {
          return Terms(IMPACTFIT_CASE, std::move(shape));
        },
        IMPACTFIT_CASE_ARGS, arg("contact_height") = py::none(),
        "Every term of the loading function for a case: Fr0, psi0 and the seven laws at the "
        "case (h_res_star, k_res_star, c_n, b, u_r_m_per_s, c1, c2, ...), with `status` "
        "('ok' or why the function is undefined; undefined terms are None).");
#undef IMPACTFIT_CASE_ARGS
#undef IMPACTFIT_CASE_PARAMS
#undef IMPACTFIT_CASE
  m.def("coefficients", &Coefficients, arg("coeffs") = py::none(),
        "A coefficient file (default: the published one): values, published, std_error, "
        "material constants, covariance (18x18 numpy array or None), contact_height_shape, "
        "for_design, prediction_band (whether predict(band=...) works with it).");
  m.def("coefficient_names", [] {
    std::vector<std::string> names;
    for (const auto& c : fit::CoefficientTable()) names.emplace_back(c.name);
    return names;
  }, "The 18 coefficient names in their fixed order.");
  m.def("law_names", [] {
    std::vector<std::string> names;
    for (const auto& n : fit::LawNames()) names.emplace_back(n);
    return names;
  }, "The seven laws: a1, kres, cn, b, ur, c1, c2.");
  m.def("read_dataset", &ReadDataset, arg("path"),
        "An HDF5 dataset (docs/dataset-format.md) as numpy arrays: t_s, channels {name: array "
        "(n,) or (n, components)}, units, inputs, config, raw (the series as ingested, or "
        "None), h_res_m, deposit, provenance, id, source, ...");
  m.def("fit_laws", &FitLaws, arg("features"), py::kw_only(), arg("coeffs") = py::none(),
        arg("laws") = std::vector<std::string>{}, arg("loss") = "none", arg("loss_scale") = 1.0,
        arg("bootstrap") = 0, arg("seed") = 1, arg("include_outside") = false,
        arg("include_doubtful") = false, arg("um") = py::none(),
        arg("contact_height") = py::none(),
        "The staged law fits from a feature table (`impactfit extract -o FEATURES.csv`), as "
        "`impactfit fit FEATURES.csv`: coefficients (per coefficient: status, value, "
        "std_error, ci95, bootstrap_ci95, cases, reason), values (the set for prediction), "
        "laws, outside_domain, table (the CLI's table).");

  // The laws (Eqs. 13-24), vectorized: numpy arrays broadcast.
  m.def("h_res_star", py::vectorize(&HresStar), arg("Fr0"), arg("alpha0"), arg("a1_slope"),
        arg("a1_intercept"), "Eqs. 13-14: sqrt(Fr0^2 + a1_slope alpha0 + a1_intercept); NaN where <= 0.");
  m.def("k_res_star", py::vectorize([](double fr0, double k_p, double brk, double e) {
          return fit::KresStar(fr0, k_p, brk, e);
        }), arg("Fr0"), arg("k_p"), arg("kres_break"), arg("kres_exponent"), "Eq. 15.");
  m.def("c_n", py::vectorize([](double psi0, double s, double i) { return fit::Cn(psi0, s, i); }),
        arg("psi0"), arg("cn_slope"), arg("cn_intercept"), "Eq. 16, psi0 = n0 - n_cr.");
  m.def("growth_rate_b",
        py::vectorize([](double fr0, double alpha0, double d, double q, double l, double c) {
          return fit::GrowthRateB(fr0, alpha0, d, q, l, c);
        }), arg("Fr0"), arg("alpha0"), arg("b_decay"), arg("a2_quad"), arg("a2_lin"),
        arg("a2_const"), "Eqs. 18-19.");
  m.def("rarefaction_velocity", py::vectorize([](double fr0, double u_m, double c, double e) {
          return fit::RarefactionVelocity(fr0, u_m, c, e);
        }), arg("Fr0"), arg("u_m"), arg("ur_coeff"), arg("ur_exponent"), "Eq. 20 [m/s].");
  m.def("decay_shape_c1", py::vectorize([](double fr0, double alpha0, double a, double s, double i) {
          return fit::DecayShapeC1(fr0, alpha0, a, s, i);
        }), arg("Fr0"), arg("alpha0"), arg("c1_amp"), arg("a3_slope"), arg("a3_intercept"),
        "Eqs. 21-22.");
  m.def("decay_speed_c2", py::vectorize([](double fr0, double alpha0, double c, double s, double i) {
          return fit::DecaySpeedC2(fr0, alpha0, c, s, i);
        }), arg("Fr0"), arg("alpha0"), arg("c2_slope"), arg("a4_slope"), arg("a4_intercept"),
        "Eqs. 23-24.");
  m.def("published_coefficients_path", [] { return PublishedCoefficientsPath(); },
        "The published coefficient file the module uses by default.");
  m.def("data_dir", [] { return DataDir(); },
        "The packaged data folder (coefficients/, campaigns/, records/): $IMPACTFIT_DATA_DIR, "
        "else P/share/impactfit for a module installed under the prefix P, else the build's.");
}
