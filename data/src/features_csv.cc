#include "impactfit/data/features_csv.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <utility>

#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {
namespace {

using fit::CaseFeatures;
using fit::Measured;

using FeatureMember = Measured CaseFeatures::*;
const std::array<std::pair<const char*, FeatureMember>, 14>& FeatureColumns() {
  static const std::array<std::pair<const char*, FeatureMember>, 14> columns = {{
      {"f_p_kN_per_m", &CaseFeatures::f_p_kN_per_m},
      {"t_p_s", &CaseFeatures::t_p_s},
      {"period_s", &CaseFeatures::period_s},
      {"u_r_m_per_s", &CaseFeatures::u_r_m_per_s},
      {"f_res_kN_per_m", &CaseFeatures::f_res_kN_per_m},
      {"h_res_m", &CaseFeatures::h_res_m},
      {"h_res_star", &CaseFeatures::h_res_star},
      {"k_res_star", &CaseFeatures::k_res_star},
      {"t_bar_s", &CaseFeatures::t_bar_s},
      {"tp_over_tbar", &CaseFeatures::tp_over_tbar},
      {"b", &CaseFeatures::b},
      {"c1", &CaseFeatures::c1},
      {"c2", &CaseFeatures::c2},
      {"impulse_kNs_per_m", &CaseFeatures::impulse_kNs_per_m},
  }};
  return columns;
}

std::string Cell(double v) {
  if (!std::isfinite(v)) return "";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

fit::Quality ParseQuality(std::string_view s, const std::string& where) {
  if (s == "good") return fit::Quality::kGood;
  if (s == "doubtful") return fit::Quality::kDoubtful;
  if (s == "missing" || s.empty()) return fit::Quality::kMissing;
  throw InputError(where + ": quality \"" + std::string(s) +
                   "\" is not one of good, doubtful, missing");
}

}  // namespace

void WriteFeaturesCsv(const std::filesystem::path& path,
                      const std::vector<CaseFeatures>& features) {
  AtomicTextFile file(path);
  auto& out = file.stream();
  out << "id,source,h0_m,alpha0_deg,u0_m_per_s,n0,L_m,D_m,rho_s_kg_per_m3,u_m_m_per_s,at_rest,"
         "weight";
  for (const auto& [name, member] : FeatureColumns())
    out << ',' << name << ',' << name << "_se," << name << "_quality";
  out << '\n';
  for (const auto& f : features) {
    // Text is quoted (RFC 4180) when it holds a comma or a quote; a line
    // break would not read back as the same id.
    if (f.id.find_first_of("\n\r") != std::string::npos)
      throw InputError("features: id \"" + f.id + "\" contains a line break");
    const auto& c = f.impact;
    out << CsvText(f.id) << ',' << CsvText(f.source) << ',' << Cell(c.h0_m) << ','
        << Cell(c.alpha0_deg) << ',' << Cell(c.u0_m_per_s) << ',' << Cell(c.n0) << ','
        << (c.L_m ? Cell(*c.L_m) : "") << ',' << (c.D_m ? Cell(*c.D_m) : "") << ',' << Cell(c.rho_s_kg_per_m3) << ','
        << Cell(f.u_m_m_per_s) << ',' << (f.at_rest ? 1 : 0) << ',' << Cell(f.weight);
    for (const auto& [name, member] : FeatureColumns()) {
      const Measured& m = f.*member;
      out << ',' << Cell(m.value) << ',' << Cell(m.std_error) << ',' << fit::ToString(m.quality);
    }
    out << '\n';
  }
  file.Commit();
}

// The largest magnitude a feature table may hold: far beyond any physical
// value in its units, small enough that the fits' arithmetic stays finite.
constexpr double kMaxMagnitude = 1e12;

std::vector<CaseFeatures> ReadFeaturesCsv(const std::filesystem::path& path) {
  std::vector<CaseFeatures> out;
  std::map<std::string, std::string> line_of_id;
  auto check_header = [](const std::vector<std::string>& names, const std::string& where) {
    bool any_feature = false;
    for (const auto& [name, member] : FeatureColumns())
      for (const auto& n : names) any_feature = any_feature || n == name;
    if (any_feature) return;
    const bool campaign = std::find(names.begin(), names.end(), "group") != names.end();
    throw InputError(where + ": " +
                     (campaign ? std::string("a campaign file, not a feature table")
                               : std::string("not a feature table")) +
                     " (no feature column such as f_p_kN_per_m, k_res_star, c1; feature tables "
                     "are written by `impactfit extract` or `synthesize`)");
  };
  ReadCsvTable(path, "features file", {"id", "h0_m", "alpha0_deg", "u0_m_per_s", "n0"}, "",
               [&out, &line_of_id](const CsvRow& row) {
                 CaseFeatures f;
                 f.id = std::string(row.Field("id"));
                 if (f.id.empty()) throw InputError(row.where() + ": column id: empty");
                 if (const auto [it, fresh] = line_of_id.emplace(f.id, row.where()); !fresh)
                   throw InputError(row.where() + ": column id: duplicate id \"" + f.id +
                                    "\" (also " + it->second +
                                    "); each case may appear once");
                 auto bounded = [&row](std::string_view column, bool required) {
                   const double x = row.Number(column, required);
                   if (std::isfinite(x) && std::abs(x) > kMaxMagnitude)
                     throw InputError(row.where() + ": column " + std::string(column) + " = " +
                                      Cell(x) + "; must be within +-1e12");
                   return x;
                 };
                 f.source = std::string(row.Field("source"));
                 f.impact.h0_m = bounded("h0_m", true);
                 f.impact.alpha0_deg = bounded("alpha0_deg", true);
                 f.impact.u0_m_per_s = bounded("u0_m_per_s", true);
                 f.impact.n0 = bounded("n0", true);
                 if (const double L = bounded("L_m", false); std::isfinite(L)) f.impact.L_m = L;
                 if (const double D = bounded("D_m", false); std::isfinite(D)) f.impact.D_m = D;
                 if (const double r = bounded("rho_s_kg_per_m3", false); std::isfinite(r))
                   f.impact.rho_s_kg_per_m3 = r;
                 f.u_m_m_per_s = bounded("u_m_m_per_s", false);
                 if (std::isfinite(f.u_m_m_per_s) && !(f.u_m_m_per_s > 0))
                   throw InputError(row.where() + ": column u_m_m_per_s = " + Cell(f.u_m_m_per_s) +
                                    "; must be > 0 (m/s) or empty");
                 f.at_rest = row.Field("at_rest") == "1";
                 if (const double w = bounded("weight", false); std::isfinite(w)) {
                   if (!(w > 0))
                     throw InputError(row.where() + ": column weight = " + Cell(w) +
                                      "; must be > 0");
                   f.weight = w;
                 }
                 for (const auto& [name, member] : FeatureColumns()) {
                   Measured& m = f.*member;
                   m.value = bounded(name, false);
                   const std::string se = std::string(name) + "_se";
                   m.std_error = bounded(se, false);
                   if (std::isfinite(m.std_error) && !(m.std_error > 0))
                     throw InputError(row.where() + ": column " + se + " = " + Cell(m.std_error) +
                                      ": a standard error must be > 0 (or empty)");
                   m.quality = ParseQuality(row.Field(std::string(name) + "_quality"), row.where());
                   if (m.usable() && !std::isfinite(m.value))
                     throw InputError(row.where() + ": column " + name + ": empty but quality is " +
                                      fit::ToString(m.quality));
                 }
                 for (const auto& v : f.impact.Validate()) throw InputError(row.where() + ": " + v);
                 out.push_back(std::move(f));
               },
               check_header);
  return out;
}

}  // namespace impactfit::data
