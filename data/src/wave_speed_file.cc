#include "impactfit/data/wave_speed_file.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "impactfit/core/error.h"
#include "impactfit/data/atomic_file.h"
#include "impactfit/data/text_table.h"

namespace impactfit::data {
namespace {
using json = nlohmann::json;

constexpr const char* kSchema = "impactfit.wave_speed";
constexpr int kSchemaVersion = 1;

json MapJson(const ConfigMap& m) {
  json j = json::object();
  for (const auto& kv : m) {  // no structured binding: clang 14 cannot capture one
    const std::string& k = kv.first;
    std::visit([&j, &k](const auto& x) { j[k] = x; }, kv.second);
  }
  return j;
}

ConfigMap JsonMap(const json& j, const std::string& file, const std::string& where) {
  if (!j.is_object()) throw InputError(file + ": " + where + ": expected an object");
  ConfigMap m;
  for (const auto& [k, v] : j.items()) {
    if (v.is_null()) m[k] = std::numeric_limits<double>::quiet_NaN();  // JSON has no NaN
    else if (v.is_number_integer()) m[k] = v.get<std::int64_t>();
    else if (v.is_number()) m[k] = v.get<double>();
    else if (v.is_string()) m[k] = v.get<std::string>();
    else throw InputError(file + ": " + where + "." + k + ": expected a number or a string");
  }
  return m;
}

}  // namespace

std::string WaveSpeedFileName(double n0) { return "n0_" + CsvNumber(n0) + ".json"; }

void WriteWaveSpeedResult(const std::filesystem::path& path, const WaveSpeedResult& r) {
  json doc;
  doc["schema"] = kSchema;
  doc["schema_version"] = kSchemaVersion;
  doc["n0"] = r.n0;
  doc["preset"] = r.preset;
  doc["um_impulse_m_per_s"] = r.um_impulse_m_per_s;
  doc["um_impulse_std_error_m_per_s"] = r.um_impulse_std_error_m_per_s;
  doc["um_front_m_per_s"] = r.um_front_m_per_s;
  doc["um_front_std_error_m_per_s"] = r.um_front_std_error_m_per_s;
  doc["measures"] = MapJson(r.measures);
  doc["config"] = MapJson(r.config);
  AtomicTextFile out(path);
  out.stream() << doc.dump(2) << '\n';
  out.Commit();
}

WaveSpeedResult ReadWaveSpeedResult(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(name + ": cannot open wave-speed result");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(name + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  }
  if (!doc.is_object()) throw InputError(name + ": expected a JSON object");
  auto member = [&](const char* key) -> const json& {
    const auto it = doc.find(key);
    if (it == doc.end()) throw InputError(name + ": $." + key + ": missing");
    return *it;
  };
  if (member("schema") != kSchema)
    throw InputError(name + ": $.schema: expected \"" + std::string(kSchema) + "\"");
  if (member("schema_version") != kSchemaVersion)
    throw InputError(name + ": $.schema_version: expected " + std::to_string(kSchemaVersion));
  // A standard error may be NaN (written as null): it is kept as NaN.
  auto std_error = [&](const char* key) {
    if (member(key).is_null()) return std::numeric_limits<double>::quiet_NaN();
    const json& v = member(key);
    if (!v.is_number() || !(v.get<double>() >= 0))
      throw InputError(name + ": $." + key + ": expected a number >= 0 or null");
    return v.get<double>();
  };
  auto number = [&](const char* key, bool positive) {
    const json& v = member(key);
    if (!v.is_number()) throw InputError(name + ": $." + key + ": expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x) || (positive ? !(x > 0) : !(x >= 0)))
      throw InputError(name + ": $." + key + " = " + CsvNumber(x) + "; must be " +
                       (positive ? "> 0" : ">= 0"));
    return x;
  };
  WaveSpeedResult r;
  r.n0 = number("n0", true);
  if (!member("preset").is_string()) throw InputError(name + ": $.preset: expected a string");
  r.preset = member("preset").get<std::string>();
  r.um_impulse_m_per_s = number("um_impulse_m_per_s", true);
  r.um_impulse_std_error_m_per_s = std_error("um_impulse_std_error_m_per_s");
  r.um_front_m_per_s = number("um_front_m_per_s", true);
  r.um_front_std_error_m_per_s = std_error("um_front_std_error_m_per_s");
  r.measures = JsonMap(member("measures"), name, "$.measures");
  r.config = JsonMap(member("config"), name, "$.config");
  return r;
}

void WriteWaveSpeedIndex(const std::filesystem::path& path, const std::vector<WaveSpeedIndexRow>& rows) {
  AtomicTextFile file(path);
  auto& out = file.stream();
  out << kWaveSpeedIndexHeader << '\n';
  for (const auto& r : rows)
    out << CsvNumber(r.n0) << ',' << CsvText(r.preset) << ',' << CsvText(r.status) << ','
        << CsvNumber(r.um_impulse_m_per_s) << ',' << CsvNumber(r.um_impulse_std_error_m_per_s) << ','
        << CsvNumber(r.um_front_m_per_s) << ',' << CsvNumber(r.um_front_std_error_m_per_s) << ','
        << CsvNumber(r.wall_s) << ',' << CsvText(r.file) << '\n';
  file.Commit();
}

}  // namespace impactfit::data
