#include "impactfit/data/coefficient_file.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"

namespace impactfit::data {
namespace {

using nlohmann::json;
constexpr const char* kSchema = "impactfit.coefficients";
constexpr int kSchemaVersion = 1;

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& where, const std::string& what) const {
    throw InputError(file_ + ": " + where + ": " + what);
  }
  const json& Member(const json& obj, const std::string& where, const char* key) const {
    if (!obj.is_object()) Fail(where, "expected an object");
    auto it = obj.find(key);
    if (it == obj.end()) Fail(where, std::string("missing key \"") + key + "\"");
    return *it;
  }
  double Number(const json& obj, const std::string& where, const char* key) const {
    const json& v = Member(obj, where, key);
    if (!v.is_number()) Fail(where + "." + key, "expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail(where + "." + key, "expected a finite number");
    return x;
  }
  std::optional<double> OptNumber(const json& obj, const std::string& where,
                                  const char* key) const {
    auto it = obj.find(key);
    if (it == obj.end() || it->is_null()) return std::nullopt;
    return Number(obj, where, key);
  }
  std::string String(const json& obj, const std::string& where, const char* key) const {
    const json& v = Member(obj, where, key);
    if (!v.is_string()) Fail(where + "." + key, "expected a string");
    return v.get<std::string>();
  }
  std::optional<std::pair<double, double>> OptPair(const json& obj, const std::string& where,
                                                   const char* key) const {
    auto it = obj.find(key);
    if (it == obj.end() || it->is_null()) return std::nullopt;
    return Pair(obj, where, key);
  }
  std::pair<double, double> Pair(const json& obj, const std::string& where,
                                 const char* key) const {
    const json& v = Member(obj, where, key);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      Fail(where + "." + key, "expected [low, high]");
    return {v[0].get<double>(), v[1].get<double>()};
  }

 private:
  std::string file_;
};

json OptJson(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json OptJson(const std::optional<std::pair<double, double>>& v) {
  return v ? json::array({v->first, v->second}) : json(nullptr);
}

}  // namespace

CoefficientFile ReadCoefficientFile(const std::filesystem::path& path, bool allow_missing_values) {
  const std::string name = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(name + ": cannot open coefficient file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(name + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  }
  Reader r(name);
  if (r.String(doc, "$", "schema") != kSchema)
    r.Fail("$.schema", std::string("expected \"") + kSchema + "\"");
  if (const double v = r.Number(doc, "$", "schema_version"); v != kSchemaVersion)
    r.Fail("$.schema_version", "version " + std::to_string(v) + " is not supported (expected 1)");

  CoefficientFile out;
  out.set.source = r.String(doc, "$", "source");
  // The Eq. 17 form the b law is a rate for; files without the key (the
  // published one, files written before it) mean the exponential form.
  if (auto it = doc.find("contact_height_shape"); it != doc.end()) {
    const std::string shape = r.String(doc, "$", "contact_height_shape");
    const auto parsed = fit::ContactHeightShapeByName(shape);
    if (!parsed)
      r.Fail("$.contact_height_shape",
             "unknown contact height shape \"" + shape + "\" (expected exponential, hyperbolic or tbar)");
    out.set.contact_height_shape = *parsed;
    out.set.contact_height_shape_stated = true;
  }
  out.records.resize(fit::kNumCoefficients);
  std::vector<bool> seen(fit::kNumCoefficients, false);
  const json& list = r.Member(doc, "$", "coefficients");
  if (!list.is_array()) r.Fail("$.coefficients", "expected a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = "$.coefficients[" + std::to_string(i) + "]";
    const json& e = list[i];
    const std::string cname = r.String(e, where, "name");
    const auto id = fit::CoefficientByName(cname);
    if (!id) r.Fail(where + ".name", "unknown coefficient \"" + cname + "\"");
    const std::size_t k = fit::Index(*id);
    if (seen[k]) r.Fail(where + ".name", "coefficient \"" + cname + "\" given twice");
    seen[k] = true;
    const auto& info = fit::CoefficientTable()[k];
    CoefficientRecord& rec = out.records[k];
    rec.name = cname;
    rec.law = std::string(info.law);
    rec.equation = std::string(info.equation);
    rec.unit = std::string(info.unit);
    rec.published = r.Number(e, where, "published");
    rec.value = r.OptNumber(e, where, "value");
    rec.fitted = e.value("fitted", false);
    rec.std_error = r.OptNumber(e, where, "std_error");
    rec.ci95 = r.OptPair(e, where, "ci95");
    rec.bootstrap_ci95 = r.OptPair(e, where, "bootstrap_ci95");
    if (auto it = e.find("cases"); it != e.end() && it->is_number_integer())
      rec.cases = it->get<int>();
    rec.identifiable = e.value("identifiable", true);
    rec.reason = e.value("reason", std::string());
    rec.termination = e.value("termination", std::string());
    if (rec.value) {
      out.set[*id] = *rec.value;
    } else if (!allow_missing_values) {
      r.Fail(where + ".value", "coefficient \"" + cname + "\" has no value" +
                                   (rec.reason.empty() ? "" : " (" + rec.reason + ")"));
    }
  }
  for (std::size_t k = 0; k < fit::kNumCoefficients; ++k) {
    if (!seen[k])
      r.Fail("$.coefficients", "missing coefficient \"" +
                                   std::string(fit::CoefficientTable()[k].name) + "\"");
  }

  const json& constants = r.Member(doc, "$", "constants");
  if (!constants.is_array()) r.Fail("$.constants", "expected a list");
  for (std::size_t i = 0; i < constants.size(); ++i) {
    const std::string where = "$.constants[" + std::to_string(i) + "]";
    const std::string cname = r.String(constants[i], where, "name");
    const double v = r.Number(constants[i], where, "value");
    if (cname == "k_p") out.set.material.k_p = v;
    else if (cname == "n_cr") out.set.material.n_cr = v;
    else if (cname == "u_m") out.set.material.u_m_m_per_s = v;
    else r.Fail(where + ".name", "unknown constant \"" + cname + "\" (expected k_p, n_cr, u_m)");
  }
  if (std::isnan(out.set.material.k_p)) r.Fail("$.constants", "missing constant \"k_p\"");
  if (std::isnan(out.set.material.n_cr)) r.Fail("$.constants", "missing constant \"n_cr\"");
  if (std::isnan(out.set.material.u_m_m_per_s)) r.Fail("$.constants", "missing constant \"u_m\"");
  for (const std::string& m : fit::ValidateMaterialConstants(out.set.material))
    r.Fail("$.constants", m);
  if (doc.contains("u_m_by_n0")) {
    const json& t = r.Member(doc["u_m_by_n0"], "$.u_m_by_n0", "table");
    if (!t.is_array() || t.empty()) r.Fail("$.u_m_by_n0.table", "expected a non-empty list");
    auto& table = out.set.material.u_m_by_n0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string where = "$.u_m_by_n0.table[" + std::to_string(i) + "]";
      const double n0 = r.Number(t[i], where, "n0");
      const double u = r.Number(t[i], where, "u_m");
      if (!(n0 > 0 && n0 < 1)) r.Fail(where + ".n0", "must be in (0, 1)");
      if (!(u > 0) || !std::isfinite(u)) r.Fail(where + ".u_m", "must be a finite number > 0 (m/s)");
      if (!table.empty() && !(n0 > table.back().first))
        r.Fail(where + ".n0", "must increase along the table");
      table.emplace_back(n0, u);
    }
  }

  if (doc.contains("fitness")) {
    const json& f = doc["fitness"];
    if (!f.is_object() || !f.contains("for_design") || !f["for_design"].is_boolean())
      r.Fail("$.fitness.for_design", "expected true or false");
    out.set.fitness.for_design = f["for_design"].get<bool>();
    if (f.contains("verdict") && f["verdict"].is_string())
      out.set.fitness.verdict = f["verdict"].get<std::string>();
  }
  const json& v = r.Member(doc, "$", "validity");
  fit::ValidityDomain& d = out.set.domain;
  d.fr0_max = r.Number(v, "$.validity", "Fr0_max");
  d.alpha0_min_deg = r.Number(v, "$.validity", "alpha0_min_deg");
  d.l_over_h0_min = r.Number(v, "$.validity", "L_over_h0_min");
  d.d_over_h0_max = r.Number(v, "$.validity", "D_over_h0_max");
  const json& env = r.Member(v, "$.validity", "envelope");
  auto range = [&](const char* key) {
    const auto p = r.Pair(env, "$.validity.envelope", key);
    return fit::Range{p.first, p.second};
  };
  d.h0_m = range("h0_m");
  d.alpha0_deg = range("alpha0_deg");
  d.n0 = range("n0");
  d.u0_m_per_s = range("u0_m_per_s");
  d.L_m = range("L_m");

  if (auto it = doc.find("laws"); it != doc.end()) {
    if (!it->is_array()) r.Fail("$.laws", "expected a list");
    for (std::size_t i = 0; i < it->size(); ++i) {
      const json& l = (*it)[i];
      const std::string where = "$.laws[" + std::to_string(i) + "]";
      LawRecord rec;
      rec.law = r.String(l, where, "law");
      rec.cases = l.value("cases", 0);
      rec.dof = l.value("dof", 0);
      rec.termination = l.value("termination", std::string());
      rec.sigma = l.value("sigma", 0.0);
      rec.whitened = l.value("whitened", false);
      rec.coefficients = l.value("coefficients", std::vector<std::string>());
      if (auto c = l.find("correlation"); c != l.end() && c->is_array()) {
        for (const json& row : *c) {
          if (!row.is_array() || row.size() != rec.coefficients.size())
            r.Fail(where + ".correlation", "expected one row of " +
                                               std::to_string(rec.coefficients.size()) +
                                               " numbers per coefficient");
          std::vector<double> values;
          for (const json& x : row)
            values.push_back(x.is_number() ? x.get<double>()
                                           : std::numeric_limits<double>::quiet_NaN());
          rec.correlation.push_back(std::move(values));
        }
      }
      out.laws.push_back(std::move(rec));
    }
  }
  // The covariance, block-diagonal per law: each law's correlation times the
  // standard errors of its coefficients.
  {
    constexpr std::size_t N = fit::kNumCoefficients;
    std::vector<double> cov(N * N, 0.0);
    bool any = false;
    for (const LawRecord& l : out.laws) {
      if (l.correlation.size() != l.coefficients.size()) continue;
      for (std::size_t a = 0; a < l.coefficients.size(); ++a)
        for (std::size_t b = 0; b < l.coefficients.size(); ++b) {
          const auto ia = fit::CoefficientByName(l.coefficients[a]);
          const auto ib = fit::CoefficientByName(l.coefficients[b]);
          if (!ia || !ib) continue;
          const auto& sa = out.records[fit::Index(*ia)].std_error;
          const auto& sb = out.records[fit::Index(*ib)].std_error;
          const double rho = l.correlation[a][b];
          if (!sa || !sb || !std::isfinite(rho)) continue;
          cov[fit::Index(*ia) * N + fit::Index(*ib)] = rho * *sa * *sb;
          any = true;
        }
    }
    if (any) out.set.covariance = std::move(cov);
  }
  // The full covariance, where the file has it (it also holds the
  // covariances between laws fitted jointly), in place of the per-law one.
  if (auto it = doc.find("covariance"); it != doc.end() && it->is_object()) {
    constexpr std::size_t N = fit::kNumCoefficients;
    const json& order = it->value("order", json::array());
    const json& matrix = it->value("matrix", json::array());
    if (!order.is_array() || !matrix.is_array() || order.size() != N || matrix.size() != N)
      throw InputError(path.string() + ": covariance must have an \"order\" of the " +
                       std::to_string(N) + " coefficient names and an " + std::to_string(N) +
                       " x " + std::to_string(N) + " \"matrix\"");
    std::array<std::size_t, N> index{};
    for (std::size_t a = 0; a < N; ++a) {
      const auto id = order[a].is_string() ? fit::CoefficientByName(order[a].get<std::string>())
                                           : std::nullopt;
      if (!id) throw InputError(path.string() + ": covariance order entry " + std::to_string(a + 1) +
                                " is not a coefficient name");
      index[a] = fit::Index(*id);
    }
    std::vector<double> cov(N * N, 0.0);
    for (std::size_t a = 0; a < N; ++a) {
      if (!matrix[a].is_array() || matrix[a].size() != N)
        throw InputError(path.string() + ": covariance matrix row " + std::to_string(a + 1) +
                         " must hold " + std::to_string(N) + " numbers or nulls");
      for (std::size_t b = 0; b < N; ++b) {
        const json& x = matrix[a][b];
        if (x.is_null()) continue;
        if (!x.is_number() || !std::isfinite(x.get<double>()))
          throw InputError(path.string() + ": covariance matrix entry (" + std::to_string(a + 1) +
                           ", " + std::to_string(b + 1) + ") must be a finite number or null");
        cov[index[a] * N + index[b]] = x.get<double>();
      }
    }
    out.set.covariance = std::move(cov);
  }
  if (auto it = doc.find("prediction_scatter"); it != doc.end() && it->is_object()) {
    auto& sc = out.set.scatter;
    const auto num = [&](const char* k) {
      return it->contains(k) && (*it)[k].is_number() ? (*it)[k].get<double>()
                                                      : std::numeric_limits<double>::quiet_NaN();
    };
    sc.log_f_p = num("log_f_p");
    sc.log_impulse = num("log_impulse");
    sc.log_f_res = num("log_f_res");
    sc.nrmse = num("nrmse");
    sc.cases = it->value("cases", 0);
  }
  return out;
}

void WriteCoefficientFile(const std::filesystem::path& path, const CoefficientFile& file) {
  json doc;
  doc["schema"] = kSchema;
  doc["schema_version"] = kSchemaVersion;
  doc["source"] = file.set.source;
  doc["contact_height_shape"] = std::string(fit::ContactHeightShapeName(file.set.contact_height_shape));
  json list = json::array();
  for (std::size_t k = 0; k < fit::kNumCoefficients; ++k) {
    const auto& info = fit::CoefficientTable()[k];
    const CoefficientRecord& rec = file.records.at(k);
    json e;
    e["name"] = std::string(info.name);
    e["law"] = std::string(info.law);
    e["equation"] = std::string(info.equation);
    e["unit"] = std::string(info.unit);
    e["published"] = rec.published;
    e["value"] = OptJson(rec.value);
    e["fitted"] = rec.fitted;
    e["std_error"] = OptJson(rec.std_error);
    e["ci95"] = OptJson(rec.ci95);
    e["bootstrap_ci95"] = OptJson(rec.bootstrap_ci95);
    e["cases"] = rec.cases ? json(*rec.cases) : json(nullptr);
    e["identifiable"] = rec.identifiable;
    if (!rec.reason.empty()) e["reason"] = rec.reason;
    if (!rec.termination.empty()) e["termination"] = rec.termination;
    list.push_back(e);
  }
  doc["coefficients"] = list;
  if (!file.laws.empty()) {
    json laws = json::array();
    for (const LawRecord& l : file.laws) {
      json corr = json::array();
      for (const auto& row : l.correlation) {
        json jr = json::array();
        for (double x : row) jr.push_back(std::isfinite(x) ? json(x) : json(nullptr));
        corr.push_back(jr);
      }
      // The covariance of the law's coefficients (correlation times standard
      // errors), written out for tools that read only this file.
      json cov = json::array();
      for (std::size_t a = 0; a < l.correlation.size(); ++a) {
        json jr = json::array();
        for (std::size_t b = 0; b < l.correlation[a].size(); ++b) {
          const auto ia = fit::CoefficientByName(l.coefficients[a]);
          const auto ib = fit::CoefficientByName(l.coefficients[b]);
          const auto& sa = ia ? file.records[fit::Index(*ia)].std_error : std::nullopt;
          const auto& sb = ib ? file.records[fit::Index(*ib)].std_error : std::nullopt;
          const double x = sa && sb ? l.correlation[a][b] * *sa * *sb
                                    : std::numeric_limits<double>::quiet_NaN();
          jr.push_back(std::isfinite(x) ? json(x) : json(nullptr));
        }
        cov.push_back(jr);
      }
      laws.push_back({{"law", l.law},
                      {"covariance", cov},
                      {"cases", l.cases},
                      {"dof", l.dof},
                      {"termination", l.termination},
                      {"sigma", l.sigma},
                      {"whitened", l.whitened},
                      {"coefficients", l.coefficients},
                      {"correlation", corr}});
    }
    doc["laws"] = laws;
  }
  const auto& m = file.set.material;
  doc["constants"] = json::array({{{"name", "k_p"}, {"value", m.k_p}, {"unit", "-"}},
                                  {{"name", "n_cr"}, {"value", m.n_cr}, {"unit", "-"}},
                                  {{"name", "u_m"}, {"value", m.u_m_m_per_s}, {"unit", "m/s"}}});
  if (!m.u_m_by_n0.empty()) {
    json table = json::array();
    for (const auto& [n0, u] : m.u_m_by_n0) table.push_back({{"n0", n0}, {"u_m", u}});
    doc["u_m_by_n0"] = {{"unit", "m/s"},
                        {"note", "u_m used by the fit per porosity (confined tests); predictions "
                                 "interpolate linearly in n0 and take the end values beyond"},
                        {"table", table}};
  }
  if (file.set.covariance.size() == fit::kNumCoefficients * fit::kNumCoefficients) {
    constexpr std::size_t N = fit::kNumCoefficients;
    json order = json::array(), matrix = json::array();
    for (const auto& info : fit::CoefficientTable()) order.push_back(std::string(info.name));
    for (std::size_t a = 0; a < N; ++a) {
      json row = json::array();
      for (std::size_t b = 0; b < N; ++b) {
        const double x = file.set.covariance[a * N + b];
        row.push_back(std::isfinite(x) ? json(x) : json(nullptr));
      }
      matrix.push_back(row);
    }
    doc["covariance"] = {{"order", order},
                         {"note", "covariance of the 18 coefficients in their own units, rows and "
                                  "columns in this order; zero between laws fitted separately"},
                         {"matrix", matrix}};
  }
  if (file.set.scatter.cases > 0) {
    const auto& sc = file.set.scatter;
    const auto n = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
    doc["prediction_scatter"] = {
        {"note", "scatter of DEM cases about the laws' predictions, from the leave-one-out: RMS "
                 "of log(predicted/DEM) for f_p, impulse and f_res, RMS NRMSE of f(t); predict "
                 "--band adds it to the coefficients' covariance"},
        {"log_f_p", n(sc.log_f_p)}, {"log_impulse", n(sc.log_impulse)},
        {"log_f_res", n(sc.log_f_res)}, {"nrmse", n(sc.nrmse)}, {"cases", sc.cases}};
  }
  doc["fitness"] = {{"for_design", file.set.fitness.for_design},
                    {"verdict", file.set.fitness.verdict}};
  const auto& d = file.set.domain;
  auto pair = [](const fit::Range& r) { return json::array({r.lo, r.hi}); };
  doc["validity"] = {{"Fr0_max", d.fr0_max},
                     {"alpha0_min_deg", d.alpha0_min_deg},
                     {"L_over_h0_min", d.l_over_h0_min},
                     {"D_over_h0_max", d.d_over_h0_max},
                     {"envelope",
                      {{"h0_m", pair(d.h0_m)},
                       {"alpha0_deg", pair(d.alpha0_deg)},
                       {"n0", pair(d.n0)},
                       {"u0_m_per_s", pair(d.u0_m_per_s)},
                       {"L_m", pair(d.L_m)}}}};
  AtomicTextFile out(path);
  out.stream() << doc.dump(2) << '\n';
  out.Commit();
}

}  // namespace impactfit::data
