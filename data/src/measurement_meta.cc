#include "impactfit/data/measurement_meta.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <toml++/toml.h>
#include <variant>

#include "impactfit/core/error.h"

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
                       "\"; must be a number (SI unit: " + k.name + ")");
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
                       "; must be \"flume\" or \"field\"");
    m->source = *src;
    return;
  }
  throw InputError(where + ": unknown key \"" + key + "\"; known keys: " + KnownKeys());
}

}  // namespace

Violations MeasurementMetadata::Validate() const {
  Violations v;
  if (!h0_m) v.Add("missing h0_m (flow height, m)");
  if (!u0_m_per_s) v.Add("missing u0_m_per_s (impact velocity, m/s)");
  if (!alpha0_deg) v.Add("missing alpha0_deg (front inclination from the horizontal, deg)");
  if (!n0 && !bulk_density_kg_per_m3)
    v.Add("missing n0 (porosity; or bulk_density_kg_per_m3 with rho_s_kg_per_m3)");
  if (bulk_density_kg_per_m3 && !rho_s_kg_per_m3)
    v.Add(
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
  v.Append(c.Validate());
  if (bulk_density_kg_per_m3 && rho_s_kg_per_m3 && *rho_s_kg_per_m3 > 0) {
    const double rho = *bulk_density_kg_per_m3, rho_s = *rho_s_kg_per_m3;
    if (!(rho > 0.0 && rho < rho_s)) {
      v.Add("bulk_density_kg_per_m3 = " + Num(rho) +
                  "; must be in (0, rho_s_kg_per_m3 = " + Num(rho_s) + ")");
    } else if (n0 && std::abs(1.0 - rho / rho_s - *n0) > 0.005) {
      v.Add("n0 = " + Num(*n0) + "; must agree within 0.005 with 1 - bulk_density/rho_s = " +
                  Num(1.0 - rho / rho_s) + " (give one of them)");
    }
  }
  if (width_m && !(*width_m > 0.0))
    v.Add("width_m = " + Num(*width_m) + "; must be > 0 (channel width, m)");
  if (slope_deg && !(*slope_deg >= 0.0 && *slope_deg < 90.0))
    v.Add("slope_deg = " + Num(*slope_deg) + "; must be in [0, 90) (channel slope, deg)");
  if (sampling_rate_Hz && !(*sampling_rate_Hz > 0.0))
    v.Add("sampling_rate_Hz = " + Num(*sampling_rate_Hz) + "; must be > 0");
  return v;
}

CaseInputs MeasurementMetadata::ToCaseInputs() const {
  const Violations v = Validate();
  if (!v.empty()) throw InputError((origin.empty() ? "metadata" : origin) + ": " + v.Joined());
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

namespace {

// Applies every key of a TOML table; tables inside it only group keys.
void AssignToml(Meta* m, const toml::table& table, const std::string& name,
                std::set<std::string>* seen) {
  for (const auto& [toml_key, node] : table) {
    const std::string key(toml_key.str());
    const std::string where = name + ":" + std::to_string(node.source().begin.line);
    if (const toml::table* sub = node.as_table()) {
      AssignToml(m, *sub, name, seen);
      continue;
    }
    Value v;
    if (const auto* i = node.as_integer()) {
      v = static_cast<double>(i->get());
    } else if (const auto* d = node.as_floating_point()) {
      v = d->get();
    } else if (const auto* s = node.as_string()) {
      v = s->get();
    } else {
      const char* type = node.is_array()     ? "an array"
                         : node.is_boolean() ? "a boolean"
                                             : "a date or time";
      throw InputError(where + ": " + key + " is " + type +
                       "; must be a number or text (SI unit in the key name)");
    }
    Assign(m, key, v, where, seen);
  }
}

}  // namespace

MeasurementMetadata ParseMetadataToml(std::string_view text, const std::string& name) {
  toml::table table;
  try {
    table = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::string what(e.description());
    for (char& c : what)
      if (c == '\n' || c == '\r') c = ' ';
    throw InputError(name + ":" + std::to_string(e.source().begin.line) + ": not valid TOML (" +
                     what + ")");
  }
  Meta m;
  m.origin = name;
  std::set<std::string> seen;
  AssignToml(&m, table, name, &seen);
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
