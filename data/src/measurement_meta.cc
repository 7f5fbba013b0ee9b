#include "impactfit/data/measurement_meta.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <variant>

#include "impactfit/core/error.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {
namespace {

using Meta = MeasurementMetadata;

std::string Num(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

struct NumberKey {
  const char* name;
  const char* alias;
  std::optional<double> Meta::*member;
};
constexpr NumberKey kNumberKeys[] = {
    {"h0_m", "h0", &Meta::h0_m},
    {"u0_m_per_s", "u0", &Meta::u0_m_per_s},
    {"alpha0_deg", "alpha0", &Meta::alpha0_deg},
    {"n0", "n0", &Meta::n0},
    {"bulk_density_kg_per_m3", "bulk_density", &Meta::bulk_density_kg_per_m3},
    {"rho_s_kg_per_m3", "rho_s", &Meta::rho_s_kg_per_m3},
    {"L_m", "L", &Meta::L_m},
    {"width_m", "width", &Meta::width_m},
    {"slope_deg", "slope", &Meta::slope_deg},
    {"D_m", "D", &Meta::D_m},
    {"sampling_rate_Hz", "sampling_rate", &Meta::sampling_rate_Hz},
};
struct TextKey {
  const char* name;
  std::string Meta::*member;
};
constexpr TextKey kTextKeys[] = {{"material", &Meta::material},
                                 {"citation", &Meta::citation},
                                 {"id", &Meta::id},
                                 {"notes", &Meta::notes}};

std::string KnownKeys() {
  std::string s;
  for (const auto& k : kNumberKeys) s += std::string(s.empty() ? "" : ", ") + k.name;
  for (const auto& k : kTextKeys) s += std::string(", ") + k.name;
  return s + ", source";
}

using Value = std::variant<std::monostate, double, std::string>;  // monostate: null

// Applies one key; `where` locates it for messages; `seen` catches repeats.
void Assign(Meta* m, const std::string& key, const Value& value, const std::string& where,
            std::set<std::string>* seen) {
  auto once = [&](const char* canonical) {
    if (!seen->insert(canonical).second)
      throw InputError(where + ": " + canonical + " is given twice");
  };
  if (std::holds_alternative<std::monostate>(value)) return;  // null: not given
  for (const auto& k : kNumberKeys) {
    if (key != k.name && key != k.alias) continue;
    once(k.name);
    const double* d = std::get_if<double>(&value);
    if (d == nullptr)
      throw InputError(where + ": " + key + " = \"" + std::get<std::string>(value) +
                       "\": must be a number (SI unit: " + k.name + ")");
    if (!std::isfinite(*d)) throw InputError(where + ": " + key + ": must be finite");
    m->*k.member = *d;
    return;
  }
  for (const auto& k : kTextKeys) {
    if (key != k.name) continue;
    once(k.name);
    const std::string* s = std::get_if<std::string>(&value);
    if (s == nullptr) throw InputError(where + ": " + key + ": must be text");
    m->*k.member = *s;
    return;
  }
  if (key == "source") {
    once("source");
    const std::string* s = std::get_if<std::string>(&value);
    const auto src = s != nullptr ? ParseDatasetSource(*s) : std::nullopt;
    if (!src || (*src != DatasetSource::kFlume && *src != DatasetSource::kField))
      throw InputError(where +
                       ": source = " + (s != nullptr ? "\"" + *s + "\"" : std::string("a number")) +
                       ": must be \"flume\" or \"field\"");
    m->source = *src;
    return;
  }
  throw InputError(where + ": unknown key \"" + key + "\"; known keys: " + KnownKeys());
}

std::string Join(const std::vector<std::string>& v) {
  std::string all;
  for (const auto& m : v) all += (all.empty() ? "" : "; ") + m;
  return all;
}

}  // namespace

std::vector<std::string> MeasurementMetadata::Validate() const {
  std::vector<std::string> v;
  if (!h0_m) v.push_back("missing h0_m (flow height, m)");
  if (!u0_m_per_s) v.push_back("missing u0_m_per_s (impact velocity, m/s)");
  if (!alpha0_deg) v.push_back("missing alpha0_deg (front inclination from the horizontal, deg)");
  if (!n0 && !bulk_density_kg_per_m3)
    v.push_back("missing n0 (porosity; or bulk_density_kg_per_m3 with rho_s_kg_per_m3)");
  if (bulk_density_kg_per_m3 && !rho_s_kg_per_m3)
    v.push_back(
        "missing rho_s_kg_per_m3 (grain density, needed with bulk_density_kg_per_m3 "
        "to give n0)");
  // The case rules of fit::ImpactCase for the values that are given (valid
  // stand-ins for the missing ones, so only given values are reported).
  fit::ImpactCase c;
  c.h0_m = h0_m.value_or(1.0);
  c.u0_m_per_s = u0_m_per_s.value_or(1.0);
  c.alpha0_deg = alpha0_deg.value_or(45.0);
  c.n0 = n0.value_or(0.4);
  c.L_m = L_m;
  c.D_m = D_m;
  c.rho_s_kg_per_m3 = rho_s_kg_per_m3.value_or(2600.0);
  for (std::string& m : c.Validate()) v.push_back(std::move(m));
  if (bulk_density_kg_per_m3 && rho_s_kg_per_m3 && *rho_s_kg_per_m3 > 0) {
    const double rho = *bulk_density_kg_per_m3, rho_s = *rho_s_kg_per_m3;
    if (!(rho > 0.0 && rho < rho_s)) {
      v.push_back("bulk_density_kg_per_m3 = " + Num(rho) +
                  ": must be in (0, rho_s_kg_per_m3 = " + Num(rho_s) + ")");
    } else if (n0 && std::abs(1.0 - rho / rho_s - *n0) > 0.005) {
      v.push_back("n0 = " + Num(*n0) + ": must agree within 0.005 with 1 - bulk_density/rho_s = " +
                  Num(1.0 - rho / rho_s) + " (give one of them)");
    }
  }
  if (width_m && !(*width_m > 0.0))
    v.push_back("width_m = " + Num(*width_m) + ": must be > 0 (channel width, m)");
  if (slope_deg && !(*slope_deg >= 0.0 && *slope_deg < 90.0))
    v.push_back("slope_deg = " + Num(*slope_deg) + ": must be in [0, 90) (channel slope, deg)");
  if (sampling_rate_Hz && !(*sampling_rate_Hz > 0.0))
    v.push_back("sampling_rate_Hz = " + Num(*sampling_rate_Hz) + ": must be > 0");
  return v;
}

CaseInputs MeasurementMetadata::ToCaseInputs() const {
  const std::vector<std::string> v = Validate();
  if (!v.empty()) throw InputError((origin.empty() ? "metadata" : origin) + ": " + Join(v));
  CaseInputs in;
  in.h0_m = *h0_m;
  in.u0_m_per_s = *u0_m_per_s;
  in.alpha0_deg = *alpha0_deg;
  in.rho_s_kg_per_m3 = rho_s_kg_per_m3.value_or(2600.0);
  in.n0 = n0 ? *n0 : 1.0 - *bulk_density_kg_per_m3 / in.rho_s_kg_per_m3;
  in.L_m = L_m;
  in.width_m = width_m;
  in.D_m = D_m;
  return in;
}

ConfigMap MeasurementMetadata::ToConfig() const {
  ConfigMap m;
  for (const auto& k : kNumberKeys)
    if ((this->*k.member).has_value()) m[std::string("meta.") + k.name] = *(this->*k.member);
  for (const auto& k : kTextKeys)
    if (!(this->*k.member).empty()) m[std::string("meta.") + k.name] = this->*k.member;
  m["meta.source"] = std::string(ToString(source.value_or(DatasetSource::kFlume)));
  if (!rho_s_kg_per_m3) {
    m["meta.rho_s_kg_per_m3"] = 2600.0;
    m["meta.rho_s_note"] = std::string("not given; paper Table 1 value assumed");
  }
  if (!origin.empty()) m["meta.file"] = origin;
  return m;
}

MeasurementMetadata ParseMetadataJson(std::string_view text, const std::string& name) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(name + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  }
  if (!j.is_object()) throw InputError(name + ": must be a JSON object of key: value pairs");
  Meta m;
  m.origin = name;
  std::set<std::string> seen;
  for (const auto& [key, value] : j.items()) {
    const std::string where = name + ": key " + key;
    Value v;
    if (value.is_null()) {
      v = std::monostate{};
    } else if (value.is_number()) {
      v = value.get<double>();
    } else if (value.is_string()) {
      v = value.get<std::string>();
    } else {
      throw InputError(where +
                       ": must be a number or text (nested objects, lists and booleans "
                       "are not metadata)");
    }
    Assign(&m, key, v, name, &seen);
  }
  return m;
}

MeasurementMetadata ParseMetadataToml(std::string_view text, const std::string& name) {
  Meta m;
  m.origin = name;
  std::set<std::string> seen;
  std::size_t start = 0, line_no = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string_view raw =
        text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    start = end == std::string_view::npos ? text.size() + 1 : end + 1;
    ++line_no;
    std::string_view line = TrimLine(raw, line_no == 1);
    if (line.empty() || line.front() == '#') continue;
    const std::string where = name + ":" + std::to_string(line_no);
    if (line.front() == '[')
      throw InputError(where + ": TOML tables are not supported; put every key at the top level");
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos) throw InputError(where + ": expected key = value");
    std::string_view key = Trim(line.substr(0, eq));
    if (key.size() >= 2 && (key.front() == '"' || key.front() == '\'') && key.back() == key.front())
      key = key.substr(1, key.size() - 2);
    if (key.empty()) throw InputError(where + ": empty key");
    std::string_view rest = Trim(line.substr(eq + 1));
    Value value;
    if (!rest.empty() && (rest.front() == '"' || rest.front() == '\'')) {
      const char quote = rest.front();
      std::string s;
      std::size_t i = 1;
      bool closed = false;
      for (; i < rest.size(); ++i) {
        const char c = rest[i];
        if (c == quote) {
          closed = true;
          ++i;
          break;
        }
        if (quote == '"' && c == '\\' && i + 1 < rest.size()) {
          const char e = rest[++i];
          s += e == 'n' ? '\n' : e == 't' ? '\t' : e;
          continue;
        }
        s += c;
      }
      const std::string_view tail = Trim(rest.substr(std::min(i, rest.size())));
      if (!closed || (!tail.empty() && tail.front() != '#'))
        throw InputError(where + ": unterminated or malformed string for " + std::string(key));
      value = s;
    } else {
      const std::size_t hash = rest.find('#');
      std::string token(Trim(rest.substr(0, hash)));
      std::erase(token, '_');  // TOML allows 1_000
      double d = 0;
      if (ParseNumber(token, &d) != NumberStatus::kOk)
        throw InputError(where + ": " + std::string(key) + " = " +
                         std::string(Trim(rest.substr(0, hash))) +
                         ": must be a finite number or a quoted string");
      value = d;
    }
    Assign(&m, std::string(key), value, where, &seen);
  }
  return m;
}

MeasurementMetadata ReadMetadataFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open metadata file");
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string ext = path.extension().string();
  if (ext == ".json") return ParseMetadataJson(buf.str(), path.string());
  if (ext == ".toml") return ParseMetadataToml(buf.str(), path.string());
  throw InputError(path.string() + ": metadata file must end in .json or .toml");
}

MeasurementMetadata MergeMetadata(const MeasurementMetadata& file,
                                  const MeasurementMetadata& flags) {
  Meta m = file;
  for (const auto& k : kNumberKeys)
    if ((flags.*k.member).has_value()) m.*k.member = flags.*k.member;
  for (const auto& k : kTextKeys)
    if (!(flags.*k.member).empty()) m.*k.member = flags.*k.member;
  if (flags.source) m.source = flags.source;
  return m;
}

}  // namespace impactfit::data
