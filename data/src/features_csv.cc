#include "impactfit/data/features_csv.h"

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
    if (f.id.find_first_of(",\n\r") != std::string::npos || f.source.find(',') != std::string::npos)
      throw InputError("features: id \"" + f.id + "\" contains a comma or line break");
    const auto& c = f.impact;
    out << f.id << ',' << f.source << ',' << Cell(c.h0_m) << ',' << Cell(c.alpha0_deg) << ','
        << Cell(c.u0_m_per_s) << ',' << Cell(c.n0) << ',' << (c.L_m ? Cell(*c.L_m) : "") << ','
        << (c.D_m ? Cell(*c.D_m) : "") << ',' << Cell(c.rho_s_kg_per_m3) << ','
        << Cell(f.u_m_m_per_s) << ',' << (f.at_rest ? 1 : 0) << ',' << Cell(f.weight);
    for (const auto& [name, member] : FeatureColumns()) {
      const Measured& m = f.*member;
      out << ',' << Cell(m.value) << ',' << Cell(m.std_error) << ',' << fit::ToString(m.quality);
    }
    out << '\n';
  }
  file.Commit();
}

std::vector<CaseFeatures> ReadFeaturesCsv(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file + ": cannot open features file");
  std::map<std::string, std::size_t, std::less<>> col;
  std::vector<CaseFeatures> out;
  std::string raw;
  std::size_t line_no = 0;
  bool have_header = false;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string_view line = TrimLine(raw, line_no == 1);
    if (line.empty() || line.front() == '#') continue;
    const auto fields = SplitFields(line, ',');
    const std::string where = file + ":" + std::to_string(line_no);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) col[std::string(fields[i])] = i;
      for (const char* c : {"id", "h0_m", "alpha0_deg", "u0_m_per_s", "n0"})
        if (!col.contains(c)) throw InputError(where + ": missing column \"" + c + "\"");
      have_header = true;
      continue;
    }
    auto field = [&](const std::string& name) -> std::string_view {
      auto it = col.find(name);
      if (it == col.end() || it->second >= fields.size()) return {};
      return fields[it->second];
    };
    auto number = [&](const std::string& name, bool required) {
      const std::string_view s = field(name);
      if (s.empty()) {
        if (required) throw InputError(where + ": column " + name + ": empty");
        return std::numeric_limits<double>::quiet_NaN();
      }
      const auto v = ParseFiniteDouble(s);
      if (!v)
        throw InputError(where + ": column " + name + ": \"" + std::string(s) +
                         "\" is not a finite number");
      return *v;
    };
    CaseFeatures f;
    f.id = std::string(field("id"));
    f.source = std::string(field("source"));
    f.impact.h0_m = number("h0_m", true);
    f.impact.alpha0_deg = number("alpha0_deg", true);
    f.impact.u0_m_per_s = number("u0_m_per_s", true);
    f.impact.n0 = number("n0", true);
    if (const double L = number("L_m", false); std::isfinite(L)) f.impact.L_m = L;
    if (const double D = number("D_m", false); std::isfinite(D)) f.impact.D_m = D;
    if (const double r = number("rho_s_kg_per_m3", false); std::isfinite(r))
      f.impact.rho_s_kg_per_m3 = r;
    f.u_m_m_per_s = number("u_m_m_per_s", false);
    f.at_rest = field("at_rest") == "1";
    if (const double w = number("weight", false); std::isfinite(w)) f.weight = w;
    for (const auto& [name, member] : FeatureColumns()) {
      Measured& m = f.*member;
      m.value = number(name, false);
      m.std_error = number(std::string(name) + "_se", false);
      m.quality = ParseQuality(field(std::string(name) + "_quality"), where);
      if (m.usable() && !std::isfinite(m.value))
        throw InputError(where + ": column " + name + ": empty but quality is " +
                         fit::ToString(m.quality));
    }
    for (const auto& v : f.impact.Validate()) throw InputError(where + ": " + v);
    out.push_back(std::move(f));
  }
  if (!have_header) throw InputError(file + ": empty features file (no header row)");
  return out;
}

}  // namespace impactfit::data
